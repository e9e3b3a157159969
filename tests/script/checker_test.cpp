// Static checks: unknown kinds and parameters with suggestions, repeats, missing required
// parameters, unknown functions; and no cascade of errors from a rejected statement.
#include <gtest/gtest.h>

#include "test_util.hpp"

namespace storey::script {
namespace {

using testing::load;

TEST(Checker, UnknownParameterSuggestsTheNearestName) {
  auto r = load("add level L0\nadd wall w1 from=(0,0) to=(1,0) heigth=3\n");
  EXPECT_FALSE(r.scene);
  EXPECT_EQ(
      r.text(),
      "test.scene:2:33: error: unknown parameter 'heigth' for wall (did you mean 'height'?)\n");
}

TEST(Checker, UnknownKindSuggestsAndDoesNotCascade) {
  auto r =
      load("add wal w1 from=(0,0) to=(1,0)\nset w1 height=2\nadd door d1 wall=w1 offset=0.5\n");
  EXPECT_EQ(r.diagnostics.error_count(), 1u) << r.text();
  EXPECT_NE(r.text().find("2:0"), 0u);
  EXPECT_NE(r.text().find("unknown element kind 'wal' (did you mean 'wall'?)"), std::string::npos)
      << r.text();
}

TEST(Checker, MissingRequiredParameter) {
  auto r = load("add wall w1 from=(0,0)\n");
  EXPECT_NE(r.text().find("wall 'w1' needs parameter 'to'"), std::string::npos) << r.text();
}

TEST(Checker, RepeatedParameter) {
  auto r = load("add box b at=(0,0) at=(1,1)\n");
  EXPECT_NE(r.text().find("test.scene:1:20: error: parameter 'at' is given twice"),
            std::string::npos)
      << r.text();
}

TEST(Checker, AddTakesOnlyEquals) {
  auto r = load("add box b at=(0,0) base+=1\n");
  EXPECT_NE(r.text().find("'+=' changes an existing value"), std::string::npos) << r.text();
}

TEST(Checker, UnknownFunctionAndWrongArity) {
  auto r = load("let a = sinn(3)\nlet b = atan2(1)\n");
  EXPECT_NE(r.text().find("unknown function 'sinn' (did you mean 'sin'?)"), std::string::npos)
      << r.text();
  EXPECT_NE(r.text().find("function 'atan2' takes 2 arguments, not 1"), std::string::npos)
      << r.text();
}

TEST(Checker, NavigationKindsAreNotAdded) {
  auto r = load("add view v at=(0,0,1)\n");
  EXPECT_NE(r.text().find("'view' is written 'navigate view ...'"), std::string::npos) << r.text();
}

TEST(Checker, ReportsErrorsFromSeveralLinesInOneRun) {
  auto r =
      load("add box a at=(0,0) colour=1\nadd box b at=(0,0) sise=(1,1,1)\nadd chiar c at=(0,0)\n");
  EXPECT_EQ(r.diagnostics.error_count(), 3u) << r.text();
}

}  // namespace
}  // namespace storey::script
