// The interpreter: constants, arithmetic with units, loops, ids, add/remove/set/change,
// includes and their layers, limits.
#include <gtest/gtest.h>

#include <numbers>

#include "test_util.hpp"

namespace storey::script {
namespace {

using testing::load;

double num(const Scene& s, const char* id, const char* param) {
  return s.find(id)->value(param)->number;
}

TEST(Interpreter, ConstantsAndArithmeticWithUnits) {
  auto r = load(
      "let H = 2.8\nlet T = 15cm\nadd wall w from=(0,0) to=(2*H, 0) height=H - 10cm thickness=T\n");
  ASSERT_TRUE(r.scene) << r.text();
  EXPECT_NEAR(num(*r.scene, "w", "height"), 2.7, 1e-12);
  EXPECT_NEAR(num(*r.scene, "w", "thickness"), 0.15, 1e-12);
  EXPECT_NEAR(r.scene->find("w")->value("to")->items[0].number, 5.6, 1e-12);
}

TEST(Interpreter, PlainNumbersTakeTheParametersUnit) {
  auto r = load("add box b at=(0,0) yaw=90\nadd box c at=(0,0) yaw=0.5rad\n");
  ASSERT_TRUE(r.scene) << r.text();
  EXPECT_NEAR(num(*r.scene, "b", "yaw"), std::numbers::pi / 2, 1e-12);
  EXPECT_NEAR(num(*r.scene, "c", "yaw"), 0.5, 1e-12);
}

TEST(Interpreter, WrongUnitIsAnError) {
  auto r = load("add wall w from=(0,0) to=(1,0) height=90deg\n");
  EXPECT_NE(r.text().find("test.scene:1:39: error: 'height' is a length; 90deg is an angle"),
            std::string::npos)
      << r.text();
  auto r2 = load("add box b at=(0,0) yaw=2m\n");
  EXPECT_NE(r2.text().find("'yaw' is an angle; 2m is a length"), std::string::npos) << r2.text();
  auto r3 = load("let a = 2m * 3m\n");
  EXPECT_NE(r3.text().find("cannot multiply a length by a length"), std::string::npos) << r3.text();
}

TEST(Interpreter, WrongTypeNamesWhatWasFound) {
  auto r = load("add wall w from=3 to=(1,0)\n");
  EXPECT_NE(r.text().find("'from' expects a tuple of 2 lengths, found number 3"), std::string::npos)
      << r.text();
  auto r2 = load("add wall w from=(0,0) to=(1,0) height=tall\n");
  EXPECT_NE(r2.text().find("'tall' is not a defined constant"), std::string::npos) << r2.text();
}

TEST(Interpreter, LoopsWithIdTemplates) {
  auto r = load("for i in 0..3\n  for j in 0..2\n    add box b{i}_{j} at=(i * 2, j)\n  end\nend\n");
  ASSERT_TRUE(r.scene) << r.text();
  EXPECT_EQ(r.scene->elements().size(), 6u);
  EXPECT_EQ(r.scene->elements()[5].id(), "b2_1");
  EXPECT_NEAR(r.scene->find("b2_1")->value("at")->items[0].number, 4.0, 1e-12);
}

TEST(Interpreter, LoopStepAndEmptyRange) {
  auto r = load(
      "for x in 0..1 step 0.25\n  add box b{x * 4} at=(x, 0)\nend\nfor i in 3..0\n  add box never "
      "at=(0,0)\nend\n");
  ASSERT_TRUE(r.scene) << r.text();
  EXPECT_EQ(r.scene->elements().size(), 4u);
}

TEST(Interpreter, DuplicateIdNamesTheFirstDefinition) {
  auto r = load("add box b at=(0,0)\nadd box b at=(1,0)\n");
  EXPECT_NE(r.text().find("test.scene:2:9: error: id 'b' is already used by a box at test.scene:1"),
            std::string::npos)
      << r.text();
}

TEST(Interpreter, SetAndChangeEditExistingElements) {
  auto r = load(
      "add level L z=0 height=3\nadd wall w from=(0,0) to=(4,0)\nadd box b at=(1,1)\n"
      "set b size=(2, 2, 1)\nchange b at+=(0.5, -1)\nchange w height-=1\nchange b yaw+=45\nset w "
      "thickness=0.2\n");
  ASSERT_TRUE(r.scene) << r.text();
  EXPECT_NEAR(num(*r.scene, "w", "height"), 2.0, 1e-12);  // from the level's height
  EXPECT_NEAR(r.scene->find("b")->value("at")->items[0].number, 1.5, 1e-12);
  EXPECT_NEAR(r.scene->find("b")->value("at")->items[1].number, 0.0, 1e-12);
  EXPECT_NEAR(num(*r.scene, "b", "yaw"), std::numbers::pi / 4, 1e-12);
  EXPECT_NEAR(num(*r.scene, "w", "thickness"), 0.2, 1e-12);
  EXPECT_EQ(r.scene->find("w")->location_of("thickness").line, 8u);
}

TEST(Interpreter, EditsOfUnknownIdsAreErrorsAtTheirLine) {
  auto r = load(
      "add box b at=(0,0)\nremove b\nset b yaw=3\nset bb yaw=1\nset plaster color=\"#ffffff\"\n");
  EXPECT_NE(r.text().find("test.scene:3:5: error: no element 'b': it was removed at test.scene:2"),
            std::string::npos)
      << r.text();
  EXPECT_NE(r.text().find("test.scene:4:5: error: no element 'bb'"), std::string::npos) << r.text();
  EXPECT_NE(r.text().find("'plaster' is a built-in material"), std::string::npos) << r.text();
}

TEST(Interpreter, SetRejectsParametersTheKindDoesNotHave) {
  auto r = load("add box b at=(0,0)\nset b hieght=2\n");
  EXPECT_NE(r.text().find("box 'b' has no parameter 'hieght'"), std::string::npos) << r.text();
}

TEST(Interpreter, ConstantsCannotBeRedefined) {
  auto r = load("let a = 1\nlet a = 2\n");
  EXPECT_NE(r.text().find("constant 'a' is already defined"), std::string::npos);
}

TEST(Interpreter, IncludesRunInTheSameScopeAndLayerEdits) {
  const auto dir = testing::temp_dir("include");
  testing::write(dir / "base.scene",
                 "let H = 2.5\nadd level L z=0 height=H\nadd wall w from=(0,0) to=(5,0)\nadd box "
                 "junk at=(1,1)\n");
  testing::write(dir / "edits.scene",
                 "include \"base.scene\"\nremove junk\nchange w height-=0.5\nadd box b at=(0,0) "
                 "size=(H, 1, 1)\n");
  DiagnosticList d;
  auto scene = load_scene(dir / "edits.scene", LoadOptions{}, d);
  ASSERT_TRUE(scene) << d.to_string();
  EXPECT_EQ(scene->find("junk"), nullptr);
  EXPECT_NEAR(scene->find("w")->value("height")->number, 2.0, 1e-12);
  EXPECT_NEAR(scene->find("b")->value("size")->items[0].number, 2.5, 1e-12);
}

TEST(Interpreter, AnEditOfAnIdTheBaseNoLongerHasIsAnErrorAtTheEdit) {
  const auto dir = testing::temp_dir("stale_edit");
  testing::write(dir / "base.scene", "add box kept at=(0,0)\n");
  testing::write(dir / "edits.scene", "include \"base.scene\"\nset gone yaw=10\n");
  DiagnosticList d;
  EXPECT_FALSE(load_scene(dir / "edits.scene", LoadOptions{}, d));
  EXPECT_NE(d.to_string().find("edits.scene:2:5: error: no element 'gone'"), std::string::npos)
      << d.to_string();
}

TEST(Interpreter, IncludeCycleAndMissingInclude) {
  const auto dir = testing::temp_dir("cycle");
  testing::write(dir / "a.scene", "include \"b.scene\"\n");
  testing::write(dir / "b.scene", "include \"a.scene\"\n");
  DiagnosticList d;
  EXPECT_FALSE(load_scene(dir / "a.scene", LoadOptions{}, d));
  EXPECT_NE(d.to_string().find("b.scene:1:9: error: include cycle"), std::string::npos)
      << d.to_string();
  auto r = load("include \"nope.scene\"\n");
  EXPECT_NE(r.text().find("test.scene:1:9: error: cannot include 'nope.scene'"), std::string::npos)
      << r.text();
}

TEST(Interpreter, HugeLoopIsAClearErrorNotAnOutOfMemory) {
  auto r = load("for i in 0..100000000\n  add box b{i} at=(0,0)\nend\n");
  EXPECT_FALSE(r.scene);
  EXPECT_NE(r.text().find("the loop runs 100000000 times; at most 10000000 are allowed"),
            std::string::npos)
      << r.text();
  LoadOptions small;
  small.limits.max_elements = 1000;
  DiagnosticList d;
  EXPECT_FALSE(
      load_scene_from_string("for i in 0..5000\n  add box b{i} at=(0,0)\nend\n", "t", small, d));
  EXPECT_NE(d.to_string().find("more than 1000 elements"), std::string::npos) << d.to_string();
}

TEST(Interpreter, NestedLoopsHitTheStatementLimit) {
  LoadOptions small;
  small.limits.max_statements = 10000;
  DiagnosticList d;
  EXPECT_FALSE(load_scene_from_string(
      "for i in 0..1000\n  for j in 0..1000\n    let x = i\n  end\nend\n", "t", small, d));
  EXPECT_NE(d.to_string().find("more than 10000 statements"), std::string::npos) << d.to_string();
}

TEST(Interpreter, NestedEmptyLoopsHitTheStatementLimit) {
  // Empty bodies run no statement: without counting iterations this ran for 10^14 of them.
  DiagnosticList d;
  EXPECT_FALSE(load_scene_from_string("for i in 0..10000000\n  for j in 0..10000000\n  end\nend\n",
                                      "t", LoadOptions{}, d));
  EXPECT_NE(d.to_string().find("more than 20000000 statements"), std::string::npos)
      << d.to_string();
}

TEST(Interpreter, FunctionsAndTupleArithmetic) {
  auto r = load(
      "let o = (1, 2)\nadd box b at=o + (3, 4) * 2 yaw=atan2(1, 1)\nadd box c at=(sqrt(16), max(1, "
      "2m, 0.5)) size=(hypot(3, 4), 1, 1)\n");
  ASSERT_TRUE(r.scene) << r.text();
  EXPECT_NEAR(r.scene->find("b")->value("at")->items[0].number, 7.0, 1e-12);
  EXPECT_NEAR(r.scene->find("b")->value("at")->items[1].number, 10.0, 1e-12);
  EXPECT_NEAR(num(*r.scene, "b", "yaw"), std::numbers::pi / 4, 1e-12);
  EXPECT_NEAR(r.scene->find("c")->value("at")->items[1].number, 2.0, 1e-12);
  EXPECT_NEAR(r.scene->find("c")->value("size")->items[0].number, 5.0, 1e-12);
}

TEST(Interpreter, DivisionByZeroIsAnError) {
  auto r = load("let a = 1 / (2 - 2)\n");
  EXPECT_NE(r.text().find("test.scene:1:11: error: division by zero"), std::string::npos)
      << r.text();
}

TEST(Interpreter, ColoursFromHexAndRgb) {
  auto r = load("add material m color=\"#ff8000\"\nadd material n color=rgb(0, 255, 51)\n");
  ASSERT_TRUE(r.scene) << r.text();
  EXPECT_NEAR(r.scene->find("m")->value("color")->items[1].number, 128.0 / 255.0, 1e-12);
  EXPECT_NEAR(r.scene->find("n")->value("color")->items[2].number, 0.2, 1e-12);
  auto bad = load("add material m color=\"#ff80\"\n");
  EXPECT_NE(bad.text().find("expects a colour \"#rrggbb\""), std::string::npos) << bad.text();
}

TEST(Interpreter, HexColoursMayGiveAnAlpha) {
  auto r = load("add material m color=\"#ff800040\"\n");
  ASSERT_TRUE(r.scene) << r.text();
  const Value& c = *r.scene->find("m")->value("color");
  ASSERT_EQ(c.items.size(), 4u);
  EXPECT_NEAR(c.items[3].number, 64.0 / 255.0, 1e-12);
  auto bad = load("add material m color=\"#ff80zz\"\n");
  EXPECT_NE(bad.text().find("expects a colour \"#rrggbb\", found \"#ff80zz\""), std::string::npos)
      << bad.text();
}

TEST(Interpreter, OneScaleFactorScalesEveryAxis) {
  auto r = load("add model m file=\"plant.obj\" at=(0,0) scale=2\n");
  ASSERT_TRUE(r.scene) << r.text();
  const Value& s = *r.scene->find("m")->value("scale");
  ASSERT_EQ(s.items.size(), 3u);
  for (const Value& f : s.items) EXPECT_EQ(f.number, 2.0);
  auto bad = load("add model m file=\"plant.obj\" at=(0,0) scale=(1, 2cm, 1)\n");
  EXPECT_NE(bad.text().find("'scale' factors must be plain numbers"), std::string::npos)
      << bad.text();
}

TEST(Interpreter, AnAngleAtItsLimitInDegreesIsInRange) {
  auto r = load("navigate view v at=(0,0,1.6) pitch=-90\n");
  ASSERT_TRUE(r.scene) << r.text();
  EXPECT_NEAR(num(*r.scene, "v", "pitch"), -std::numbers::pi / 2, 1e-12);
  auto bad = load("navigate view v at=(0,0,1.6) pitch=91\n");
  EXPECT_NE(bad.text().find("'pitch' = 91 deg is out of range [-90, 90] deg"), std::string::npos)
      << bad.text();
}

TEST(Interpreter, EnumValuesSuggestTheNearest) {
  auto r = load("add material m pattern=brik\n");
  EXPECT_NE(r.text().find("'pattern' cannot be 'brik': expected one of none, plaster, brick"),
            std::string::npos)
      << r.text();
  EXPECT_NE(r.text().find("(did you mean 'brick'?)"), std::string::npos);
}

TEST(Interpreter, PlainNumbersBesideAnglesAreDegrees) {
  auto r = load(
      "add box a at=(0,0) yaw=90 + 10deg\nadd box b at=(0,0) yaw=max(10deg, 20)\n"
      "for t in 0deg..360deg step 90\n  add box c{round(t / 1deg)} at=(0,0) yaw=t\nend\n");
  ASSERT_TRUE(r.scene) << r.text();
  EXPECT_NEAR(num(*r.scene, "a", "yaw"), 100 * std::numbers::pi / 180, 1e-12);
  EXPECT_NEAR(num(*r.scene, "b", "yaw"), 20 * std::numbers::pi / 180, 1e-12);
  EXPECT_NE(r.scene->find("c270"), nullptr);
  EXPECT_EQ(r.scene->elements().size(), 6u);
}

TEST(Interpreter, ConstantsCannotBeHiddenOrBuiltInsRedefined) {
  auto r = load(
      "let w = 2\nfor i in 0..2\n  let w = 3\nend\nlet true = 1\nlet pi = 3\nfor w in 0..1\nend\n");
  EXPECT_NE(r.text().find("test.scene:3:7: error: constant 'w' is already defined"),
            std::string::npos)
      << r.text();
  EXPECT_NE(r.text().find("'true' is built in"), std::string::npos) << r.text();
  EXPECT_NE(r.text().find("'pi' is built in"), std::string::npos) << r.text();
  EXPECT_NE(r.text().find("loop variable 'w' would hide the constant"), std::string::npos)
      << r.text();
}

TEST(Interpreter, MessagesUseTheRightArticle) {
  auto r = load("let a = 1m + 90deg\n");
  EXPECT_NE(r.text().find("cannot combine a length and an angle"), std::string::npos) << r.text();
}

TEST(Interpreter, LoopRangesUnifyTheirDimensions) {
  auto r = load("for t in 0..360 step 90deg\n  add box b{round(t / 1deg)} at=(0,0) yaw=t\nend\n");
  ASSERT_TRUE(r.scene) << r.text();
  EXPECT_EQ(r.scene->elements().size(), 4u);
  auto mixed = load("for x in 0m..10deg\nend\n");
  EXPECT_NE(mixed.text().find("a loop range mixes lengths and angles"), std::string::npos)
      << mixed.text();
}

TEST(Interpreter, AnErrorInALoopBodyIsReportedOnceWhateverTheValues) {
  auto r = load("for y in 1..200\n  add box b{y / 7} at=(0,0)\nend\n");
  EXPECT_EQ(r.diagnostics.error_count(), 1u) << r.text();
}

TEST(Interpreter, AddingAndRemovingInALoopDoesNotGrowTheScene) {
  auto r =
      load("for i in 0..100000\n  add box b at=(0, 0)\n  remove b\nend\nadd box kept at=(0,0)\n");
  ASSERT_TRUE(r.scene) << r.text();
  EXPECT_EQ(r.scene->elements().size(), 1u);
  EXPECT_LE(r.scene->elements().capacity(), 20000u);
}

TEST(Interpreter, IncludingADeviceIsAnErrorNotAHang) {
  auto r = load("include \"/dev/zero\"\n");
  EXPECT_NE(r.text().find("cannot include '/dev/zero': is not a regular file"), std::string::npos)
      << r.text();
}

TEST(Interpreter, ScalingAColourKeepsItsAlpha) {
  auto r = load("add material m color=(0.8, 0.6, 0.4, 0.5)\nchange m color*=0.5\n");
  ASSERT_TRUE(r.scene) << r.text();
  const Value& c = *r.scene->find("m")->value("color");
  EXPECT_NEAR(c.items[0].number, 0.4, 1e-12);
  EXPECT_NEAR(c.items[3].number, 0.5, 1e-12);
}

}  // namespace
}  // namespace storey::script
