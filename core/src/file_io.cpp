// Whole-file reads and atomic writes (write a temporary file, then rename).
#include "storey/core/file_io.hpp"

#include <fmt/format.h>
#include <sys/stat.h>
#include <unistd.h>
#include <zlib.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <memory>
#include <sstream>
#include <system_error>

#include "storey/core/output_safety.hpp"

namespace storey {

std::optional<std::string> read_file(const std::filesystem::path& path, std::string* error) {
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) {
    *error = "is a directory, not a file";
    return std::nullopt;
  }
  // Devices and pipes (/dev/zero, a FIFO) never end; only regular files are read.
  if (std::filesystem::exists(path, ec) && !std::filesystem::is_regular_file(path, ec)) {
    *error = "is not a regular file";
    return std::nullopt;
  }
  constexpr std::uintmax_t kMaxBytes = 4ULL << 30;
  if (std::filesystem::exists(path, ec) && std::filesystem::file_size(path, ec) > kMaxBytes) {
    *error = "is larger than 4 GiB";
    return std::nullopt;
  }
  std::FILE* file = std::fopen(path.c_str(), "rb");
  if (file == nullptr) {
    *error = fmt::format("cannot open: {}", std::strerror(errno));
    return std::nullopt;
  }
  std::string bytes;
  char buffer[1 << 16];
  std::size_t n = 0;
  while ((n = std::fread(buffer, 1, sizeof buffer, file)) > 0) bytes.append(buffer, n);
  const bool failed = std::ferror(file) != 0;
  std::fclose(file);
  if (failed) {
    *error = "read error";
    return std::nullopt;
  }
  return bytes;
}

AtomicFileWriter::AtomicFileWriter(std::filesystem::path target) : target_(std::move(target)) {}

AtomicFileWriter::~AtomicFileWriter() {
  if (file_ != nullptr) std::fclose(file_);
  if (!committed_ && !temporary_.empty()) {
    std::error_code ec;
    std::filesystem::remove(temporary_, ec);
    unregister_temporary(temporary_);
  }
}

bool AtomicFileWriter::open(std::string* error) {
  // The temporary file sits in the target's directory so that rename() stays on one filesystem.
  std::filesystem::path directory = target_.parent_path();
  if (directory.empty()) directory = ".";
  std::string pattern = (directory / ("." + target_.filename().string() + ".tmp.XXXXXX")).string();
  const int fd = ::mkstemp(pattern.data());
  if (fd < 0) {
    *error = fmt::format("cannot write: {}", std::strerror(errno));
    return false;
  }
  temporary_ = pattern;
  register_temporary(temporary_);
  file_ = ::fdopen(fd, "wb");
  if (file_ == nullptr) {
    ::close(fd);
    *error = fmt::format("cannot write: {}", std::strerror(errno));
    return false;
  }
  return true;
}

bool AtomicFileWriter::write(std::string_view bytes, std::string* error) {
  if (file_ == nullptr) {
    *error = "cannot write: file is not open";
    return false;
  }
  if (std::fwrite(bytes.data(), 1, bytes.size(), file_) != bytes.size()) {
    *error = fmt::format("cannot write: {}", std::strerror(errno));
    return false;
  }
  return true;
}

bool AtomicFileWriter::finish(std::string* error) {
  if (finished_) return true;
  if (file_ == nullptr) {
    *error = "cannot write: file is not open";
    return false;
  }
  // A full disk shows only here (the buffered bytes, then the close): both are checked.
  const bool flushed = std::fflush(file_) == 0;
  // mkstemp creates the file 0600; output files get the usual 0644 (less the umask).
  const mode_t mask = ::umask(0);
  ::umask(mask);
  ::fchmod(::fileno(file_), 0666 & ~mask);
  const bool closed = std::fclose(file_) == 0;
  file_ = nullptr;
  if (!flushed || !closed) {
    *error = fmt::format("cannot write: {}", std::strerror(errno));
    return false;
  }
  finished_ = true;
  return true;
}

bool AtomicFileWriter::commit(std::string* error) {
  if (!finish(error)) return false;
  std::error_code ec;
  std::filesystem::rename(temporary_, target_, ec);
  if (ec) {
    *error = fmt::format("cannot write: {}", ec.message());
    return false;
  }
  committed_ = true;
  unregister_temporary(temporary_);
  return true;
}

bool write_file_atomically(const std::filesystem::path& path, std::string_view bytes,
                           std::string* error) {
  AtomicFileWriter writer(path);
  return writer.open(error) && writer.write(bytes, error) && writer.commit(error);
}

bool write_files_atomically(const std::vector<std::pair<std::filesystem::path, std::string>>& files,
                            std::string* error) {
  std::vector<std::unique_ptr<AtomicFileWriter>> writers;
  for (const auto& [path, bytes] : files) {
    std::error_code ec;
    if (std::filesystem::is_directory(path, ec)) {
      *error = path.string() + ": is a directory";
      return false;
    }
    writers.push_back(std::make_unique<AtomicFileWriter>(path));
    std::string why;
    if (!writers.back()->open(&why) || !writers.back()->write(bytes, &why) ||
        !writers.back()->finish(&why)) {
      *error = path.string() + ": " + why;
      return false;
    }
  }
  for (std::size_t i = 0; i < writers.size(); ++i) {
    std::string why;
    if (!writers[i]->commit(&why)) {
      *error = files[i].first.string() + ": " + why;
      return false;
    }
  }
  return true;
}

