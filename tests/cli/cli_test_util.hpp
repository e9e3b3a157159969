// Running the `storey` command as a user does, for the CLI tests: its exit status and what it
// printed.
#pragma once

#include <gtest/gtest.h>
#include <sys/wait.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <string>

#include "scratch_path.hpp"
#include "storey/core/file_io.hpp"

namespace cli_test {

namespace fs = std::filesystem;

struct CommandResult {
  int status = -1;
  std::string output;  // stdout and stderr together
};

// Runs a shell command line: its exit status and its standard output.
inline CommandResult run_shell(const std::string& command) {
  CommandResult r;
  FILE* pipe = ::popen(command.c_str(), "r");
  if (pipe == nullptr) return r;
  std::array<char, 4096> buffer{};
  std::size_t n = 0;
  while ((n = std::fread(buffer.data(), 1, buffer.size(), pipe)) > 0)
    r.output.append(buffer.data(), n);
  const int status = ::pclose(pipe);
  r.status = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return r;
}

inline CommandResult run_with_env(const std::string& env, const std::string& args) {
  return run_shell(env + " " + std::string(STOREY_BINARY) + " " + args + " 2>&1");
}

inline CommandResult run(const std::string& args) {
  return run_with_env("", args);
}

inline fs::path temp_dir(const std::string& name) {
  auto dir = storey::scratch_path("storey_cli_" + name);
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

inline void write(const fs::path& path, const std::string& text) {
  std::string error;
  ASSERT_TRUE(storey::write_file_atomically(path, text, &error)) << error;
}

}  // namespace cli_test
