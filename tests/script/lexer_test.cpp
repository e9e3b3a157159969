// The scanner: tokens, units, positions, errors.
#include "lexer.hpp"

#include <gtest/gtest.h>

#include <numbers>

namespace storey::script::detail {
namespace {

std::vector<Token> lex(std::string_view source, DiagnosticList* diagnostics = nullptr) {
  DiagnosticList local;
  return scan(source, "t.scene", diagnostics != nullptr ? *diagnostics : local);
}

std::vector<TokenKind> kinds(const std::vector<Token>& tokens) {
  std::vector<TokenKind> out;
  for (const Token& t : tokens) out.push_back(t.kind);
  return out;
}

TEST(Lexer, ScansAStatementWithPositions) {
  const auto tokens = lex("add wall w1 from=(0, 0)\n");
  using K = TokenKind;
  EXPECT_EQ(kinds(tokens),
            (std::vector<K>{K::kName, K::kName, K::kName, K::kName, K::kEqual, K::kLParen,
                            K::kNumber, K::kComma, K::kNumber, K::kRParen, K::kNewline, K::kEnd}));
  EXPECT_EQ(tokens[2].text, "w1");
  EXPECT_EQ(tokens[2].column, 10u);
  EXPECT_EQ(tokens[3].line, 1u);
}

TEST(Lexer, ConvertsUnitsToMetresAndRadians) {
  const auto tokens = lex("280cm 15mm 2.5m 90deg 1rad 3");
  EXPECT_DOUBLE_EQ(tokens[0].number, 2.8);
  EXPECT_EQ(tokens[0].dimension, Dimension::kLength);
  EXPECT_DOUBLE_EQ(tokens[1].number, 0.015);
  EXPECT_DOUBLE_EQ(tokens[2].number, 2.5);
  EXPECT_DOUBLE_EQ(tokens[3].number, std::numbers::pi / 2);
  EXPECT_EQ(tokens[3].dimension, Dimension::kAngle);
  EXPECT_DOUBLE_EQ(tokens[4].number, 1.0);
  EXPECT_EQ(tokens[5].dimension, Dimension::kNone);
}

TEST(Lexer, MarksAnUnknownUnitAtTheUnitForTheParser) {
  DiagnosticList d;
  const auto tokens = lex("height=3ft", &d);
  EXPECT_FALSE(d.has_errors());
  EXPECT_EQ(tokens[2].kind, TokenKind::kNumber);
  EXPECT_EQ(tokens[2].bad_unit_column, 9u);
}

TEST(Lexer, RangeIsNotADecimalPoint) {
  const auto tokens = lex("0..5");
  ASSERT_GE(tokens.size(), 3u);
  EXPECT_EQ(tokens[0].kind, TokenKind::kNumber);
  EXPECT_EQ(tokens[1].kind, TokenKind::kDotDot);
  EXPECT_DOUBLE_EQ(tokens[2].number, 5.0);
}

TEST(Lexer, NewlinesInsideBracketsDoNotEndTheStatement) {
  const auto tokens = lex("points=[(0, 0),\n  (1, 0)]\nnext");
  int newlines = 0;
  for (const Token& t : tokens) newlines += t.kind == TokenKind::kNewline;
  EXPECT_EQ(newlines, 2);
}

TEST(Lexer, BackslashContinuesALine) {
  const auto tokens = lex("add wall w1 \\\n  from=(0,0)\n");
  int newlines = 0;
  for (const Token& t : tokens) newlines += t.kind == TokenKind::kNewline;
  EXPECT_EQ(newlines, 1);
  EXPECT_EQ(tokens[3].line, 2u);
}

TEST(Lexer, StringsWithEscapes) {
  const auto tokens = lex(R"(name="a \"b\" \\ c")");
  EXPECT_EQ(tokens[2].string_value, "a \"b\" \\ c");
}

TEST(Lexer, UnterminatedStringIsAnError) {
  DiagnosticList d;
  lex("name=\"abc\nadd", &d);
  ASSERT_TRUE(d.has_errors());
  EXPECT_NE(d.items()[0].message.find("unterminated string"), std::string::npos);
}

TEST(Lexer, CommentsAreTokensForTheFormatter) {
  const auto tokens = lex("add box b at=(0,0)  # a box\n");
  bool found = false;
  for (const Token& t : tokens)
    found = found || (t.kind == TokenKind::kComment && t.text == "# a box");
  EXPECT_TRUE(found);
}

TEST(Lexer, UnexpectedCharactersAreReportedOnceEach) {
  DiagnosticList d;
  lex("add box b @ $ \xc3\xa9", &d);
  EXPECT_EQ(d.error_count(), 3u);
}

TEST(Lexer, MarksAdjacencyForIdTemplates) {
  const auto tokens = lex("desk{i} desk {i}");
  EXPECT_FALSE(tokens[1].space_before);
  EXPECT_TRUE(tokens[5].space_before);
}

TEST(Lexer, StringsMustBeUtf8) {
  DiagnosticList ok;
  lex("name=\"Caf\xc3\xa9 \xe2\x82\xac\"", &ok);
  EXPECT_FALSE(ok.has_errors()) << ok.to_string();
  DiagnosticList bad;
  lex("name=\"a\xff\"", &bad);
  EXPECT_NE(bad.to_string().find("string is not valid UTF-8"), std::string::npos);
  DiagnosticList cut;
  lex("name=\"a\xc3\"", &cut);
  EXPECT_TRUE(cut.has_errors());
}

}  // namespace
}  // namespace storey::script::detail