std::optional<std::string> read_text_file(const std::filesystem::path& path, std::string* why,
                                          bool* truncated) {
  std::optional<std::string> bytes = read_file(path, why);
  if (!bytes || bytes->size() < 2 || static_cast<unsigned char>((*bytes)[0]) != 0x1f ||
      static_cast<unsigned char>((*bytes)[1]) != 0x8b)
    return bytes;
  gzFile gz = gzopen(path.c_str(), "rb");
  if (gz == nullptr) {
    *why = "cannot open the compressed file";
    return std::nullopt;
  }
  std::string text;
  char buffer[1 << 16];
  int got = 0;
  while ((got = gzread(gz, buffer, sizeof buffer)) > 0) {
    text.append(buffer, static_cast<std::size_t>(got));
    if (text.size() > (std::size_t{4} << 30)) {
      gzclose(gz);
      *why = "more than 4 GiB when decompressed";
      return std::nullopt;
    }
  }
  int code = Z_OK;
  gzerror(gz, &code);
  gzclose(gz);
  if (got < 0 || (code != Z_OK && code != Z_STREAM_END)) {
    // zlib's own message is not always readable by then: say it in words.
    *why = code == Z_BUF_ERROR ? std::string("the compressed data end early (a truncated file)")
                               : fmt::format("corrupt gzip data (zlib error {})", code);
    if (truncated == nullptr || text.empty()) return std::nullopt;
    *truncated = true;
  }
  return text;
}

bool for_each_line(const std::filesystem::path& path, DiagnosticList& diagnostics,
                   const std::function<bool(std::uint32_t, const std::string&)>& per_line) {
  std::string why;
  bool truncated = false;
  const std::optional<std::string> text = read_text_file(path, &why, &truncated);
  if (!text) {
    diagnostics.error({path.string(), 0, 0}, why);
    return false;
  }
  if (truncated)
    diagnostics.warning({path.string(), 0, 0}, why + "; the lines decompressed before it are read");
  std::istringstream lines(*text);
  std::string line;
  std::uint32_t number = 0;
  bool ok = true;
  while (std::getline(lines, line)) {
    ++number;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    const std::size_t first = line.find_first_not_of(" \t");
    if (first == std::string::npos || line[first] == '#') continue;
    if (!per_line(number, line)) ok = false;
    if (diagnostics.error_count() > 50) return false;
  }
  return ok;
}

StagingDirectory::StagingDirectory(std::filesystem::path target) : target_(std::move(target)) {
  const std::filesystem::path parent =
      target_.has_parent_path() ? target_.parent_path() : std::filesystem::path(".");
  std::string name = target_.filename().string();
  if (name.empty()) name = target_.parent_path().filename().string();  // "out/"
  temporary_ = parent / fmt::format(".{}.{}.partial", name, ::getpid());
}

StagingDirectory::~StagingDirectory() {
  std::error_code ec;
  if (!committed_) std::filesystem::remove_all(temporary_, ec);
  unregister_temporary(temporary_);
}

bool StagingDirectory::open(std::string* error) {
  std::error_code ec;
  const std::filesystem::path parent = temporary_.parent_path();
  if (!std::filesystem::is_directory(parent, ec)) {
    *error = "its parent directory does not exist";
    return false;
  }
  std::filesystem::remove_all(temporary_, ec);
  register_temporary(temporary_);
  if (!std::filesystem::create_directories(temporary_, ec)) {
    *error = fmt::format("cannot create a directory beside it: {}", ec.message());
    return false;
  }
  return true;
}

bool StagingDirectory::commit(std::string* error) {
  std::error_code ec;
  std::filesystem::path target = target_;
  if (target.filename().empty()) target = target.parent_path();
  std::filesystem::remove_all(target, ec);
  std::filesystem::rename(temporary_, target, ec);
  if (ec) {
    *error = fmt::format("cannot move the output into place: {}", ec.message());
    return false;
  }
  committed_ = true;
  return true;
}

bool for_each_numbers_line(const std::filesystem::path& path, std::size_t count,
                           const char* expected, DiagnosticList& diagnostics,
                           const std::function<void(const std::vector<double>&)>& per_line) {
  return for_each_line(path, diagnostics, [&](std::uint32_t number, const std::string& text) {
    std::istringstream in(text.substr(0, text.find('#')));
    std::vector<double> v;
    double x = 0;
    while (v.size() < count && in >> x) v.push_back(x);
    if (v.size() < count ||
        std::any_of(v.begin(), v.end(), [](double d) { return !std::isfinite(d); })) {
      diagnostics.error({path.string(), number, 1}, fmt::format("expected '{}'", expected));
      return false;
    }
    per_line(v);
    return true;
  });
}

}  // namespace storey
