// Recursive-descent parser of the scene language (grammar in docs/scene-language.md).
#include "parser.hpp"

#include <fmt/format.h>

namespace storey::script::detail {
namespace {

constexpr int kMaxExpressionDepth = 64;  // deeper nesting is an error, not a stack overflow
constexpr int kMaxChain = 1000;          // operands in one a + b + ... chain (trees are recursive)
constexpr int kMaxLoopDepth = 64;        // nested for loops

class Parser {
 public:
  Parser(std::string_view source, const std::string& path, DiagnosticList& diagnostics)
      : tokens_(source, path, diagnostics), path_(path), diagnostics_(diagnostics) {
    current_ = tokens_.next();
  }

  File run() {
    File file;
    file.path = path_;
    Layout layout;
    parse_block(file.statements, layout, /*in_loop=*/false);
    file.trailing_comments = std::move(layout.comments);
    return file;
  }

 private:
  struct SyntaxError {};
  // Comment lines and blank lines ("") seen since the last statement.
  struct Layout {
    std::vector<std::string> comments;
    int newlines = 0;
  };

  // The current token, and the one just consumed. References to them are valid only until
  // the next advance(), so callers that keep a token copy it.
  const Token& peek() const { return current_; }
  const Token& previous() const { return previous_; }
  bool check(TokenKind kind) const { return peek().kind == kind; }
  const Token& advance() {
    if (!check(TokenKind::kEnd)) {
      previous_ = std::move(current_);
      current_ = tokens_.next();
    }
    return previous();
  }
  // Comments inside a statement (in a bracketed list) are kept for fmt as comments before it.
  // Outside brackets a comment ends the statement (it is the trailing comment).
  void skip_inner_comments() {
    if (brackets_ == 0) return;
    while (check(TokenKind::kComment)) inner_comments_.emplace_back(advance().text);
  }
  bool match(TokenKind kind) {
    skip_inner_comments();
    if (!check(kind)) return false;
    advance();
    return true;
  }
  static Position at(const Token& t) { return {t.line, t.column}; }

  [[noreturn]] void fail(const Token& t, const std::string& message) {
    diagnostics_.error({path_, t.line, t.column}, message);
    throw SyntaxError{};
  }
  std::string describe(const Token& t) const {
    if (t.kind == TokenKind::kNewline || t.kind == TokenKind::kEnd) return token_kind_name(t.kind);
    return fmt::format("'{}'", t.text);
  }
  const Token& expect(TokenKind kind, const char* what) {
    skip_inner_comments();
    if (!check(kind)) fail(peek(), fmt::format("expected {}, found {}", what, describe(peek())));
    return advance();
  }

  void skip_to_line_end() {
    while (!check(TokenKind::kNewline) && !check(TokenKind::kEnd)) advance();
  }

  // Statements up to "end" (in a loop) or the end of the file.
  void parse_block(std::vector<Statement>& out, Layout& layout, bool in_loop) {
    Statement statement;
    while (parse_one(statement, layout, in_loop, !out.empty())) out.push_back(std::move(statement));
  }

  // The next statement of the block into `out`, with the comments before it; false at the end of
  // the file (or at "end" in a loop). A statement with a syntax error is reported and skipped.
  bool parse_one(Statement& out, Layout& layout, bool in_loop, bool after_statement) {
    while (true) {
      if (check(TokenKind::kEnd)) return false;
      if (check(TokenKind::kNewline)) {
        advance();
        const bool after_something = after_statement || !layout.comments.empty();
        if (++layout.newlines >= 2 && after_something &&
            (layout.comments.empty() || !layout.comments.back().empty())) {
          layout.comments.emplace_back();
        }
        continue;
      }
      if (check(TokenKind::kComment)) {
        layout.comments.emplace_back(advance().text);
        layout.newlines = 0;
        continue;
      }
      if (in_loop && check(TokenKind::kName) && peek().text == "end") return false;
      bool ok = true;
      inner_comments_.clear();
      depth_ = 0;
      brackets_ = 0;
      try {
        out = parse_statement();
        if (!check(TokenKind::kComment) && !check(TokenKind::kNewline) && !check(TokenKind::kEnd)) {
          fail(peek(), fmt::format("expected end of line, found {}", describe(peek())));
        }
        if (check(TokenKind::kComment)) {
          (out.kind == Statement::Kind::kFor ? out.end_comment : out.trailing_comment) =
              std::string(advance().text);
        }
      } catch (const SyntaxError&) {
        ok = false;
        skip_to_line_end();
      }
      layout.newlines = 0;
      if (!ok) {
        after_statement = true;
        continue;
      }
      out.comments_before = std::move(layout.comments);
      out.comments_before.insert(out.comments_before.end(), inner_comments_.begin(),
                                 inner_comments_.end());
      layout = Layout{};
      return true;
    }
  }

