// The scanner of the scene language (clox-style: one pass, one token at a time).
#include "lexer.hpp"

#include <fmt/format.h>

#include <charconv>
#include <numbers>

namespace storey::script::detail {

const char* token_kind_name(TokenKind kind) {
  switch (kind) {
    case TokenKind::kName:
      return "name";
    case TokenKind::kNumber:
      return "number";
    case TokenKind::kString:
      return "string";
    case TokenKind::kLParen:
      return "'('";
    case TokenKind::kRParen:
      return "')'";
    case TokenKind::kLBracket:
      return "'['";
    case TokenKind::kRBracket:
      return "']'";
    case TokenKind::kLBrace:
      return "'{'";
    case TokenKind::kRBrace:
      return "'}'";
    case TokenKind::kComma:
      return "','";
    case TokenKind::kEqual:
      return "'='";
    case TokenKind::kPlusEqual:
      return "'+='";
    case TokenKind::kMinusEqual:
      return "'-='";
    case TokenKind::kStarEqual:
      return "'*='";
    case TokenKind::kPlus:
      return "'+'";
    case TokenKind::kMinus:
      return "'-'";
    case TokenKind::kStar:
      return "'*'";
    case TokenKind::kSlash:
      return "'/'";
    case TokenKind::kPercent:
      return "'%'";
    case TokenKind::kDotDot:
      return "'..'";
    case TokenKind::kNewline:
      return "end of line";
    case TokenKind::kComment:
      return "comment";
    case TokenKind::kEnd:
      return "end of file";
  }
  return "token";
}

namespace {

bool is_name_start(char c) {
  return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || c == '_';
}
bool is_digit(char c) {
  return c >= '0' && c <= '9';
}
bool is_name_char(char c) {
  return is_name_start(c) || is_digit(c);
}

struct Unit {
  std::string_view suffix;
  double factor;
  Dimension dimension;
};
constexpr Unit kUnits[] = {
    {"m", 1.0, Dimension::kLength},    {"cm", 0.01, Dimension::kLength},
    {"mm", 0.001, Dimension::kLength}, {"deg", std::numbers::pi / 180.0, Dimension::kAngle},
    {"rad", 1.0, Dimension::kAngle},
};

class Scanner {
 public:
  Scanner(std::string_view source, const std::string& path, DiagnosticList& diagnostics)
      : source_(source), path_(path), diagnostics_(diagnostics) {}

  std::size_t offset() const { return pos_; }

  Token next_token() {
    while (true) {
      if (finished_) return end_token();
      const std::size_t before = pos_;
      skip_blanks();
      if (pos_ != before) space_before_ = true;
      if (at_end()) {
        if (emitted_any_ && last_kind_ != TokenKind::kNewline) {
          last_kind_ = TokenKind::kNewline;
          Token newline = end_token();
          newline.kind = TokenKind::kNewline;
          return newline;
        }
        finished_ = true;
        return end_token();
      }
      Token token = next();
      if (token.kind == TokenKind::kEnd) {  // an error was reported; the character is skipped
        space_before_ = true;
        continue;
      }
      token.space_before = space_before_;
      space_before_ = token.kind == TokenKind::kNewline;
      if (token.kind == TokenKind::kNewline && depth_ > 0) {
        // Inside ( or [ a newline continues the statement, unless the next line starts a new
        // statement: then a bracket was left open, and the parser reports it on its own line
        // instead of the rest of the file becoming one statement.
        if (!next_line_starts_statement()) continue;
        depth_ = 0;
      }
      emitted_any_ = true;
      last_kind_ = token.kind;
      return token;
    }
  }

 private:
  bool at_end() const { return pos_ >= source_.size(); }
  char peek(std::size_t ahead = 0) const {
    return pos_ + ahead < source_.size() ? source_[pos_ + ahead] : '\0';
  }
  std::uint32_t column() const { return static_cast<std::uint32_t>(pos_ - line_start_ + 1); }

  void skip_blanks() {
    while (!at_end()) {
      const char c = peek();
      if (c == ' ' || c == '\t' || c == '\r') {
        ++pos_;
      } else if (c == '\\' && (peek(1) == '\n' || (peek(1) == '\r' && peek(2) == '\n'))) {
        // A backslash at the end of a line continues the statement on the next line.
        pos_ += peek(1) == '\n' ? 2 : 3;
        ++line_;
        line_start_ = pos_;
      } else {
        break;
      }
    }
  }

