#pragma once

#include <unistd.h>

#include <filesystem>
#include <string>
#include <system_error>

namespace storey {

// Where a test writes its files: `name` in a directory of this process's own under the system's
// temporary directory, removed when the process ends. ctest runs every test in a process of its
// own and several at once, so a fixed name under the temporary directory is shared by the tests
// that run together: two of them once removed each other's files.
inline std::filesystem::path scratch_path(const std::string& name) {
  struct Directory {
    pid_t owner = ::getpid();
    std::filesystem::path path =
        std::filesystem::temp_directory_path() / ("storey_test_" + std::to_string(owner));
    Directory() { std::filesystem::create_directories(path); }
    ~Directory() {
      std::error_code ignored;
      if (::getpid() == owner) std::filesystem::remove_all(path, ignored);
    }
  };
  static const Directory directory;
  return directory.path / name;
}

}  // namespace storey
