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

namespace {

// Text cut into lines as it arrives, each at most limits.max_line_bytes long (a longer one is
// an error and the end of the text, found before it is all held), and the lines that are
// neither blank nor '#' comments given to per_line.
class LineSplitter {
 public:
  LineSplitter(const std::string& name, DiagnosticList& diagnostics, const LineLimits& limits,
               const std::function<bool(std::uint32_t, const std::string&)>& per_line)
      : name_(name), diagnostics_(diagnostics), limits_(limits), per_line_(per_line) {}

  // False once reading should stop (a line too long, or too many errors).
  bool feed(const char* data, std::size_t size) {
    while (size > 0) {
      const char* end = static_cast<const char*>(std::memchr(data, '\n', size));
      const std::size_t n = end ? static_cast<std::size_t>(end - data) : size;
      if (line_.size() + n > limits_.max_line_bytes) {
        diagnostics_.error({name_, number_ + 1, 1},
                           fmt::format("line longer than {} bytes", limits_.max_line_bytes));
        ok_ = false;
        return false;
      }
      line_.append(data, n);
      if (!end) return true;
      if (!line()) return false;
      data += n + 1;
      size -= n + 1;
    }
    return true;
  }
  // The last line, when the text does not end in a newline.
  void finish() {
    if (!line_.empty()) line();
  }
  bool ok() const { return ok_; }

 private:
  bool line() {
    ++number_;
    if (!line_.empty() && line_.back() == '\r') line_.pop_back();
    const std::size_t first = line_.find_first_not_of(" \t");
    if (first != std::string::npos && line_[first] != '#' && !per_line_(number_, line_))
      ok_ = false;
    line_.clear();
    return diagnostics_.error_count() <= 50;
  }

  const std::string& name_;
  DiagnosticList& diagnostics_;
  const LineLimits& limits_;
  const std::function<bool(std::uint32_t, const std::string&)>& per_line_;
  std::string line_;
  std::uint32_t number_ = 0;
  bool ok_ = true;
};

// Bytes in, text out: plain text as it is, gzip (told by its first two bytes) inflated, member
// after member, a chunk at a time.
class TextDecoder {
 public:
  explicit TextDecoder(const LineLimits& limits) : limits_(limits) {}
  ~TextDecoder() {
    if (inflating_) inflateEnd(&stream_);
  }
  TextDecoder(const TextDecoder&) = delete;
  TextDecoder& operator=(const TextDecoder&) = delete;

  // Gives the text of the next bytes to `out`; false (why() says) on corrupt data, on text
  // beyond limits.max_text_bytes, or when `out` says stop.
  template <typename Out>
  bool feed(const char* data, std::size_t size, Out&& out) {
    if (first_) {
      first_ = false;
      gzip_ = size >= 2 && static_cast<unsigned char>(data[0]) == 0x1f &&
              static_cast<unsigned char>(data[1]) == 0x8b;
      if (gzip_ && !start()) return false;
    }
    if (!gzip_) return emit(data, size, out);
    if (ignoring_) return true;
    stream_.next_in = reinterpret_cast<Bytef*>(const_cast<char*>(data));
    stream_.avail_in = static_cast<uInt>(size);
    while (stream_.avail_in > 0) {
      if (member_ended_) {
        // Another member follows only where the gzip magic does; anything else is trailing
        // garbage, ignored as zlib's gzread does.
        if (stream_.avail_in < 2 || stream_.next_in[0] != 0x1f || stream_.next_in[1] != 0x8b) {
          ignoring_ = true;
          return true;
        }
        inflateReset(&stream_);
        member_ended_ = false;
      }
      char buffer[1 << 16];
      stream_.next_out = reinterpret_cast<Bytef*>(buffer);
      stream_.avail_out = sizeof buffer;
      const int code = inflate(&stream_, Z_NO_FLUSH);
      const std::size_t got = sizeof buffer - stream_.avail_out;
      if (got > 0 && !emit(buffer, got, out)) return false;
      if (code == Z_STREAM_END) {
        member_ended_ = true;
      } else if (code == Z_BUF_ERROR) {
        break;  // no progress: more input needed
      } else if (code != Z_OK) {
        why_ = fmt::format("corrupt gzip data (zlib error {})", code);
        return false;
      }
    }
    return true;
  }
  // At the end of the bytes: false where a gzip member ends early.
  bool finish() {
    if (gzip_ && !member_ended_ && !ignoring_ && why_.empty()) {
      why_ = "the compressed data end early (a truncated file)";
      return false;
    }
    return why_.empty();
  }
  const std::string& why() const { return why_; }
  std::uint64_t text_bytes() const { return text_bytes_; }
  bool over_limit() const { return over_limit_; }
  bool stopped() const { return stopped_; }