  bool next_line_starts_statement() const {
    std::size_t p = pos_;
    while (p < source_.size() && (source_[p] == ' ' || source_[p] == '\t')) ++p;
    std::size_t end = p;
    while (end < source_.size() && is_name_char(source_[end])) ++end;
    const std::string_view word = source_.substr(p, end - p);
    for (std::string_view keyword :
         {"add", "remove", "set", "change", "navigate", "let", "for", "end", "include"}) {
      if (word == keyword &&
          (end >= source_.size() || source_[end] == ' ' || source_[end] == '\t' ||
           source_[end] == '\n' || source_[end] == '\r')) {
        return true;
      }
    }
    return false;
  }

  void error(std::uint32_t col, std::string message) {
    diagnostics_.error({path_, line_, col}, std::move(message));
  }

  Token make(TokenKind kind, std::size_t start, std::uint32_t col) {
    Token t;
    t.kind = kind;
    t.text = source_.substr(start, pos_ - start);
    t.line = line_;
    t.column = col;
    return t;
  }

  Token next() {
    const std::size_t start = pos_;
    const std::uint32_t col = column();
    const char c = source_[pos_++];
    switch (c) {
      case '\n': {
        Token t = make(TokenKind::kNewline, start, col);
        ++line_;
        line_start_ = pos_;
        return t;
      }
      case '#': {
        while (!at_end() && peek() != '\n') ++pos_;
        return make(TokenKind::kComment, start, col);
      }
      case '(':
        ++depth_;
        return make(TokenKind::kLParen, start, col);
      case '[':
        ++depth_;
        return make(TokenKind::kLBracket, start, col);
      case ')':
        if (depth_ > 0) --depth_;
        return make(TokenKind::kRParen, start, col);
      case ']':
        if (depth_ > 0) --depth_;
        return make(TokenKind::kRBracket, start, col);
      case '{':
        return make(TokenKind::kLBrace, start, col);
      case '}':
        return make(TokenKind::kRBrace, start, col);
      case ',':
        return make(TokenKind::kComma, start, col);
      case '=':
        return make(TokenKind::kEqual, start, col);
      case '%':
        return make(TokenKind::kPercent, start, col);
      case '/':
        return make(TokenKind::kSlash, start, col);
      case '+':
        if (peek() == '=') {
          ++pos_;
          return make(TokenKind::kPlusEqual, start, col);
        }
        return make(TokenKind::kPlus, start, col);
      case '-':
        if (peek() == '=') {
          ++pos_;
          return make(TokenKind::kMinusEqual, start, col);
        }
        return make(TokenKind::kMinus, start, col);
      case '*':
        if (peek() == '=') {
          ++pos_;
          return make(TokenKind::kStarEqual, start, col);
        }
        return make(TokenKind::kStar, start, col);
      case '.':
        if (peek() == '.') {
          ++pos_;
          return make(TokenKind::kDotDot, start, col);
        }
        if (is_digit(peek())) return number(start, col);
        break;
      case '"':
        return string(start, col);
      default:
        if (is_digit(c)) return number(start, col);
        if (is_name_start(c)) {
          while (!at_end() && is_name_char(peek())) ++pos_;
          return make(TokenKind::kName, start, col);
        }
        break;
    }
    if (static_cast<unsigned char>(c) >= 0x80) {
      // Skip the rest of a UTF-8 sequence so that one wrong character gives one error.
      while (!at_end() && (static_cast<unsigned char>(peek()) & 0xC0) == 0x80) ++pos_;
      error(col, "unexpected character outside a string or comment");
    } else if (c == '\0' || c < 0x20 || c == 0x7f) {
      error(col, fmt::format("unexpected control character 0x{:02x}", static_cast<int>(c)));
    } else {
      error(col, fmt::format("unexpected character '{}'", c));
    }
    Token t;
    t.kind = TokenKind::kEnd;
    return t;
  }

  Token number(std::size_t start, std::uint32_t col) {
    pos_ = start;
    while (is_digit(peek())) ++pos_;
    if (peek() == '.' && is_digit(peek(1))) {
      ++pos_;
      while (is_digit(peek())) ++pos_;
    } else if (peek() == '.' && peek(1) != '.' && pos_ > start) {
      ++pos_;  // "2." is a number; "0..5" is a range
    }
    if ((peek() == 'e' || peek() == 'E') &&
        (is_digit(peek(1)) || ((peek(1) == '+' || peek(1) == '-') && is_digit(peek(2))))) {
      pos_ += 2;
      while (is_digit(peek())) ++pos_;
    }
    const std::size_t digits_end = pos_;
    double value = 0.0;
    const auto [ptr, ec] =
        std::from_chars(source_.data() + start, source_.data() + digits_end, value);
    (void)ptr;
    Token t;
    if (ec != std::errc()) {
      while (is_name_char(peek())) ++pos_;
      t = make(TokenKind::kNumber, start, col);
      error(col, fmt::format("number '{}' is out of range", t.text));
      return t;
    }
    Dimension dimension = Dimension::kNone;
    std::uint32_t bad_unit = 0;
    if (is_name_start(peek())) {
      const std::size_t unit_start = pos_;
      while (is_name_char(peek())) ++pos_;
      const std::string_view suffix = source_.substr(unit_start, pos_ - unit_start);
      bool known = false;
      for (const Unit& unit : kUnits) {
        if (unit.suffix == suffix) {
          value *= unit.factor;
          dimension = unit.dimension;
          known = true;
        }
      }
      if (!known) bad_unit = col + static_cast<std::uint32_t>(unit_start - start);
    }
    t = make(TokenKind::kNumber, start, col);
    t.number = value;
    t.dimension = dimension;
    t.bad_unit_column = bad_unit;
    return t;
  }

