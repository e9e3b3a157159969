// `storey fmt`: canonical layout, comments kept, idempotent, meaning unchanged.
#include "storey/script/format.hpp"

#include <gtest/gtest.h>

#include <filesystem>

#include "storey/core/file_io.hpp"
#include "test_util.hpp"

namespace storey::script {
namespace {

std::string fmt(const std::string& source) {
  DiagnosticList d;
  auto out = format_script(source, "t.scene", d);
  EXPECT_TRUE(out) << d.to_string();
  return out.value_or("");
}

TEST(Formatter, CanonicalSpacingAndIndentation) {
  EXPECT_EQ(fmt("add   wall w1 from=( 0,0 )   to=(18 ,0)height=2.8*2\n"),
            "add wall w1 from=(0, 0) to=(18, 0) height=2.8 * 2\n");
  EXPECT_EQ(fmt("for i in 0..3\nadd box b{i} at=(i,0)\n    end\n"),
            "for i in 0..3\n  add box b{i} at=(i, 0)\nend\n");
}

TEST(Formatter, KeepsCommentsAndOneBlankLine) {
  const std::string source =
      "# head\n\n\n\nadd box a at=(0,0)   # a box\n\n# about b\nadd box b at=(1,0)\n# end\n";
  EXPECT_EQ(fmt(source),
            "# head\n\nadd box a at=(0, 0)  # a box\n\n# about b\nadd box b at=(1, 0)\n# end\n");
}

TEST(Formatter, KeepsUnitsParenthesesAndStrings) {
  EXPECT_EQ(fmt("let a = (1 + 2) * 15cm\nadd material m texture=\"a \\\"b\\\".png\"\n"),
            "let a = (1 + 2) * 15cm\nadd material m texture=\"a \\\"b\\\".png\"\n");
}

TEST(Formatter, JoinsMultiLineListsAndKeepsTheirComments) {
  EXPECT_EQ(fmt("add floor f points=[\n  (0, 0),  # corner\n  (1, 0),\n  (1, 1),\n]\n"),
            "# corner\nadd floor f points=[(0, 0), (1, 0), (1, 1)]\n");
}

TEST(Formatter, FormattingTwiceChangesNothing) {
  const std::string messy =
      "let W=8 # width\n\n\nadd level L0 z=0\nfor i in 0..W step 2 # loop\n# inside\nset x{i} "
      "at+=( 1,0)\n\n  # before end\nend\n"
      "change w height-=1\nnavigate path p points=[(0,0),(1,1)]   speed=1\nremove a   b\ninclude "
      "\"x.scene\"\n";
  const std::string once = fmt(messy);
  EXPECT_EQ(fmt(once), once);
}

TEST(Formatter, ExamplesAreFormattedAndFormattingKeepsTheirMeaning) {
  for (const auto& entry :
       std::filesystem::recursive_directory_iterator(STOREY_SOURCE_DIR "/examples")) {
    if (entry.path().extension() != ".scene") continue;
    std::string error;
    const std::string source = *read_file(entry.path(), &error);
    const std::string formatted = fmt(source);
    EXPECT_EQ(formatted, source) << entry.path() << " is not in canonical layout (storey fmt -i)";
    EXPECT_EQ(fmt(formatted), formatted);
  }
}

TEST(Formatter, SyntaxErrorsGiveNoOutput) {
  DiagnosticList d;
  EXPECT_FALSE(format_script("add wall (\n", "t.scene", d));
  EXPECT_TRUE(d.has_errors());
}

TEST(Formatter, KeepsTheCommentsOfALoopsHeaderAndEnd) {
  const std::string source = "for i in 0..2  # rows\n  add box b{i} at=(i, 0)\nend  # rows done\n";
  EXPECT_EQ(fmt(source), source);
}

TEST(Formatter, EscapesControlCharactersInIncludePaths) {
  const std::string once = fmt("include \"dir\\nname.scene\"\n");
  EXPECT_EQ(once, "include \"dir\\nname.scene\"\n");
  EXPECT_EQ(fmt(once), once);
}

TEST(Formatter, BreaksTheListsOfLongStatementsOnePerLine) {
  const std::string source =
      "add floor hall level=ground points=[(0, 0), (12.5, 0), (12.5, 8), (6, 8), (6, 14), (0, 14)] "
      "material=tiles\n";
  const std::string expected =
      "add floor hall level=ground points=[\n  (0, 0),\n  (12.5, 0),\n  (12.5, 8),\n  (6, 8),\n  "
      "(6, 14),\n"
      "  (0, 14),\n] material=tiles\n";
  EXPECT_EQ(fmt(source), expected);
  EXPECT_EQ(fmt(expected), expected);
  EXPECT_EQ(fmt("add box b at=(0, 0)\n"), "add box b at=(0, 0)\n");
  const std::string nested = "for i in 0..2\n  " + source.substr(0, source.size() - 1) + "\nend\n";
  const std::string once = fmt(nested);
  EXPECT_NE(once.find("\n    (12.5, 0),\n"), std::string::npos) << once;
  EXPECT_EQ(fmt(once), once);
}

}  // namespace
}  // namespace storey::script
