#include "storey/sim/survey_plan.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <map>
#include <set>

#include "scratch_path.hpp"
#include "storey/core/dataset.hpp"
#include "storey/core/file_io.hpp"
#include "storey/sim/buildings.hpp"
#include "storey/sim/simulate.hpp"

namespace storey::sim {
namespace {

namespace fs = std::filesystem;

// Plans a survey of `world` (a script file), writes it beside the world as plan.scene and drives
// the robot along it (laser, odometry and IMU). Returns the levels of the truth in the order the
// robot stood on them, each stay once; fails the test where planning or driving fails.
std::vector<std::string> plan_and_drive(const fs::path& world, const fs::path& dir,
                                        SurveyPlan* plan_out = nullptr) {
  DiagnosticList d;
  const std::optional<SurveyPlan> plan = plan_survey_of_file(world, {}, d);
  EXPECT_TRUE(plan) << world << ":\n" << d.to_string();
  if (!plan) return {};
  if (plan_out) *plan_out = *plan;
  const fs::path script = dir / "plan.scene";
  std::string why;
  const std::string reference = fs::absolute(world).lexically_relative(fs::absolute(dir)).string();
  EXPECT_TRUE(write_file_atomically(
      script, format_survey_script(*plan, reference, "planned", std::nullopt), &why))
      << why;
  SimulateRequest r;
  r.world = script;
  r.path = "planned";
  r.output = dir / "run";
  r.stereo = false;
  SimulateReport report;
  const bool driven = simulate(r, &report, d);
  EXPECT_TRUE(driven) << world << ":\n" << d.to_string();
  if (!driven) return {};
  EXPECT_NEAR(report.path_length, plan->length, 0.05 * plan->length + 1.0);
  const std::optional<Dataset> run = read_dataset(r.output, d);
  EXPECT_TRUE(run) << d.to_string();
  std::vector<std::string> visits;
  if (run)
    for (const TruthSample& t : run->truth)
      if (visits.empty() || visits.back() != t.level) visits.push_back(t.level);
  return visits;
}

fs::path fresh_dir(const std::string& name) {
  const fs::path dir = storey::scratch_path(name);
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

// Generated buildings of three storeys, one with a split level and a mezzanine: the planned tour
// drives without running into anything, stands on every level, comes back through each level
// between the start and the top (entered twice), sees the floor, and ends where it began.
TEST(SurveyPlan, AGeneratedBuildingsTourDrivesThroughEveryLevelAndBack) {
  for (const double split : {1.0, 0.0}) {
    BuildingGeneratorOptions o;
    o.min_storeys = 3;
    o.max_storeys = 3;
    o.split_level_chance = split;
    o.mezzanine_chance = split;
    const unsigned long long seed = split > 0.0 ? 5 : 1;
    const GeneratedBuilding b = generate_building(seed, o);
    ASSERT_EQ(b.mezzanine, split > 0.0);
    const fs::path dir = fresh_dir("storey_plan_" + std::to_string(seed));
    std::string why;
    // Not world.scene: the simulator keeps that name in truth/ for the script it drives.
    ASSERT_TRUE(write_file_atomically(dir / "building.scene", b.script, &why)) << why;
    SurveyPlan plan;
    const std::vector<std::string> visits = plan_and_drive(dir / "building.scene", dir, &plan);
    std::map<std::string, int> entered;
    for (const std::string& v : visits) ++entered[v];
    EXPECT_EQ(entered.size(),
              static_cast<std::size_t>(3 + (b.split_level ? 1 : 0) + (b.mezzanine ? 1 : 0)))
        << seed;
    EXPECT_GE(entered["ground"], 2);
    EXPECT_GE(entered["first"], 2);
    EXPECT_GE(entered["second"], 1);
    EXPECT_GE(plan.coverage, 0.95);
    ASSERT_GE(plan.points.size(), 3u);
    EXPECT_LT((plan.points.front() - plan.points.back()).norm(), 1e-9);
    EXPECT_EQ(plan.level, "ground");
  }
}

// Every example building gets a tour the robot drives, on each of its levels.
TEST(SurveyPlan, EveryExampleGetsATourItsRobotDrives) {
  const fs::path examples = fs::path(STOREY_SOURCE_DIR) / "examples";
  const std::map<std::string, std::set<std::string>> levels = {
      {"test-site", {"lab", "corridor", "street"}},
      {"two-storey", {"ground", "upper", "terrace"}},
      {"office", {"office"}},
      {"tutorial", {"ground_floor", "terrace"}}};
  for (const auto& [name, expected] : levels) {
    const fs::path dir = fresh_dir("storey_plan_" + name);
    const std::vector<std::string> visits =
        plan_and_drive(examples / name / (name + ".scene"), dir);
    EXPECT_EQ(std::set<std::string>(visits.begin(), visits.end()), expected) << name;
  }
}

// The same world gives the same plan, and another start gives another.
TEST(SurveyPlan, IsTheSameForTheSameWorldAndStartsWhereAsked) {
  const fs::path world = fs::path(STOREY_SOURCE_DIR) / "examples" / "tutorial" / "tutorial.scene";
  DiagnosticList d;
  const std::optional<SurveyPlan> a = plan_survey_of_file(world, {}, d);
  const std::optional<SurveyPlan> b = plan_survey_of_file(world, {}, d);
  ASSERT_TRUE(a && b) << d.to_string();
  EXPECT_EQ(format_survey_script(*a, "w.scene", "p", 0.4),
            format_survey_script(*b, "w.scene", "p", 0.4));
  SurveyPlanOptions o;
  o.start = Eigen::Vector2d(6.5, 2.0);
  const std::optional<SurveyPlan> c = plan_survey_of_file(world, o, d);
  ASSERT_TRUE(c) << d.to_string();
  EXPECT_LT((c->points.front().head<2>() - *o.start).norm(), 0.1);
  // A start inside a wall, or on no floor, is refused with the reason.
  o.start = Eigen::Vector2d(0.0, 3.0);
  DiagnosticList wall;
  EXPECT_FALSE(plan_survey_of_file(world, o, wall));
  EXPECT_NE(wall.to_string().find("the start (0.00, 3.00) on level 'ground_floor'"),
            std::string::npos)
      << wall.to_string();
  o.start_level = "attic";
  DiagnosticList no_level;
  EXPECT_FALSE(plan_survey_of_file(world, o, no_level));
  EXPECT_NE(no_level.to_string().find("no level 'attic'"), std::string::npos);
}

std::optional<SurveyPlan> plan_text(const std::string& text, DiagnosticList& d) {
  const fs::path dir = fresh_dir("storey_plan_text");
  std::string why;
  EXPECT_TRUE(write_file_atomically(dir / "world.scene", text, &why)) << why;
  return plan_survey_of_file(dir / "world.scene", {}, d);
}

// Two rooms side by side; the wall between them has a door only where `door` says.
std::string two_rooms(bool door, const std::string& extra = "") {
  return std::string(
             "add level ground z=0 height=2.8\n"
             "add floor f points=[(0, 0), (10, 0), (10, 5), (0, 5)]\n"
             "add wall s from=(0, 0) to=(10, 0)\n"
             "add wall e from=(10, 0) to=(10, 5)\n"
             "add wall n from=(10, 5) to=(0, 5)\n"
             "add wall w from=(0, 5) to=(0, 0)\n"
             "add wall middle from=(5, 0) to=(5, 5)\n") +
         (door ? "add door d wall=middle offset=2.5 width=0.9 open=90\n" : "") + extra;
}

// A room no door opens is an error naming its level and where it is; with the door, both rooms
// are seen.
TEST(SurveyPlan, ARoomWithoutADoorIsAnErrorNamingIt) {
  DiagnosticList with;
  const std::optional<SurveyPlan> plan = plan_text(two_rooms(true), with);
  ASSERT_TRUE(plan) << with.to_string();
  bool west = false, east = false;
  for (const Eigen::Vector3d& p : plan->points) {
    west = west || p.x() < 4.0;
    east = east || p.x() > 6.0;
  }
  EXPECT_TRUE(west && east);
  DiagnosticList without;
  EXPECT_FALSE(plan_text(two_rooms(false), without));
  const std::string text = without.to_string();
  EXPECT_NE(text.find("world.scene: error: a room of"), std::string::npos) << text;
  EXPECT_NE(text.find("on level 'ground' cannot be reached from the start"), std::string::npos)
      << text;
}

// A level no stair, ramp or step leads to is an error naming it; a stair up makes it reachable.
TEST(SurveyPlan, ALevelNoFlightLeadsToIsAnErrorNamingIt) {
  const std::string upper =
      "add level loft z=1.2 height=2\n"
      "add floor loft_floor level=loft points=[(0.5, 3.1), (4.5, 3.1), (4.5, 4.9), (0.5, 4.9)]\n";
  DiagnosticList d;
  EXPECT_FALSE(plan_text(two_rooms(true, upper), d));
  EXPECT_NE(d.to_string().find("level 'loft' cannot be reached from the start on 'ground'"),
            std::string::npos)
      << d.to_string();
  const std::string stair =
      upper + "add stairs up level=ground to=loft at=(2.5, 1.2) yaw=90 width=1.0\n";
  DiagnosticList ok;
  const std::optional<SurveyPlan> plan = plan_text(two_rooms(true, stair), ok);
  ASSERT_TRUE(plan) << ok.to_string();
  EXPECT_NE(std::find(plan->levels.begin(), plan->levels.end(), "loft"), plan->levels.end());
}

// A glass wall is as solid to the plan as any other: a room behind one, with no door, cannot
// be reached.
TEST(SurveyPlan, GlassIsNoWayThrough) {
  DiagnosticList d;
  EXPECT_FALSE(plan_text(two_rooms(false, "change middle material=glass\n"), d));
  EXPECT_NE(d.to_string().find("a room of"), std::string::npos) << d.to_string();
}

}  // namespace
}  // namespace storey::sim