 public:
  std::size_t offset() const { return tokens_.offset(); }

  // Top-level statements one at a time (the interpreter runs each before the next is parsed).
  bool next_top_level(Statement& out) {
    const bool produced = parse_one(out, top_layout_, /*in_loop=*/false, produced_any_);
    produced_any_ = produced_any_ || produced;
    return produced;
  }

 private:
  Layout top_layout_;
  bool produced_any_ = false;

  Statement parse_statement() {
    const Token head = expect(TokenKind::kName,
                              "a statement (add, remove, set, change, navigate, "
                              "let, for or include)");
    Statement s;
    s.at = at(head);
    s.keyword = std::string(head.text);
    const std::string_view word = head.text;
    if (word == "add") {
      s.kind = Statement::Kind::kAdd;
      const Token kind = expect(TokenKind::kName, "an element kind after 'add'");
      s.subject = std::string(kind.text);
      s.subject_at = at(kind);
      s.ids.push_back(parse_id());
      parse_params(s);
    } else if (word == "remove") {
      s.kind = Statement::Kind::kRemove;
      s.ids.push_back(parse_id());
      while (check(TokenKind::kName) || check(TokenKind::kLBrace)) s.ids.push_back(parse_id());
    } else if (word == "set" || word == "change") {
      s.kind = Statement::Kind::kSet;
      s.ids.push_back(parse_id());
      parse_params(s);
    } else if (word == "navigate") {
      s.kind = Statement::Kind::kNavigate;
      const Token form = expect(TokenKind::kName, "'view', 'path' or 'start' after 'navigate'");
      s.subject = std::string(form.text);
      s.subject_at = at(form);
      if (s.subject != "view" && s.subject != "path" && s.subject != "start") {
        fail(form,
             fmt::format("unknown navigate form '{}' (expected view, path or start)", form.text));
      }
      s.ids.push_back(parse_id());
      if (s.subject != "start") parse_params(s);
    } else if (word == "let") {
      s.kind = Statement::Kind::kLet;
      const Token name = expect(TokenKind::kName, "a constant name after 'let'");
      s.name = std::string(name.text);
      s.name_at = at(name);
      expect(TokenKind::kEqual, "'=' after the constant name");
      s.value = parse_expr();
    } else if (word == "for") {
      s.kind = Statement::Kind::kFor;
      if (loop_depth_ >= kMaxLoopDepth)
        fail(head, fmt::format("loops nested deeper than {}", kMaxLoopDepth));
      // A mistake in the header still consumes the body up to its "end", so that the body's
      // lines are not run (and reported) as if they stood outside the loop.
      bool header_ok = true;
      try {
        const Token name = expect(TokenKind::kName, "a loop variable after 'for'");
        s.name = std::string(name.text);
        s.name_at = at(name);
        const Token in = expect(TokenKind::kName, "'in' after the loop variable");
        if (in.text != "in") fail(in, fmt::format("expected 'in', found '{}'", in.text));
        s.range_begin = parse_expr();
        expect(TokenKind::kDotDot, "'..' between the first and the last value");
        s.range_end = parse_expr();
        if (check(TokenKind::kName) && peek().text == "step") {
          advance();
          s.range_step = parse_expr();
        }
        if (check(TokenKind::kComment)) s.trailing_comment = std::string(advance().text);
        expect(TokenKind::kNewline, "end of line after the loop range");
      } catch (const SyntaxError&) {
        header_ok = false;
        skip_to_line_end();
      }
      Layout layout;
      ++loop_depth_;
      try {
        parse_block(s.body, layout, /*in_loop=*/true);
      } catch (...) {
        --loop_depth_;
        throw;
      }
      --loop_depth_;
      if (!check(TokenKind::kName) || peek().text != "end") {
        diagnostics_.error({path_, s.at.line, s.at.column},
                           "'for' loop is not closed: 'end' expected before the end of the file");
        throw SyntaxError{};
      }
      s.comments_before_end = std::move(layout.comments);
      advance();  // end
      if (!header_ok) {
        skip_to_line_end();
        throw SyntaxError{};
      }
    } else if (word == "include") {
      s.kind = Statement::Kind::kInclude;
      const Token path = expect(TokenKind::kString, "a file name in double quotes after 'include'");
      s.path = path.string_value;
      s.subject_at = at(path);
    } else if (word == "end") {
      fail(head, "'end' without a 'for' loop to close");
    } else {
      fail(head, fmt::format("unknown statement '{}' (expected add, remove, set, change, navigate, "
                             "let, for or include)",
                             word));
    }
    return s;
  }

