// Formatting and de-duplication of diagnostics.
#include "storey/core/diagnostic.hpp"

#include <fmt/format.h>

#include <algorithm>

namespace storey {

std::string format_diagnostic(const Diagnostic& diagnostic) {
  const char* severity = "error";
  if (diagnostic.severity == Severity::kWarning) severity = "warning";
  if (diagnostic.severity == Severity::kNote) severity = "note";
  const SourceLocation& at = diagnostic.location;
  if (at.line == 0) return fmt::format("{}: {}: {}", at.path, severity, diagnostic.message);
  return fmt::format("{}:{}:{}: {}: {}", at.path, at.line, std::max<std::uint32_t>(at.column, 1),
                     severity, diagnostic.message);
}

void DiagnosticList::add(Severity severity, SourceLocation location, std::string message,
                         Cause cause) {
  Diagnostic diagnostic{severity, std::move(location), std::move(message), cause};
  if (!seen_.insert(format_diagnostic(diagnostic)).second) return;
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
