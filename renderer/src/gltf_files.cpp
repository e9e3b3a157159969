// The files a glTF names by URI: which may be read (inside the model's folder, never a URL) and
// how (regular files only, opened without blocking so that a FIFO cannot hang the load).
#include <fcntl.h>
#include <fmt/format.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cstring>

#include "model_internal.hpp"

namespace storey::renderer::detail {
namespace {

namespace fs = std::filesystem;

// tinygltf looks for a URI at "BASE/URI" and then "./URI"; it is given an empty base, so the
// callbacks see the URI itself, or "./" and the URI.
std::string_view uri_of(std::string_view path) {
  if (path.substr(0, 2) == "./") path.remove_prefix(2);
  return path;
}

// A URI reference with a scheme (RFC 3986: a letter, then letters, digits, '+', '-' or '.',
// then ':'): file://, http://, C:... (data: URIs never reach the callbacks).
bool has_scheme(std::string_view uri) {
  if (uri.empty() || !std::isalpha(static_cast<unsigned char>(uri[0]))) return false;
  for (char c : uri.substr(1)) {
    if (c == ':') return true;
    if (!std::isalnum(static_cast<unsigned char>(c)) && c != '+' && c != '-' && c != '.')
      return false;
  }
  return false;
}

// The file a URI names, or nullopt with the reason in *why when it may not be read.
std::optional<fs::path> resolve(const LoadContext& context, std::string_view uri,
                                std::string* why) {
  if (uri.find('\0') != std::string_view::npos) {
    *why = fmt::format("uri '{}' holds a NUL byte", std::string(uri.substr(0, uri.find('\0'))));
    return std::nullopt;
  }
  if (has_scheme(uri)) {
    *why = fmt::format(
        "uri '{}' is a URL; only data: URIs and paths relative to the model are read", uri);
    return std::nullopt;
  }
  if (!context.external_files) {
    *why = fmt::format("external file '{}' is not allowed", uri);
    return std::nullopt;
  }
  const fs::path base = context.base.empty() ? fs::path(".") : context.base;
  const fs::path file = base / fs::path(uri);
  if (context.allow_outside_uris) return file;
  // Symbolic links resolved on both sides, then a prefix check by path elements.
  std::error_code ec;
  const fs::path real_base = fs::weakly_canonical(fs::absolute(base, ec), ec);
  const fs::path real_file = ec ? fs::path() : fs::weakly_canonical(fs::absolute(file, ec), ec);
  const fs::path relative = ec ? fs::path("..") : real_file.lexically_relative(real_base);
  if (relative.empty() || *relative.begin() == "..") {
    *why = fmt::format(
        "uri '{}' names a file outside the model's folder {} (allowed only with "
        "--allow-outside-uris)",
        uri, real_base.string());
    return std::nullopt;
  }
  return file;
}

bool file_exists(const std::string& path, void* user) {
  auto& context = *static_cast<LoadContext*>(user);
  std::string why;
  const std::optional<fs::path> file = resolve(context, uri_of(path), &why);
  if (!file) {
    context.refuse(why);
    return false;
  }
  std::error_code ec;
  return fs::exists(*file, ec);
}

std::string expand_file_path(const std::string& path, void*) {
  return path;
}

bool read_whole_file(std::vector<unsigned char>* out, std::string* err, const std::string& path,
                     void* user) {
  auto& context = *static_cast<LoadContext*>(user);
  const std::string_view uri = uri_of(path);
  std::string why;
  const std::optional<fs::path> file = resolve(context, uri, &why);
  auto fail = [&](std::string message) {
    if (err) *err += message + "\n";
    context.refuse(std::move(message));
    return false;
  };
  if (!file) return fail(why);
  // O_NONBLOCK: opening a FIFO with no writer returns at once; fstat then refuses it.
  const int fd = ::open(file->c_str(), O_RDONLY | O_NONBLOCK | O_CLOEXEC | O_NOCTTY);
  if (fd < 0)
    return fail(
        fmt::format("uri '{}': cannot open {}: {}", uri, file->string(), std::strerror(errno)));
  struct stat st {};
  if (::fstat(fd, &st) != 0 || !S_ISREG(st.st_mode)) {
    const bool directory = S_ISDIR(st.st_mode);
    ::close(fd);
    return fail(fmt::format("uri '{}': {} is {}", uri, file->string(),
                            directory ? "a directory, not a file"
                                      : "not a regular file (a FIFO, a device or a socket)"));
  }
  constexpr std::uint64_t kMaxBytes = std::uint64_t{4} << 30;  // glTF sizes are 32-bit
  if (static_cast<std::uint64_t>(st.st_size) > kMaxBytes) {
    ::close(fd);
    return fail(fmt::format("uri '{}': {} is larger than 4 GiB", uri, file->string()));
  }
  out->resize(static_cast<std::size_t>(st.st_size));
  std::size_t done = 0;
  int read_error = 0;
  while (done < out->size()) {
    const ssize_t n = ::read(fd, out->data() + done, out->size() - done);
    if (n < 0 && errno == EINTR) continue;
    if (n < 0) read_error = errno;
    if (n <= 0) break;  // a file that shrank while it was read: what is there
    done += static_cast<std::size_t>(n);
  }
  ::close(fd);
  if (read_error != 0) {
    out->clear();
    return fail(fmt::format("uri '{}': cannot read {}: {}", uri, file->string(),
                            std::strerror(read_error)));
  }
  out->resize(done);
  context.input_bytes += done;
  return true;
}

bool write_whole_file(std::string*, const std::string&, const std::vector<unsigned char>&, void*) {
  return false;
}

}  // namespace

void LoadContext::refuse(std::string message) {
  if (std::find(errors.begin(), errors.end(), message) == errors.end())
    errors.push_back(std::move(message));
}

tinygltf::FsCallbacks file_callbacks(LoadContext* context) {
  tinygltf::FsCallbacks callbacks{};
  callbacks.FileExists = file_exists;
  callbacks.ExpandFilePath = expand_file_path;
  callbacks.ReadWholeFile = read_whole_file;
  callbacks.WriteWholeFile = write_whole_file;
  callbacks.user_data = context;
  return callbacks;
}

}  // namespace storey::renderer::detail
