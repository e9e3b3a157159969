// The parser: statements, expressions, id templates, error recovery without cascades.
#include "parser.hpp"

#include <gtest/gtest.h>

namespace storey::script::detail {
namespace {

File parse_ok(std::string_view source) {
  DiagnosticList d;
  File f = parse(source, "t.scene", d);
  EXPECT_FALSE(d.has_errors()) << d.to_string();
  return f;
}

TEST(Parser, ParsesAddWithParameters) {
  const File f = parse_ok("add wall w1 level=L0 from=(0,0) to=(18,0) height=2.8\n");
  ASSERT_EQ(f.statements.size(), 1u);
  const Statement& s = f.statements[0];
  EXPECT_EQ(s.kind, Statement::Kind::kAdd);
  EXPECT_EQ(s.subject, "wall");
  EXPECT_EQ(s.ids[0].parts[0].text, "w1");
  ASSERT_EQ(s.params.size(), 4u);
  EXPECT_EQ(s.params[1].name, "from");
  EXPECT_EQ(s.params[1].value->kind, Expr::Kind::kTuple);
}

TEST(Parser, ParsesEveryStatementForm) {
  const File f = parse_ok(
      "include \"base.scene\"\nlet x = 1 + 2 * 3\nremove a b\nset w1 height=2\nchange w1 "
      "height-=0.5\n"
      "navigate view v at=(0,0,1.6)\nnavigate start v\nfor i in 0..3 step 1\n  add box b{i} at=(i, "
      "0)\nend\n");
  ASSERT_EQ(f.statements.size(), 8u);
  EXPECT_EQ(f.statements[0].path, "base.scene");
  EXPECT_EQ(f.statements[2].ids.size(), 2u);
  EXPECT_EQ(f.statements[4].keyword, "change");
  EXPECT_EQ(f.statements[4].params[0].op, TokenKind::kMinusEqual);
  EXPECT_EQ(f.statements[7].body.size(), 1u);
}

TEST(Parser, RespectsPrecedence) {
  const File f = parse_ok("let x = 1 + 2 * 3\n");
  const Expr& e = *f.statements[0].value;
  ASSERT_EQ(e.kind, Expr::Kind::kBinary);
  EXPECT_EQ(e.text, "+");
  EXPECT_EQ(e.children[1]->text, "*");
}

TEST(Parser, IdTemplatesJoinAdjacentParts) {
  const File f = parse_ok("add desk d{i}_{j + 1}x at=(0,0)\n");
  const IdTemplate& id = f.statements[0].ids[0];
  ASSERT_EQ(id.parts.size(), 5u);
  EXPECT_EQ(id.parts[0].text, "d");
  EXPECT_TRUE(id.parts[1].expr);
  EXPECT_EQ(id.parts[2].text, "_");
  EXPECT_EQ(id.parts[4].text, "x");
}

TEST(Parser, OneErrorPerBadLineAndTheRestStillParses) {
  DiagnosticList d;
  const File f =
      parse("add wall w1 from=(0,0 to=(1,0)\nadd box b at=(0,0)\nadd )\nadd box c at=(1,1)\n",
            "t.scene", d);
  EXPECT_EQ(d.error_count(), 2u) << d.to_string();
  EXPECT_EQ(f.statements.size(), 2u);
  EXPECT_EQ(d.items()[0].location.line, 1u);
  EXPECT_EQ(d.items()[1].location.line, 3u);
}

TEST(Parser, ErrorNamesTheOffendingToken) {
  DiagnosticList d;
  parse("add wall w1 height 3\n", "t.scene", d);
  ASSERT_EQ(d.items().size(), 1u);
  EXPECT_EQ(d.items()[0].location.column, 20u);
  EXPECT_NE(d.items()[0].message.find("expected '=' after parameter 'height', found '3'"),
            std::string::npos)
      << d.to_string();
}

TEST(Parser, UnclosedLoopIsReportedAtItsFor) {
  DiagnosticList d;
  parse("add box a at=(0,0)\nfor i in 0..3\n  add box b{i} at=(i,0)\n", "t.scene", d);
  ASSERT_EQ(d.items().size(), 1u);
  EXPECT_EQ(d.items()[0].location.line, 2u);
  EXPECT_NE(d.items()[0].message.find("'end' expected"), std::string::npos);
}

TEST(Parser, StrayEndIsAnError) {
  DiagnosticList d;
  parse("end\n", "t.scene", d);
  EXPECT_TRUE(d.has_errors());
}

TEST(Parser, DeepNestingIsAnErrorNotACrash) {
  DiagnosticList d;
  parse("let x = " + std::string(10000, '(') + "1" + std::string(10000, ')') + "\n", "t.scene", d);
  EXPECT_TRUE(d.has_errors());
  DiagnosticList d2;
  parse("let x = " + std::string(10000, '-') + "1\n", "t.scene", d2);
  EXPECT_TRUE(d2.has_errors());
}

TEST(Parser, MultiLineListsAndTrailingCommas) {
  const File f = parse_ok("add floor f points=[\n  (0, 0),\n  (1, 0),\n  (1, 1),\n]\n");
  EXPECT_EQ(f.statements[0].params[0].value->children.size(), 3u);
}

TEST(Parser, KeepsCommentsForTheFormatter) {
  const File f = parse_ok("# head\nadd box b at=(0,0)  # tail\n# end\n");
  EXPECT_EQ(f.statements[0].comments_before, std::vector<std::string>{"# head"});
  EXPECT_EQ(f.statements[0].trailing_comment, "# tail");
  EXPECT_EQ(f.trailing_comments, std::vector<std::string>{"# end"});
}

TEST(Parser, LongOperatorChainsAndDeepLoopsAreErrorsNotStackOverflows) {
  std::string chain = "let x = 1";
  for (int i = 0; i < 30000; ++i) chain += "+1";
  DiagnosticList d;
  parse(chain + "\n", "t.scene", d);
  EXPECT_NE(d.to_string().find("more than 1000 terms"), std::string::npos);
  std::string loops;
  for (int i = 0; i < 20000; ++i) loops += "for i in 0..1\n";
  for (int i = 0; i < 20000; ++i) loops += "end\n";
  DiagnosticList d2;
  parse(loops, "t.scene", d2);
  EXPECT_NE(d2.to_string().find("loops nested deeper than 64"), std::string::npos);
}

TEST(Parser, AMistakeInALoopHeaderDropsTheWholeLoop) {
  DiagnosticList d;
  const File f =
      parse("for i in 0..3 setp 2\n  add box b{i} at=(i, 0)\nend\nadd box after at=(0,0)\n",
            "t.scene", d);
  EXPECT_EQ(d.error_count(), 1u) << d.to_string();
  ASSERT_EQ(f.statements.size(), 1u);
  EXPECT_EQ(f.statements[0].ids[0].parts[0].text, "after");
}

TEST(Parser, UnknownUnitsAndIdsStartingWithDigitsAreOneErrorEach) {
  DiagnosticList d;
  parse(
      "add wall w from=(0,0) to=(1,0) height=3ft\nadd box 2nd_box at=(0,0)\nadd box d{1}2x "
      "at=(0,0)\n",
      "t.scene", d);
  EXPECT_EQ(d.error_count(), 2u) << d.to_string();
  EXPECT_NE(
      d.to_string().find("t.scene:1:40: error: unknown unit 'ft' (use m, cm, mm, deg or rad)"),
      std::string::npos)
      << d.to_string();
  EXPECT_NE(d.to_string().find(
                "t.scene:2:9: error: an id starts with a letter or '_', not a digit: '2nd_box'"),
            std::string::npos)
      << d.to_string();
}

TEST(Parser, AnUnclosedBracketAtTheEndIsReportedOnTheLastLine) {
  DiagnosticList d;
  parse("add box a at=(0,0)\nadd floor f points=[(0, 0), (1, 0)\n", "t.scene", d);
  ASSERT_EQ(d.items().size(), 1u) << d.to_string();
  EXPECT_EQ(d.items()[0].location.line, 2u);
  EXPECT_EQ(d.items()[0].location.column, 35u);
}

}  // namespace
}  // namespace storey::script::detail
