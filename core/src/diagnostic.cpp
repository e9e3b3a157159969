// Formatting and de-duplication of diagnostics.
#include "storey/core/diagnostic.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <string_view>

namespace storey {

namespace {

// The length of the well-formed UTF-8 sequence at text[i] (2 to 4 bytes), or 0.
std::size_t utf8_sequence(std::string_view text, std::size_t i) {
  const auto byte = [&](std::size_t k) { return static_cast<unsigned char>(text[k]); };
  const unsigned char lead = byte(i);
  std::size_t n = 0;
  std::uint32_t code = 0;
  if (lead >= 0xc2 && lead <= 0xdf)
    n = 2, code = lead & 0x1f;
  else if (lead >= 0xe0 && lead <= 0xef)
    n = 3, code = lead & 0x0f;
  else if (lead >= 0xf0 && lead <= 0xf4)
    n = 4, code = lead & 0x07;
  else
    return 0;
  if (i + n > text.size()) return 0;
  for (std::size_t k = 1; k < n; ++k) {
    if ((byte(i + k) & 0xc0) != 0x80) return 0;
    code = (code << 6) | (byte(i + k) & 0x3f);
  }
  // Overlong forms, UTF-16 surrogates and code points past U+10FFFF are not well-formed, and
  // the C1 controls (U+0080..U+009F) steer terminals as the C0 ones do.
  const std::uint32_t least[] = {0, 0, 0x80, 0x800, 0x10000};
  if (code < least[n] || (code >= 0xd800 && code <= 0xdfff) || code > 0x10ffff ||
      (code >= 0x80 && code <= 0x9f))
    return 0;
  return n;
}

}  // namespace

std::string escape_for_terminal(std::string_view text) {
  std::string out;
  out.reserve(text.size());
  for (std::size_t i = 0; i < text.size();) {
    const auto c = static_cast<unsigned char>(text[i]);
    if (c >= 0x20 && c < 0x7f) {
      out += static_cast<char>(c);
      ++i;
    } else if (const std::size_t n = c >= 0x80 ? utf8_sequence(text, i) : 0; n > 0) {
      out.append(text.substr(i, n));
      i += n;
    } else {
      out += c == '\t'   ? std::string("\\t")
             : c == '\n' ? std::string("\\n")
             : c == '\r' ? std::string("\\r")
                         : fmt::format("\\x{:02x}", c);
      ++i;
    }
  }
  return out;
}

std::string format_diagnostic(const Diagnostic& diagnostic) {
  const char* severity = "error";
  if (diagnostic.severity == Severity::kWarning) severity = "warning";
  if (diagnostic.severity == Severity::kNote) severity = "note";
  const SourceLocation& at = diagnostic.location;
  // Paths and messages quote the input: its control bytes, escape sequences, NULs and invalid
  // UTF-8 are shown escaped, never sent to the terminal as they are.
  const std::string path = escape_for_terminal(at.path);
  const std::string message = escape_for_terminal(diagnostic.message);
  if (at.line == 0) return fmt::format("{}: {}: {}", path, severity, message);
  return fmt::format("{}:{}:{}: {}: {}", path, at.line, std::max<std::uint32_t>(at.column, 1),
                     severity, message);
}

void DiagnosticList::add(Severity severity, SourceLocation location, std::string message,
                         Cause cause) {
  Diagnostic diagnostic{severity, std::move(location), std::move(message), cause};
  // Only the kept diagnostics are remembered for de-duplication: beyond kMaxItems the list
  // counts and keeps nothing, so that 50 MB of one bad byte cannot fill the memory.
  const std::string text = format_diagnostic(diagnostic);
  if (items_.size() >= kMaxItems) {
    if (seen_.count(text) != 0) return;
  } else if (!seen_.insert(text).second) {
    return;
  }
  if (severity == Severity::kError) ++error_count_;
  if (severity == Severity::kError && cause == Cause::kIo) ++io_error_count_;
  if (items_.size() >= kMaxItems) {
    ++dropped_;
    return;
  }
  items_.push_back(std::move(diagnostic));
}

void DiagnosticList::append(const DiagnosticList& other) {
  for (const Diagnostic& d : other.items_) add(d.severity, d.location, d.message, d.cause);
  // What the other list only counted stays counted.
  std::size_t kept_errors = 0;
  for (const Diagnostic& d : other.items_) kept_errors += d.severity == Severity::kError ? 1 : 0;
  error_count_ += other.error_count_ - kept_errors;
  dropped_ += other.dropped_;
}

std::string DiagnosticList::to_string() const {
  std::string out;
  for (const Diagnostic& d : items_) {
    out += format_diagnostic(d);
    out += '\n';
  }
  if (dropped_ > 0) out += fmt::format("note: {} more diagnostics not shown\n", dropped_);
  return out;
}

}  // namespace storey