  Token string(std::size_t start, std::uint32_t col) {
    std::string value;
    while (!at_end() && peek() != '"' && peek() != '\n') {
      char c = source_[pos_++];
      if (c == '\\' && !at_end() && peek() != '\n') {
        const char e = source_[pos_++];
        if (e == 'n') {
          c = '\n';
        } else if (e == 't') {
          c = '\t';
        } else if (e == '"' || e == '\\') {
          c = e;
        } else {
          error(column() - 2, fmt::format("unknown escape '\\{}' in string", e));
          c = e;
        }
      }
      value += c;
    }
    if (peek() != '"') {
      error(col, "unterminated string (a string ends with \" on the same line)");
      Token t = make(TokenKind::kString, start, col);
      t.string_value = std::move(value);
      return t;
    }
    ++pos_;
    // Strings end up in the glTF's JSON, which must be UTF-8.
    if (!valid_utf8(value)) error(col, "string is not valid UTF-8");
    Token t = make(TokenKind::kString, start, col);
    t.string_value = std::move(value);
    return t;
  }

  static bool valid_utf8(std::string_view s) {
    for (std::size_t i = 0; i < s.size();) {
      const auto c = static_cast<unsigned char>(s[i]);
      const int extra = c < 0x80           ? 0
                        : (c >> 5) == 0x6  ? 1
                        : (c >> 4) == 0xE  ? 2
                        : (c >> 3) == 0x1E ? 3
                                           : -1;
      if (extra < 0 || (c == 0xC0 || c == 0xC1) || i + extra >= s.size() + (extra == 0 ? 1 : 0))
        return false;
      for (int k = 1; k <= extra; ++k) {
        if ((static_cast<unsigned char>(s[i + k]) & 0xC0) != 0x80) return false;
      }
      i += static_cast<std::size_t>(extra) + 1;
    }
    return true;
  }

  std::string_view source_;
  const std::string& path_;
  DiagnosticList& diagnostics_;
  std::size_t pos_ = 0;
  std::size_t line_start_ = 0;
  std::uint32_t line_ = 1;
  int depth_ = 0;  // open ( and [ : newlines inside them do not end the statement
  bool space_before_ = true;
  bool emitted_any_ = false;
  bool finished_ = false;
  TokenKind last_kind_ = TokenKind::kNewline;

  Token end_token() const {
    Token end;
    end.kind = TokenKind::kEnd;
    end.line = line_;
    end.column = column();
    end.space_before = true;
    if (line_ > 1 && line_start_ == source_.size()) {
      // The file ends with a newline: "end of file" is the end of its last line, not a line
      // past the end.
      const std::size_t last = source_.size() - 1;  // the final '\n'
      const std::size_t before = last == 0 ? std::string_view::npos : source_.rfind('\n', last - 1);
      const std::size_t start = before == std::string_view::npos ? 0 : before + 1;
      end.line = line_ - 1;
      end.column = static_cast<std::uint32_t>(last - start + 1);
    }
    return end;
  }
};

}  // namespace

struct TokenStream::Impl {
  Impl(std::string_view source, const std::string& path, DiagnosticList& diagnostics)
      : scanner(source, path, diagnostics) {}
  Scanner scanner;
};

TokenStream::TokenStream(std::string_view source, const std::string& path,
                         DiagnosticList& diagnostics)
    : impl_(std::make_unique<Impl>(source, path, diagnostics)) {}
TokenStream::~TokenStream() = default;
Token TokenStream::next() {
  return impl_->scanner.next_token();
}
std::size_t TokenStream::offset() const {
  return impl_->scanner.offset();
}

std::vector<Token> scan(std::string_view source, const std::string& path,
                        DiagnosticList& diagnostics) {
  TokenStream stream(source, path, diagnostics);
  std::vector<Token> tokens;
  do {
    tokens.push_back(stream.next());
  } while (tokens.back().kind != TokenKind::kEnd);
  return tokens;
}

}  // namespace storey::script::detail