  IdTemplate parse_id() {
    skip_inner_comments();
    IdTemplate id;
    id.at = at(peek());
    if (check(TokenKind::kNumber)) {
      fail(peek(),
           fmt::format("an id starts with a letter or '_', not a digit: {}", describe(peek())));
    }
    if (!check(TokenKind::kName) && !check(TokenKind::kLBrace)) {
      fail(peek(), fmt::format("expected an id, found {}", describe(peek())));
    }
    bool first = true;
    while (true) {
      const bool adjacent = first || !peek().space_before;
      if (!adjacent) break;
      if (check(TokenKind::kName) || (!first && check(TokenKind::kNumber))) {
        const Token t = advance();
        if (!id.parts.empty() && !id.parts.back().expr) {
          id.parts.back().text += t.text;
        } else {
          id.parts.push_back({std::string(t.text), nullptr});
        }
      } else if (check(TokenKind::kLBrace)) {
        advance();
        ExprPtr expr = parse_expr();
        expect(TokenKind::kRBrace, "'}' to close the id's {expression}");
        id.parts.push_back({"", std::move(expr)});
      } else {
        break;
      }
      first = false;
    }
    return id;
  }

  void parse_params(Statement& s) {
    while (true) {
      skip_inner_comments();
      if (check(TokenKind::kNewline) || check(TokenKind::kEnd) || check(TokenKind::kComment)) {
        return;
      }
      const Token name = expect(TokenKind::kName, "a parameter (name=value)");
      Param p;
      p.at = at(name);
      p.name = std::string(name.text);
      skip_inner_comments();
      const TokenKind op = peek().kind;
      if (op != TokenKind::kEqual && op != TokenKind::kPlusEqual && op != TokenKind::kMinusEqual &&
          op != TokenKind::kStarEqual) {
        fail(peek(),
             fmt::format("expected '=' after parameter '{}', found {}", p.name, describe(peek())));
      }
      advance();
      p.op = op;
      p.value = parse_expr();
      s.params.push_back(std::move(p));
    }
  }

  ExprPtr make(Expr::Kind kind, const Token& t) {
    auto e = std::make_unique<Expr>();
    e->kind = kind;
    e->at = at(t);
    e->text = std::string(t.text);
    return e;
  }

  ExprPtr parse_expr() {
    if (++depth_ > kMaxExpressionDepth) {
      fail(peek(), fmt::format("expression nested deeper than {} levels", kMaxExpressionDepth));
    }
    ExprPtr left = parse_term();
    int operands = 1;
    while (true) {
      skip_inner_comments();
      if (!check(TokenKind::kPlus) && !check(TokenKind::kMinus)) break;
      if (++operands > kMaxChain)
        fail(peek(), fmt::format("expression has more than {} terms", kMaxChain));
      const Token op = advance();
      ExprPtr e = make(Expr::Kind::kBinary, op);
      e->children.push_back(std::move(left));
      e->children.push_back(parse_term());
      left = std::move(e);
    }
    --depth_;
    return left;
  }

  ExprPtr parse_term() {
    ExprPtr left = parse_unary();
    int operands = 1;
    while (true) {
      skip_inner_comments();
      if (!check(TokenKind::kStar) && !check(TokenKind::kSlash) && !check(TokenKind::kPercent)) {
        break;
      }
      if (++operands > kMaxChain)
        fail(peek(), fmt::format("expression has more than {} factors", kMaxChain));
      const Token op = advance();
      ExprPtr e = make(Expr::Kind::kBinary, op);
      e->children.push_back(std::move(left));
      e->children.push_back(parse_unary());
      left = std::move(e);
    }
    return left;
  }

