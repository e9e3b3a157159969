// The syntax tree of a scene file, as the parser builds it and `storey fmt` prints it back.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "lexer.hpp"
#include "storey/script/value.hpp"

namespace storey::script::detail {

struct Position {
  std::uint32_t line = 0;
  std::uint32_t column = 0;
};

struct Expr;
using ExprPtr = std::unique_ptr<Expr>;

struct Expr {
  enum class Kind { kNumber, kString, kName, kTuple, kList, kUnary, kBinary, kCall, kParen };
  Kind kind = Kind::kNumber;
  Position at;
  std::string text;  // number lexeme, name, function name, operator ("+", "-", ...)
  double number = 0.0;
  Dimension dimension = Dimension::kNone;
  std::string string_value;
  std::vector<ExprPtr> children;  // operands, items, call arguments
};

// An element id, possibly built from parts: desk{i}_{j} is "desk", {i}, "_", {j}.
struct IdTemplate {
  struct Part {
    std::string text;  // literal text, when expr is null
    ExprPtr expr;      // an interpolated expression
  };
  Position at;
  std::vector<Part> parts;
  bool is_literal() const { return parts.size() == 1 && !parts[0].expr; }
};

struct Param {
  Position at;
  std::string name;
  TokenKind op = TokenKind::kEqual;  // kEqual, kPlusEqual, kMinusEqual, kStarEqual
  ExprPtr value;
};

struct Statement {
  enum class Kind { kInclude, kLet, kAdd, kRemove, kSet, kNavigate, kFor };
  Kind kind = Kind::kAdd;
  Position at;
  std::string keyword;  // as written: "set" or "change"
  std::string subject;  // element kind (add), navigate form (view, path, start)
  Position subject_at;
  std::vector<IdTemplate> ids;
  std::vector<Param> params;
  std::string name;  // let: constant name; for: loop variable
  Position name_at;
  ExprPtr value;                               // let
  ExprPtr range_begin, range_end, range_step;  // for
  std::string path;                            // include
  std::vector<Statement> body;                 // for
  // Layout kept for `storey fmt`: comment lines before the statement, an empty string for a
  // blank line (runs of blank lines are one).
  std::vector<std::string> comments_before;
  std::string trailing_comment;
  std::string end_comment;                       // for: the comment after "end"
  std::vector<std::string> comments_before_end;  // for: lines before "end"
};

struct File {
  std::string path;
  std::vector<Statement> statements;
  std::vector<std::string> trailing_comments;  // lines after the last statement
};

}  // namespace storey::script::detail
