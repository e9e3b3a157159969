// assimp's file access, limited to regular files: a FIFO, a device or a directory named as a
// model (or by a model, as its .bin or .mtl) is refused instead of read forever, and the files
// opened are listed (the inputs an export must not write over).
#pragma once

#include <sys/stat.h>

#include <assimp/DefaultIOSystem.h>

#include <filesystem>
#include <string>
#include <vector>

namespace storey::script::detail {

class RegularFileSystem : public Assimp::DefaultIOSystem {
 public:
  Assimp::IOStream* Open(const char* file, const char* mode = "rb") override {
    struct stat info {};
    const bool reading = mode != nullptr && mode[0] == 'r';
    if (reading && (::stat(file, &info) != 0 || !S_ISREG(info.st_mode))) {
      if (::stat(file, &info) == 0) refused_ = std::string(file) + " is not a regular file";
      return nullptr;
    }
    Assimp::IOStream* stream = Assimp::DefaultIOSystem::Open(file, mode);
    if (stream != nullptr) opened_.emplace_back(file);
    return stream;
  }
  bool Exists(const char* file) const override {
    struct stat info {};
    if (::stat(file, &info) != 0) return false;
    if (!S_ISREG(info.st_mode)) refused_ = std::string(file) + " is not a regular file";
    return S_ISREG(info.st_mode);
  }
  const std::vector<std::filesystem::path>& opened() const { return opened_; }
  // Why the last file that exists but is not a regular file was refused; empty if none was.
  const std::string& refused() const { return refused_; }

 private:
  std::vector<std::filesystem::path> opened_;
  mutable std::string refused_;  // Exists() is const in assimp's interface
};

}  // namespace storey::script::detail