  ExprPtr parse_unary() {
    skip_inner_comments();
    if (check(TokenKind::kMinus) || check(TokenKind::kPlus)) {
      const Token op = advance();
      if (++depth_ > kMaxExpressionDepth) {
        fail(op, fmt::format("expression nested deeper than {} levels", kMaxExpressionDepth));
      }
      ExprPtr e = make(Expr::Kind::kUnary, op);
      e->children.push_back(parse_unary());
      --depth_;
      return e;
    }
    return parse_primary();
  }

  ExprPtr parse_primary() {
    skip_inner_comments();
    const Token t = peek();
    switch (t.kind) {
      case TokenKind::kNumber: {
        if (t.bad_unit_column != 0) {
          const std::string_view suffix = t.text.substr(t.bad_unit_column - t.column);
          diagnostics_.error({path_, t.line, t.bad_unit_column},
                             fmt::format("unknown unit '{}' (use m, cm, mm, deg or rad)", suffix));
          throw SyntaxError{};
        }
        advance();
        ExprPtr e = make(Expr::Kind::kNumber, t);
        e->number = t.number;
        e->dimension = t.dimension;
        return e;
      }
      case TokenKind::kString: {
        advance();
        ExprPtr e = make(Expr::Kind::kString, t);
        e->string_value = t.string_value;
        return e;
      }
      case TokenKind::kName: {
        advance();
        if (check(TokenKind::kLParen) && !peek().space_before) {
          ExprPtr call = make(Expr::Kind::kCall, t);
          advance();
          ++brackets_;
          if (!match(TokenKind::kRParen)) {
            do {
              call->children.push_back(parse_expr());
            } while (match(TokenKind::kComma));
            expect(TokenKind::kRParen, "')' to close the argument list");
          }
          --brackets_;
          return call;
        }
        return make(Expr::Kind::kName, t);
      }
      case TokenKind::kLParen: {
        advance();
        ++brackets_;
        ExprPtr first = parse_expr();
        if (match(TokenKind::kComma)) {
          ExprPtr tuple = make(Expr::Kind::kTuple, t);
          tuple->children.push_back(std::move(first));
          do {
            skip_inner_comments();
            if (check(TokenKind::kRParen)) break;  // trailing comma
            tuple->children.push_back(parse_expr());
          } while (match(TokenKind::kComma));
          expect(TokenKind::kRParen, "')' to close the tuple");
          --brackets_;
          return tuple;
        }
        expect(TokenKind::kRParen, "')'");
        --brackets_;
        ExprPtr paren = make(Expr::Kind::kParen, t);
        paren->children.push_back(std::move(first));
        return paren;
      }
      case TokenKind::kLBracket: {
        advance();
        ++brackets_;
        ExprPtr list = make(Expr::Kind::kList, t);
        if (!match(TokenKind::kRBracket)) {
          do {
            skip_inner_comments();
            if (check(TokenKind::kRBracket)) break;  // trailing comma
            list->children.push_back(parse_expr());
          } while (match(TokenKind::kComma));
          expect(TokenKind::kRBracket, "']' to close the list");
        }
        --brackets_;
        return list;
      }
      default:
        fail(t, fmt::format("expected a value, found {}", describe(t)));
    }
  }

  TokenStream tokens_;
  Token current_;
  Token previous_;
  const std::string& path_;
  DiagnosticList& diagnostics_;
  int depth_ = 0;
  int loop_depth_ = 0;
  int brackets_ = 0;  // open ( and [ around the current token
  std::vector<std::string> inner_comments_;
};

}  // namespace

File parse(std::string_view source, const std::string& path, DiagnosticList& diagnostics) {
  return Parser(source, path, diagnostics).run();
}

struct StatementStream::Impl {
  Impl(std::string_view source, const std::string& path, DiagnosticList& diagnostics)
      : parser(source, path, diagnostics) {}
  Parser parser;
};

StatementStream::StatementStream(std::string_view source, const std::string& path,
                                 DiagnosticList& diagnostics)
    : impl_(std::make_unique<Impl>(source, path, diagnostics)) {}
StatementStream::~StatementStream() = default;
bool StatementStream::next(Statement& out) {
  return impl_->parser.next_top_level(out);
}
std::size_t StatementStream::offset() const {
  return impl_->parser.offset();
}

}  // namespace storey::script::detail