 private:
  bool start() {
    std::memset(&stream_, 0, sizeof stream_);
    if (inflateInit2(&stream_, 15 + 16) != Z_OK) {
      why_ = "cannot open the compressed file";
      return false;
    }
    inflating_ = true;
    return true;
  }
  template <typename Out>
  bool emit(const char* data, std::size_t size, Out&& out) {
    text_bytes_ += size;
    if (text_bytes_ > limits_.max_text_bytes) {
      over_limit_ = true;
      why_ = gzip_ ? fmt::format("more than {} bytes when decompressed", limits_.max_text_bytes)
                   : fmt::format("is larger than {} bytes", limits_.max_text_bytes);
      return false;
    }
    if (!out(data, size)) {
      stopped_ = true;
      return false;
    }
    return true;
  }

  const LineLimits& limits_;
  z_stream stream_{};
  bool first_ = true, gzip_ = false, inflating_ = false, member_ended_ = false;
  bool ignoring_ = false, stopped_ = false, over_limit_ = false;
  std::uint64_t text_bytes_ = 0;
  std::string why_;
};

// The lines of bytes that `next(buffer, size)` reads chunk by chunk (0 at the end).
template <typename Next>
bool split_lines(const std::string& name, DiagnosticList& diagnostics, const LineLimits& limits,
                 const std::function<bool(std::uint32_t, const std::string&)>& per_line,
                 Next&& next) {
  LineSplitter lines(name, diagnostics, limits, per_line);
  TextDecoder decoder(limits);
  const auto out = [&](const char* data, std::size_t size) { return lines.feed(data, size); };
  std::vector<char> buffer(1 << 16);
  bool fed = true;
  std::size_t n = 0;
  while (fed && (n = next(buffer.data(), buffer.size())) > 0)
    fed = decoder.feed(buffer.data(), n, out);
  if (decoder.stopped()) return false;  // the splitter said why
  if (n == static_cast<std::size_t>(-1)) {
    diagnostics.io_error({name, 0, 0}, "read error");
    return false;
  }
  const bool decoded = fed && decoder.finish();
  if (!decoded && (decoder.text_bytes() == 0 || decoder.over_limit())) {
    diagnostics.error({name, 0, 0}, decoder.why());
    return false;
  }
  lines.finish();
  if (!decoded)
    diagnostics.warning({name, 0, 0},
                        decoder.why() + "; the lines decompressed before it are read");
  return lines.ok();
}

}  // namespace

bool for_each_line(const std::filesystem::path& path, DiagnosticList& diagnostics,
                   const std::function<bool(std::uint32_t, const std::string&)>& per_line,
                   const LineLimits& limits) {
  const std::string name = path.string();
  std::error_code ec;
  std::string why;
  if (std::filesystem::is_directory(path, ec)) why = "is a directory, not a file";
  // Devices and pipes (/dev/zero, a FIFO) never end; only regular files are read.
  else if (std::filesystem::exists(path, ec) && !std::filesystem::is_regular_file(path, ec))
    why = "is not a regular file";
  if (!why.empty()) {
    diagnostics.error({name, 0, 0}, why);
    return false;
  }
  std::FILE* file = std::fopen(path.c_str(), "rb");
  if (file == nullptr) {
    diagnostics.error({name, 0, 0}, fmt::format("cannot open: {}", std::strerror(errno)));
    return false;
  }
  const bool ok =
      split_lines(name, diagnostics, limits, per_line, [&](char* buffer, std::size_t size) {
        const std::size_t n = std::fread(buffer, 1, size, file);
        return n == 0 && std::ferror(file) != 0 ? static_cast<std::size_t>(-1) : n;
      });
  std::fclose(file);
  return ok;
}

bool for_each_line_of(std::string_view bytes, const std::string& name, DiagnosticList& diagnostics,
                      const std::function<bool(std::uint32_t, const std::string&)>& per_line,
                      const LineLimits& limits) {
  std::size_t at = 0;
  return split_lines(name, diagnostics, limits, per_line, [&](char* buffer, std::size_t size) {
    const std::size_t n = std::min(size, bytes.size() - at);
    std::memcpy(buffer, bytes.data() + at, n);
    at += n;
    return n;
  });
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
