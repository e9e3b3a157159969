// The parser: tokens to a syntax tree. A syntax error skips the rest of its line, so that one
// mistake gives one diagnostic and the following lines are still checked.
#pragma once

#include <memory>
#include <string>
#include <string_view>

#include "ast.hpp"
#include "storey/core/diagnostic.hpp"

namespace storey::script::detail {

File parse(std::string_view source, const std::string& path, DiagnosticList& diagnostics);

// The top-level statements of a file one at a time, so that a long generated script is never
// held whole as a tree: the interpreter checks and runs each statement, then parses the next.
// The source and path must outlive the stream.
class StatementStream {
 public:
  StatementStream(std::string_view source, const std::string& path, DiagnosticList& diagnostics);
  ~StatementStream();
  StatementStream(const StatementStream&) = delete;
  StatementStream& operator=(const StatementStream&) = delete;
  bool next(Statement& out);   // false at the end of the file
  std::size_t offset() const;  // bytes of the source read so far

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace storey::script::detail
