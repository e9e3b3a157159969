// Diagnostics: formatting and de-duplication.
#include "storey/core/diagnostic.hpp"

#include <gtest/gtest.h>

namespace storey {
namespace {

TEST(Diagnostic, FormatsPathLineColumn) {
  EXPECT_EQ(
      format_diagnostic({Severity::kError, {"a.scene", 12, 27}, "unknown parameter 'heigth'"}),
      "a.scene:12:27: error: unknown parameter 'heigth'");
  EXPECT_EQ(format_diagnostic({Severity::kWarning, {"a.scene", 3, 1}, "w"}),
            "a.scene:3:1: warning: w");
}

TEST(Diagnostic, FormatsPathOnlyWithoutLine) {
  EXPECT_EQ(format_diagnostic({Severity::kError, {"missing.scene", 0, 0}, "cannot open"}),
            "missing.scene: error: cannot open");
}

TEST(DiagnosticList, ReportsTheSameErrorOnce) {
  DiagnosticList list;
  for (int i = 0; i < 5; ++i) list.error({"a", 2, 3}, "same");
  list.error({"a", 2, 4}, "same");
  EXPECT_EQ(list.items().size(), 2u);
  EXPECT_EQ(list.error_count(), 2u);
  EXPECT_TRUE(list.has_errors());
}

TEST(DiagnosticList, WarningsAreNotErrors) {
  DiagnosticList list;
  list.warning({"a", 1, 1}, "careful");
  EXPECT_FALSE(list.has_errors());
  EXPECT_FALSE(list.empty());
}

TEST(DiagnosticList, KeepsAtMostMaxItemsAndCountsTheRest) {
  DiagnosticList list;
  const std::size_t n = DiagnosticList::kMaxItems + 10;
  for (std::size_t i = 0; i < n; ++i) list.error({"a", static_cast<std::uint32_t>(i + 1), 1}, "e");
  EXPECT_EQ(list.items().size(), DiagnosticList::kMaxItems);
  EXPECT_EQ(list.error_count(), n);
  EXPECT_EQ(list.dropped_count(), 10u);
  EXPECT_NE(list.to_string().find("10 more diagnostics not shown"), std::string::npos);
}

TEST(DiagnosticList, AppendKeepsCountsOfDroppedDiagnostics) {
  DiagnosticList full;
  for (std::size_t i = 0; i < DiagnosticList::kMaxItems + 5; ++i)
    full.error({"a", static_cast<std::uint32_t>(i + 1), 1}, "e");
  DiagnosticList total;
  total.append(full);
  EXPECT_EQ(total.error_count(), full.error_count());
  EXPECT_EQ(total.dropped_count(), 5u);
}

}  // namespace
}  // namespace storey

namespace storey {
namespace {

TEST(Diagnostic, InputBytesAreShownEscaped) {
  // A terminal escape sequence, a NUL, a bell and invalid UTF-8 from an input file.
  const std::string message =
      std::string("unexpected '\x1b[2J\x07' then '") + '\0' + "' and '\xff\xc3(' and 'caf\xc3\xa9'";
  const std::string text =
      format_diagnostic({Severity::kError, {std::string("evil\x1b]0;x\x07.scene"), 1, 2}, message});
  EXPECT_EQ(text,
            "evil\\x1b]0;x\\x07.scene:1:2: error: unexpected '\\x1b[2J\\x07' then '\\x00' and "
            "'\\xff\\xc3(' and 'café'");
  EXPECT_EQ(escape_for_terminal("a\tb\nc\rd\x7f"), "a\\tb\\nc\\rd\\x7f");
  EXPECT_EQ(escape_for_terminal("\xc2\x9b"), "\\xc2\\x9b");           // C1 CSI
  EXPECT_EQ(escape_for_terminal("\xed\xa0\x80"), "\\xed\\xa0\\x80");  // a surrogate
  EXPECT_EQ(escape_for_terminal("\xe2\x82\xac \xf0\x9f\x8f\xa0"), "\xe2\x82\xac \xf0\x9f\x8f\xa0");
}

TEST(Diagnostic, AListOfMillionsOfErrorsKeepsOnlyWhatItShows) {
  DiagnosticList list;
  for (std::uint32_t i = 1; i <= 1'000'000; ++i) list.error({"bad.scene", i, 1}, "bad character");
  EXPECT_EQ(list.items().size(), DiagnosticList::kMaxItems);
  EXPECT_EQ(list.error_count(), 1'000'000u);
  EXPECT_EQ(list.dropped_count(), 1'000'000u - DiagnosticList::kMaxItems);
  // A kept diagnostic repeated later is still reported once.
  list.error({"bad.scene", 1, 1}, "bad character");
  EXPECT_EQ(list.error_count(), 1'000'000u);
}

}  // namespace
}  // namespace storey
