// `storey fmt`: prints a parsed scene file in the canonical layout.
#include <fmt/format.h>

#include "parser.hpp"
#include "storey/script/format.hpp"

namespace storey::script {
namespace {

using detail::Expr;
using detail::IdTemplate;
using detail::Statement;
using detail::TokenKind;

std::string expr_text(const Expr& e) {
  auto join = [](const Expr& parent) {
    std::string out;
    for (std::size_t i = 0; i < parent.children.size(); ++i) {
      if (i > 0) out += ", ";
      out += expr_text(*parent.children[i]);
    }
    return out;
  };
  switch (e.kind) {
    case Expr::Kind::kNumber:
    case Expr::Kind::kName:
    case Expr::Kind::kString:
      return e.text;
    case Expr::Kind::kParen:
      return "(" + expr_text(*e.children[0]) + ")";
    case Expr::Kind::kTuple:
      return "(" + join(e) + ")";
    case Expr::Kind::kList:
      return "[" + join(e) + "]";
    case Expr::Kind::kCall:
      return e.text + "(" + join(e) + ")";
    case Expr::Kind::kUnary:
      return e.text + expr_text(*e.children[0]);
    case Expr::Kind::kBinary:
      return expr_text(*e.children[0]) + " " + e.text + " " + expr_text(*e.children[1]);
  }
  return "";
}

std::string id_text(const IdTemplate& id) {
  std::string out;
  for (const IdTemplate::Part& part : id.parts) {
    out += part.expr ? "{" + expr_text(*part.expr) + "}" : part.text;
  }
  return out;
}

const char* op_text(TokenKind op) {
  switch (op) {
    case TokenKind::kPlusEqual:
      return "+=";
    case TokenKind::kMinusEqual:
      return "-=";
    case TokenKind::kStarEqual:
      return "*=";
    default:
      return "=";
  }
}

std::string trim_right(std::string s) {
  while (!s.empty() && (s.back() == ' ' || s.back() == '\t' || s.back() == '\r')) s.pop_back();
  return s;
}

class Printer {
 public:
  std::string run(const detail::File& file) {
    block(file.statements, 0);
    lines(file.trailing_comments, "");
    return out_;
  }

 private:
  void block(const std::vector<Statement>& statements, int depth) {
    for (const Statement& s : statements) statement(s, depth);
  }

  // Comment lines; "" is a blank line, dropped at the start of the output and at the end.
  void lines(const std::vector<std::string>& comments, const std::string& indent,
             bool before_statement = false) {
    for (std::size_t i = 0; i < comments.size(); ++i) {
      if (comments[i].empty()) {
        const bool last = i + 1 == comments.size();
        if (!out_.empty() && !(last && !before_statement)) out_ += "\n";
      } else {
        out_ += indent + trim_right(comments[i]) + "\n";
      }
    }
  }

  static constexpr std::size_t kMaxColumns = 100;

  // Whether the statement on one line would pass kMaxColumns and has a list to break up.
  static bool too_long(const Statement& s, const std::string& indent) {
    std::size_t length = indent.size() + s.keyword.size() + s.subject.size() + 2;
    bool has_list = false;
    for (const IdTemplate& id : s.ids) length += id_text(id).size() + 1;
    for (const detail::Param& p : s.params) {
      length += p.name.size() + 2 + expr_text(*p.value).size();
      has_list = has_list || (p.value->kind == Expr::Kind::kList && p.value->children.size() >= 2);
    }
    if (s.kind == Statement::Kind::kLet) {
      length += s.name.size() + 3 + expr_text(*s.value).size();
      has_list = s.value->kind == Expr::Kind::kList && s.value->children.size() >= 2;
    }
    return has_list && length > kMaxColumns;
  }

  void statement(const Statement& s, int depth) {
    const std::string indent(static_cast<std::size_t>(depth) * 2, ' ');
    lines(s.comments_before, indent, /*before_statement=*/true);
    std::string line = indent + s.keyword;
    // A statement longer than kMaxColumns puts the items of its lists one per line.
    const bool wrap = too_long(s, indent);
    auto value = [&](const Expr& e) {
      if (!wrap || e.kind != Expr::Kind::kList || e.children.size() < 2) return expr_text(e);
      std::string out = "[\n";
      for (const auto& item : e.children) out += indent + "  " + expr_text(*item) + ",\n";
      return out + indent + "]";
    };
    auto params = [&] {
      for (const detail::Param& p : s.params)
        line += " " + p.name + op_text(p.op) + value(*p.value);
    };
    switch (s.kind) {
      case Statement::Kind::kAdd:
        line += " " + s.subject + " " + id_text(s.ids.front());
        params();
        break;
      case Statement::Kind::kNavigate:
        line += " " + s.subject + " " + id_text(s.ids.front());
        params();
        break;
      case Statement::Kind::kRemove:
        for (const IdTemplate& id : s.ids) line += " " + id_text(id);
        break;
      case Statement::Kind::kSet:
        line += " " + id_text(s.ids.front());
        params();
        break;
      case Statement::Kind::kLet:
        line += " " + s.name + " = " + value(*s.value);
        break;
      case Statement::Kind::kInclude: {
        line += " \"";
        for (char c : s.path) {
          if (c == '\n') {
            line += "\\n";
            continue;
          }
          if (c == '\t') {
            line += "\\t";
            continue;
          }
          if (c == '"' || c == '\\') line += '\\';
          line += c;
        }
        line += "\"";
        break;
      }
      case Statement::Kind::kFor:
        line += " " + s.name + " in " + expr_text(*s.range_begin) + ".." + expr_text(*s.range_end);
        if (s.range_step) line += " step " + expr_text(*s.range_step);
        break;
    }
    if (!s.trailing_comment.empty()) line += "  " + trim_right(s.trailing_comment);
    out_ += line + "\n";
    if (s.kind == Statement::Kind::kFor) {
      block(s.body, depth + 1);
      lines(s.comments_before_end, indent + "  ");
      out_ +=
          indent + "end" + (s.end_comment.empty() ? "" : "  " + trim_right(s.end_comment)) + "\n";
    }
  }

  std::string out_;
};

}  // namespace

std::optional<std::string> format_script(std::string_view source, const std::string& path,
                                         DiagnosticList& diagnostics) {
  DiagnosticList local;
  const detail::File file = detail::parse(source, path, local);
  diagnostics.append(local);
  if (local.has_errors()) return std::nullopt;
  return Printer().run(file);
}

}  // namespace storey::script
