// For harnesses of readers that take a path: the input's bytes as a file, rewritten for every
// run, in a directory of this process's own (on /dev/shm where there is one: no disk traffic).
#pragma once

#include <unistd.h>

#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <string>

namespace storey::fuzz {

inline std::filesystem::path fuzz_file(const std::string& name, const std::uint8_t* data,
                                       std::size_t size) {
  static const std::filesystem::path dir = [] {
    std::filesystem::path base = std::filesystem::exists("/dev/shm")
                                     ? std::filesystem::path("/dev/shm")
                                     : std::filesystem::temp_directory_path();
    std::filesystem::path d = base / ("storey-fuzz-" + std::to_string(::getpid()));
    std::filesystem::create_directories(d);
    return d;
  }();
  const std::filesystem::path file = dir / name;
  if (std::FILE* out = std::fopen(file.c_str(), "wb")) {
    if (size > 0) std::fwrite(data, 1, size, out);
    std::fclose(out);
  }
  return file;
}

}  // namespace storey::fuzz
