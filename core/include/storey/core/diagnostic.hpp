// Diagnostics: problems in input a user wrote or recorded, collected in a list so that one run
// reports all of them. Only the command line turns them into text and an exit status.
#pragma once

#include <cstdint>
#include <string>
#include <string_view>
#include <unordered_set>
#include <vector>

namespace storey {

enum class Severity { kError, kWarning, kNote };

// What an error comes from: the input (a file a user wrote or recorded, a wrong value) or the
// system (a file that cannot be read or written: a missing directory, a full disk, no rights).
// A caller may retry or report the second kind differently; both read alike as text.
enum class Cause { kInput, kIo };

// A place in a source file. line and column are 1-based; 0 means "the whole file".
struct SourceLocation {
  std::string path;
  std::uint32_t line = 0;
  std::uint32_t column = 0;
};

struct Diagnostic {
  Severity severity = Severity::kError;
  SourceLocation location;
  std::string message;
  Cause cause = Cause::kInput;
};

// Renders "path:line:col: error: message" (or "path: error: message" without a line), the path
// and message escaped by escape_for_terminal.
std::string format_diagnostic(const Diagnostic& diagnostic);

// Text that is safe to print: printable ASCII and well-formed UTF-8 stay; tab, newline and
// carriage return become \t, \n, \r; every other control byte (ESC, NUL, DEL, C1) and every
// byte of invalid UTF-8 becomes \xNN.
std::string escape_for_terminal(std::string_view text);

class DiagnosticList {
 public:
  static constexpr std::size_t kMaxItems = 200;
  // Adds a diagnostic unless the same one (place, severity and text) is already in the list:
  // an error inside a loop body is reported once, not once per iteration. After kMaxItems the
  // list only counts errors, so that a generated file full of mistakes stays readable.
  void add(Severity severity, SourceLocation location, std::string message,
           Cause cause = Cause::kInput);
  void error(SourceLocation location, std::string message) {
    add(Severity::kError, std::move(location), std::move(message));
  }
  // An error of the system, not of the input (Cause::kIo).
  void io_error(SourceLocation location, std::string message) {
    add(Severity::kError, std::move(location), std::move(message), Cause::kIo);
  }
  void warning(SourceLocation location, std::string message) {
    add(Severity::kWarning, std::move(location), std::move(message));
  }
  void append(const DiagnosticList& other);

  bool has_errors() const { return error_count_ > 0; }
  // Whether an error is the system's (Cause::kIo) rather than the input's.
  bool has_io_errors() const { return io_error_count_ > 0; }
  std::size_t error_count() const { return error_count_; }
  // Errors found beyond kMaxItems, counted but not kept.
  std::size_t dropped_count() const { return dropped_; }
  bool empty() const { return items_.empty(); }
  const std::vector<Diagnostic>& items() const { return items_; }
  // All diagnostics, one per line, in the order they were found.
  std::string to_string() const;

 private:
  std::vector<Diagnostic> items_;
  std::unordered_set<std::string> seen_;  // formatted diagnostics already in items_
  std::size_t error_count_ = 0;
  std::size_t io_error_count_ = 0;
  std::size_t dropped_ = 0;
};

}  // namespace storey
