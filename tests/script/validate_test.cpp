// Whole-scene checks: references, openings in walls, stairs and ramps that fit, absurd sizes.
#include <gtest/gtest.h>

#include "test_util.hpp"

namespace storey::script {
namespace {

using testing::load;

constexpr const char* kRoom =
    "add level L0 z=0 height=3\nadd level L1 z=-1\nadd wall w from=(0,0) to=(4,0)\n";

TEST(Validate, DoorOutsideItsWall) {
  auto r = load(std::string(kRoom) + "add door d wall=w offset=3.8 width=0.9\n");
  EXPECT_NE(r.text().find("test.scene:4:26: error: door 'd' (offset 3.8 m, width 0.9 m) is outside "
                          "its wall 'w', which is 4 m long"),
            std::string::npos)
      << r.text();
}

TEST(Validate, DoorTallerThanItsWallAndOverlappingOpenings) {
  auto r = load(std::string(kRoom) +
                "set w height=2\nadd door d wall=w offset=1 height=2.5\nadd window a wall=w "
                "offset=2.5 width=1 height=0.8\nadd window b wall=w offset=3 width=1 height=0.8\n");
  EXPECT_NE(
      r.text().find("door 'd' reaches from 0 m to 2.5 m but its wall 'w' stands from 0 m to 2 m"),
      std::string::npos)
      << r.text();
  EXPECT_NE(r.text().find("test.scene:7:28: error: window 'b' overlaps window 'a' in wall 'w'"),
            std::string::npos)
      << r.text();
}

TEST(Validate, ReferencesMustExistAndHaveTheRightKind) {
  auto r = load(std::string(kRoom) +
                "add box b level=L2 at=(0,0) material=brik\nadd door d wall=L0 offset=1\n");
  EXPECT_NE(r.text().find("box 'b': no level 'L2' (did you mean 'L0'?)"), std::string::npos)
      << r.text();
  EXPECT_NE(r.text().find("box 'b': no material 'brik' (did you mean 'brick'?)"), std::string::npos)
      << r.text();
  EXPECT_NE(r.text().find("door 'd': 'L0' is a level, not a wall"), std::string::npos) << r.text();
}

TEST(Validate, RemovedReferenceIsReportedAtTheReference) {
  auto r = load(std::string(kRoom) + "add door d wall=w offset=1\nremove w\n");
  EXPECT_NE(r.text().find("test.scene:4:17: error: door 'd': no wall 'w'"), std::string::npos)
      << r.text();
}

TEST(Validate, StairsFitTheirLevels) {
  auto r = load(std::string(kRoom) + "add stairs s to=L1 at=(0,1)\n");
  ASSERT_TRUE(r.scene) << r.text();
  const Element* s = r.scene->find("s");
  EXPECT_EQ(s->value("count")->number, 6.0);  // 1 m / 0.175 m, rounded
  EXPECT_NEAR(s->value("rise")->number, -1.0 / 6.0, 1e-12);
}

TEST(Validate, AbsurdStairsAreErrors) {
  auto many = load("add stairs s at=(0,0) rise=0.17 count=1000000000\n");
  EXPECT_NE(many.text().find("'count' = 1000000000 is out of range [1, 500]"), std::string::npos)
      << many.text();
  auto steep = load(std::string(kRoom) + "add stairs s to=L1 at=(0,1) count=2\n");
  EXPECT_NE(steep.text().find("would have risers of 0.5 m; at most 0.3 m"), std::string::npos)
      << steep.text();
  auto neither = load("add stairs s at=(0,0)\n");
  EXPECT_NE(neither.text().find("stairs 's' need 'to' (a level), or both 'rise' and 'count'"),
            std::string::npos)
      << neither.text();
}

TEST(Validate, AbsurdLengthsAreErrors) {
  auto r = load("add wall w from=(0,0) to=(1e7, 0)\n");
  EXPECT_NE(r.text().find("out of range [-10000, 10000] m"), std::string::npos) << r.text();
  auto thick = load("add wall w from=(0,0) to=(1,0) thickness=50\n");
  EXPECT_NE(thick.text().find("'thickness' = 50 m is out of range [0.01, 10] m"), std::string::npos)
      << thick.text();
  auto zero = load("add wall w from=(1,1) to=(1,1)\n");
  EXPECT_NE(zero.text().find("wall 'w' has no length"), std::string::npos) << zero.text();
}

TEST(Validate, RampLengthFromSlope) {
  auto r = load(std::string(kRoom) + "add ramp r to=L1 at=(0,1)\n");
  ASSERT_TRUE(r.scene) << r.text();
  EXPECT_NEAR(r.scene->find("r")->value("length")->number, 12.0, 0.01);  // 1:12
}

TEST(Validate, ImplicitLevelWhenNoneIsDeclared) {
  auto r = load("add box b at=(0,0)\n");
  ASSERT_TRUE(r.scene) << r.text();
  EXPECT_TRUE(r.scene->uses_implicit_level());
  EXPECT_EQ(level_of(*r.scene, *r.scene->find("b")), "ground");
}

TEST(Validate, DefaultLevelIsTheFirstDeclared) {
  auto r = load("add level A z=1\nadd level B z=2\nadd box b at=(0,0)\n");
  ASSERT_TRUE(r.scene) << r.text();
  EXPECT_EQ(level_of(*r.scene, *r.scene->find("b")), "A");
  EXPECT_FALSE(r.scene->uses_implicit_level());
}

TEST(Validate, PathsAndViews) {
  auto r = load(
      "navigate path p points=[(0,0)]\nnavigate path q\nnavigate view v at=(1,1,1) "
      "look_at=(1,1,1)\nnavigate start nope\n");
  EXPECT_NE(r.text().find("path 'p' needs at least 2 points"), std::string::npos) << r.text();
  EXPECT_NE(r.text().find("path 'q' needs either 'points' or 'file'"), std::string::npos)
      << r.text();
  EXPECT_NE(r.text().find("view 'v' looks at its own position"), std::string::npos) << r.text();
  EXPECT_NE(r.text().find("test.scene:4:16: error: navigate start: no view or path 'nope'"),
            std::string::npos)
      << r.text();
}

TEST(Validate, TrajectoryFileIsReadAndCheckedLineByLine) {
  const auto dir = testing::temp_dir("trajectory");
  testing::write(dir / "good.txt",
                 "# t x y z yaw pitch roll\n0 0 0 0.5 0 0 0\n1.5 1 0 0.5 90 0 0\n");
  testing::write(dir / "bad.txt", "0 0 0 0.5 0 0 0\n0 1 0 0.5 0 0 0\n");
  testing::write(dir / "a.scene",
                 "navigate path p file=\"good.txt\"\nnavigate path q file=\"bad.txt\"\n");
  DiagnosticList d;
  EXPECT_FALSE(load_scene(dir / "a.scene", LoadOptions{}, d));
  EXPECT_NE(d.to_string().find("bad.txt:2:1: error: timestamps must increase"), std::string::npos)
      << d.to_string();
  EXPECT_EQ(d.error_count(), 1u) << d.to_string();
}

TEST(Validate, TextureAndPatternTogetherIsAnErrorEvenWhenUnused) {
  auto r = load("add material m texture=\"a.png\" pattern=brick\n");
  EXPECT_NE(
      r.text().find("test.scene:1:40: error: material 'm' gives both a texture file and a pattern"),
      std::string::npos)
      << r.text();
}

TEST(Validate, ALevelThatIsNotALevelIsAnErrorNotACrash) {
  auto r = load(
      "add box b at=(0,0)\nadd wall w level=b from=(0,0) to=(1,0)\nchange w height-=0.5\n"
      "add material m\nadd column c level=m at=(0,0)\n");
  EXPECT_FALSE(r.scene);
  EXPECT_NE(r.text().find("wall 'w': 'b' is a box, not a level"), std::string::npos) << r.text();
  EXPECT_NE(r.text().find("column 'c': 'm' is a material, not a level"), std::string::npos)
      << r.text();
}

TEST(Validate, GroundIsReservedWithoutLevels) {
  auto r = load("add material ground color=\"#00ff00\"\nadd column c at=(0,0)\n");
  EXPECT_NE(r.text().find("test.scene:1:14: error: 'ground' names the implicit level"),
            std::string::npos)
      << r.text();
  auto with_levels =
      load("add level L\nadd material ground\nadd column c at=(0,0) material=ground\n");
  EXPECT_TRUE(with_levels.scene) << with_levels.text();
}

TEST(Validate, StairsMustRiseAndGoDownByMoreThanOneRiser) {
  auto flat = load("add stairs s at=(0,0) rise=0 count=3\n");
  EXPECT_NE(flat.text().find("stairs 's' do not rise"), std::string::npos) << flat.text();
  auto one =
      load("add level up z=0.15\nadd level low z=0\nadd stairs s level=up to=low at=(0,0)\n");
  EXPECT_NE(one.text().find("would go down by a single riser"), std::string::npos) << one.text();
  auto high = load("add stairs s at=(0,0) rise=0.5 count=3\n");
  EXPECT_NE(
      high.text().find("test.scene:1:28: error: stairs 's' have risers of 0.5 m; at most 0.3 m"),
      std::string::npos)
      << high.text();
}

TEST(Validate, RampLengthMustGiveASensibleSlope) {
  auto r = load("add ramp r at=(0,0) rise=100 length=0.05\n");
  EXPECT_NE(r.text().find("ramp 'r' would slope 90 deg"), std::string::npos) << r.text();
  auto ok = load("add ramp r at=(0,0) rise=0.5 length=6\n");
  ASSERT_TRUE(ok.scene) << ok.text();
  EXPECT_NEAR(ok.scene->find("r")->value("slope")->number, std::atan2(0.5, 6), 1e-12);
}

TEST(Validate, FloorOutlinesAndHolesMustBeSimpleAndNested) {
  auto bowtie = load("add floor f points=[(0,0),(2,2),(2,0),(0,2)]\n");
  EXPECT_NE(bowtie.text().find("floor 'f': the outline crosses itself"), std::string::npos)
      << bowtie.text();
  auto outside =
      load("add floor f points=[(0,0),(4,0),(4,4),(0,4)] holes=[[(10,10),(11,10),(11,11)]]\n");
  EXPECT_NE(outside.text().find("hole 1 is outside the outline"), std::string::npos)
      << outside.text();
  auto crossing =
      load("add floor f points=[(0,0),(4,0),(4,4),(0,4)] holes=[[(3,1),(6,1),(6,2),(3,2)]]\n");
  EXPECT_NE(crossing.text().find("the outline crosses hole 1"), std::string::npos)
      << crossing.text();
  auto nested = load(
      "add floor f points=[(0,0),(9,0),(9,9),(0,9)] holes=[[(1,1),(8,1),(8,8),(1,8)], "
      "[(3,3),(4,3),(4,4)]]\n");
  EXPECT_NE(nested.text().find("hole 2 lies in hole 1"), std::string::npos) << nested.text();
}

TEST(Validate, TrajectoryPosesAndTimesAreRangeChecked) {
  const auto dir = testing::temp_dir("trajectory_range");
  testing::write(dir / "far.txt", "0 0 0 1 0 0 0\n1 1e300 0 1 0 0 0\n");
  testing::write(dir / "close.txt",
                 "0 0 0 1 0 0 0\n100000.000 1 0 1 0 0 0\n100000.001 2 0 1 0 0 0\n");
  testing::write(dir / "a.scene",
                 "navigate path p file=\"far.txt\"\nnavigate path q file=\"close.txt\"\n");
  DiagnosticList d;
  EXPECT_FALSE(load_scene(dir / "a.scene", LoadOptions{}, d));
  EXPECT_NE(d.to_string().find("far.txt:2:1: error: position out of range"), std::string::npos)
      << d.to_string();
  EXPECT_NE(d.to_string().find("close.txt:3:1: error: timestamps too close"), std::string::npos)
      << d.to_string();
}

}  // namespace
}  // namespace storey::script
