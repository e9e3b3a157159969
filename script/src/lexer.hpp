// The scanner: scene-language text to tokens. Newlines end statements except inside brackets.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "storey/core/diagnostic.hpp"
#include "storey/script/value.hpp"

namespace storey::script::detail {

enum class TokenKind {
  kName,
  kNumber,
  kString,
  kLParen,
  kRParen,
  kLBracket,
  kRBracket,
  kLBrace,
  kRBrace,
  kComma,
  kEqual,
  kPlusEqual,
  kMinusEqual,
  kStarEqual,
  kPlus,
  kMinus,
  kStar,
  kSlash,
  kPercent,
  kDotDot,
  kNewline,
  kComment,
  kEnd,
};

struct Token {
  TokenKind kind = TokenKind::kEnd;
  std::string_view text;  // the lexeme, pointing into the source
  std::uint32_t line = 1;
  std::uint32_t column = 1;
  bool space_before = false;  // whitespace (or line start) separates it from the previous token
  double number = 0.0;        // kNumber: value in metres / radians when a unit is attached
  Dimension dimension = Dimension::kNone;
  // kNumber followed by letters that are no unit ("3ft", "2nd_box"): the column of those letters.
  // The parser reports it: as an unknown unit in a value, as a bad id where an id is expected.
  std::uint32_t bad_unit_column = 0;
  std::string string_value;  // kString: the text with escapes resolved
};

const char* token_kind_name(TokenKind kind);

// Tokens one at a time, as the parser asks for them (no token array for a whole file). After
// the last token it returns kEnd forever; a file that does not end in a newline gets one.
class TokenStream {
 public:
  TokenStream(std::string_view source, const std::string& path, DiagnosticList& diagnostics);
  ~TokenStream();
  TokenStream(const TokenStream&) = delete;
  TokenStream& operator=(const TokenStream&) = delete;
  Token next();
  std::size_t offset() const;  // bytes of the source scanned so far

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// Scans the whole source. Problems (an unknown character, an unterminated string, an unknown
// unit) go to diagnostics and the scanner carries on at the next character.
std::vector<Token> scan(std::string_view source, const std::string& path,
                        DiagnosticList& diagnostics);

}  // namespace storey::script::detail
