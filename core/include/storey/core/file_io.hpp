// Reading whole files, and writing output files atomically: a temporary file beside the target,
// renamed over it only when complete, so that a failed run leaves no partial output behind.
#pragma once

#include <filesystem>
#include <optional>
#include <string>
#include <string_view>

namespace storey {

// The file's bytes, or std::nullopt with *error set to a sentence saying why.
std::optional<std::string> read_file(const std::filesystem::path& path, std::string* error);

class AtomicFileWriter {
 public:
  explicit AtomicFileWriter(std::filesystem::path target);
  AtomicFileWriter(const AtomicFileWriter&) = delete;
  AtomicFileWriter& operator=(const AtomicFileWriter&) = delete;
  ~AtomicFileWriter();  // removes the temporary file unless commit() succeeded

  // Opens the temporary file; false with *error on failure (directory missing, not writable).
  bool open(std::string* error);
  bool write(std::string_view bytes, std::string* error);
  // Flushes, closes and renames the temporary file over the target.
  bool commit(std::string* error);

 private:
  std::filesystem::path target_;
  std::filesystem::path temporary_;
  std::FILE* file_ = nullptr;
  bool committed_ = false;
};

// Writes bytes to path through an AtomicFileWriter.
bool write_file_atomically(const std::filesystem::path& path, std::string_view bytes,
                           std::string* error);

}  // namespace storey
