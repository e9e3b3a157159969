// Reading whole files, and writing output files atomically: a temporary file beside the target,
// renamed over it only when complete, so that a failed run leaves no partial output behind.
#pragma once

#include <cstdint>
#include <filesystem>
#include <functional>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "storey/core/diagnostic.hpp"

namespace storey {

// The file's bytes, or std::nullopt with *error set to a sentence saying why.
std::optional<std::string> read_file(const std::filesystem::path& path, std::string* error);

// The text of a file, decompressed when it is gzip-compressed (told by its first two bytes).
// Compressed data that end early are an error, unless `truncated` is given: then it is set and
// the text decompressed up to there is returned.
std::optional<std::string> read_text_file(const std::filesystem::path& path, std::string* error,
                                          bool* truncated = nullptr);

// Limits on the text for_each_line reads (docs/dataset-format.md, "Limits on input").
struct LineLimits {
  std::size_t max_line_bytes = std::size_t{16} << 20;     // a longer line is an error
  std::uint64_t max_text_bytes = std::uint64_t{4} << 30;  // plain, or once decompressed
};

// Calls per_line(line number, text) for each line of a text file (plain or gzip) that is neither
// blank nor a '#' comment, without a trailing '\r'. The file is read a chunk at a time: a line
// longer than limits.max_line_bytes is `path:line:1: error: line longer than N bytes` (and the
// end of reading), found without holding it. False when the file cannot be read (an error in
// diagnostics) or per_line returned false for a line; stops after 50 errors. A gzip file that
// ends early gives a warning, and its lines up to there are read.
bool for_each_line(const std::filesystem::path& path, DiagnosticList& diagnostics,
                   const std::function<bool(std::uint32_t, const std::string&)>& per_line,
                   const LineLimits& limits = {});
// The same on bytes in memory (plain or gzip), `name` in the diagnostics.
bool for_each_line_of(std::string_view bytes, const std::string& name, DiagnosticList& diagnostics,
                      const std::function<bool(std::uint32_t, const std::string&)>& per_line,
                      const LineLimits& limits = {});

// for_each_line for files of numbers: per_line(the first `count` numbers of the line) for each
// line (a '#' starts a comment), and `path:line:1: error: expected 'EXPECTED'` where a line has
// fewer, or one that is not finite.
bool for_each_numbers_line(const std::filesystem::path& path, std::size_t count,
                           const char* expected, DiagnosticList& diagnostics,
                           const std::function<void(const std::vector<double>&)>& per_line);

class AtomicFileWriter {
 public:
  explicit AtomicFileWriter(std::filesystem::path target);
  AtomicFileWriter(const AtomicFileWriter&) = delete;
  AtomicFileWriter& operator=(const AtomicFileWriter&) = delete;
  ~AtomicFileWriter();  // removes the temporary file unless commit() succeeded

  // Opens the temporary file; false with *error on failure (directory missing, not writable).
  bool open(std::string* error);
  bool write(std::string_view bytes, std::string* error);
  // Flushes and closes the temporary file, false on any error (a full disk shows here): several
  // files that belong together are all finished before any is committed.
  bool finish(std::string* error);
  // Finishes (when not done yet) and renames the temporary file over the target.
  bool commit(std::string* error);

 private:
  std::filesystem::path target_;
  std::filesystem::path temporary_;
  std::FILE* file_ = nullptr;
  bool finished_ = false;
  bool committed_ = false;
};

// A directory of outputs made whole or not at all: files go into a hidden sibling
// (".NAME.PID.partial"), which commit() moves into place over any old NAME; without a commit the
// destructor removes it, so a failed run leaves no partial directory.
class StagingDirectory {
 public:
  explicit StagingDirectory(std::filesystem::path target);
  ~StagingDirectory();
  StagingDirectory(const StagingDirectory&) = delete;
  StagingDirectory& operator=(const StagingDirectory&) = delete;

  // Creates the hidden directory; false with `error` set when it cannot.
  bool open(std::string* error);
  const std::filesystem::path& path() const { return temporary_; }
  bool commit(std::string* error);

 private:
  std::filesystem::path target_;
  std::filesystem::path temporary_;
  bool committed_ = false;
};

// Writes bytes to path through an AtomicFileWriter.
bool write_file_atomically(const std::filesystem::path& path, std::string_view bytes,
                           std::string* error);

// Writes several files that belong together (a mesh, its material library, its textures): all are
// written and finished before the first is renamed into place, so that an error (a full disk, a
// path that is a directory) leaves none of them. False with *error naming the file.
bool write_files_atomically(const std::vector<std::pair<std::filesystem::path, std::string>>& files,
                            std::string* error);

}  // namespace storey
