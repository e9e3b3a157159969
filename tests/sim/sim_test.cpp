#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <opencv2/imgcodecs.hpp>

#include "scratch_path.hpp"
#include "simulate_world.hpp"
#include "storey/core/angles.hpp"
#include "storey/core/dataset.hpp"
#include "storey/core/file_io.hpp"
#include "storey/script/scene.hpp"
#include "storey/sim/simulate.hpp"

namespace storey::sim {
namespace {

namespace fs = std::filesystem;

// A 20 x 10 m floor, a wall along x = 5 (its face toward the robot at x = 4.9), and a path.
const char* kRoom =
    "add floor f points=[(-5, -5), (15, -5), (15, 5), (-5, 5)]\n"
    "add wall w from=(5, -5) to=(5, 5) thickness=0.2 material=brick\n"
    "navigate path p speed=0.3 points=[(0, 0), (1, 0)]\n";

using test::SimRun;
using test::simulate_world;

SimOptions noiseless() {
  SimOptions s;
  s.laser.range_sigma = 0;
  s.laser.dropout = 0;
  s.odometry = {0, 0, 0, 1.0};
  s.imu.angle_sigma = s.imu.angle_bias_sigma = s.imu.yaw_drift = 0;
  s.imu.accel_sigma = s.imu.accel_bias_sigma = 0;
  return s;
}

TEST(Simulator, LaserRaysHitTheWallWhereGeometrySays) {
  SimRun run = simulate_world("laser", kRoom, noiseless());
  ASSERT_TRUE(run.ok && run.dataset) << run.diagnostics.to_string();
  const LaserScan& first = run.dataset->laser.front();
  ASSERT_EQ(first.ranges.size(), 180u);
  // The laser is 0.15 m ahead of the robot at x = 0, 0.3 m up: the wall's face at x = 4.9 is
  // 4.75 m ahead, and a reading at angle a sees it at 4.75 / cos(a).
  for (int i = 45; i < 135; i += 5) {
    const double a = (-90.0 + i) * kRadiansPerDegree;
    EXPECT_NEAR(first.ranges[static_cast<std::size_t>(i)], 4.75 / std::cos(a), 0.002) << i;
  }
  // Readings along the wall's length (beyond 5 m of floor to the sides): max range or the
  // room's other walls; never shorter than the wall allows.
  EXPECT_GE(first.ranges[0], 4.0);
  // The laser mounted 10 cm further forward sees the wall 10 cm nearer.
  SimOptions forward = noiseless();
  forward.calibration.laser_to_robot.x = 0.25;
  SimRun moved = simulate_world("laser_mount", kRoom, forward);
  ASSERT_TRUE(moved.ok && moved.dataset) << moved.diagnostics.to_string();
  EXPECT_NEAR(moved.dataset->laser.front().ranges[90], 4.65, 0.002);
}

TEST(Simulator, GlassIsNotSeenByTheLaser) {
  const std::string script =
      std::string(kRoom) + "add box pane at=(3, 0) size=(0.05, 4, 2) material=glass\n";
  SimRun run = simulate_world("glass", script, noiseless());
  ASSERT_TRUE(run.ok && run.dataset) << run.diagnostics.to_string();
  EXPECT_NEAR(run.dataset->laser.front().ranges[90], 4.75, 0.002);
}

TEST(Simulator, TheImuPitchShowsAFiveCentimetreStep) {
  const std::string script =
      "add level upper z=0 height=3\nadd level lower z=-0.05 height=3\n"
      "add floor a level=upper points=[(-2, -2), (2, -2), (2, 2), (-2, 2)]\n"
      "add floor b level=lower points=[(2, -2), (6, -2), (6, 2), (2, 2)]\n"
      "navigate path p level=upper speed=0.3 points=[(0, 0), (4, 0)]\n";
  SimRun run = simulate_world("step", script, noiseless());
  ASSERT_TRUE(run.ok && run.dataset) << run.diagnostics.to_string();
  double largest = 0, before = 0;
  for (const ImuReading& m : run.dataset->imu) {
    largest = std::max(largest, std::abs(m.pitch));
    if (m.timestamp < 3.0) before = std::max(before, std::abs(m.pitch));
  }
  EXPECT_GT(largest, 3.0 * kRadiansPerDegree);  // nose down over the edge
  EXPECT_LT(before, 0.1 * kRadiansPerDegree);
  EXPECT_EQ(run.dataset->truth.front().level, "upper");
  EXPECT_EQ(run.dataset->truth.back().level, "lower");
  EXPECT_NEAR(run.dataset->truth.back().pose.z, -0.05, 1e-4);
}

// Split levels 10 cm apart: a stair from the lower one to a floor 1.05 m up passes the upper
// split level's height on its way, but the robot is on that level only where its floor is. The
// truth labels the stair with the level the robot left until it stands on the floor above.
TEST(Simulator, TruthLevelsFollowTheFloorUnderTheRobotNotItsHeightAlone) {
  const std::string script =
      "add level hall z=0 height=3\nadd level split z=0.1 height=3\n"
      "add level gallery z=1.05 height=3\n"
      "add floor a level=hall points=[(-2, -2), (4, -2), (4, 2), (-2, 2)]\n"
      "add floor b level=split points=[(-2, 3), (4, 3), (4, 7), (-2, 7)]\n"
      "add floor c level=gallery points=[(5.68, -2), (10, -2), (10, 2), (5.68, 2)]\n"
      "add stairs s level=hall to=gallery at=(4, 0) yaw=0 count=6 width=1.2\n"
      "navigate path p level=hall speed=0.3 points=[(0, 0), (8.5, 0)]\n";
  SimRun run = simulate_world("split_stair", script, noiseless());
  ASSERT_TRUE(run.ok && run.dataset) << run.diagnostics.to_string();
  const auto& t = run.dataset->truth;
  ASSERT_FALSE(t.empty());
  EXPECT_EQ(t.front().level, "hall");
  EXPECT_NEAR(t.back().pose.z, 1.05, 0.01);
  EXPECT_EQ(t.back().level, "gallery");
  int changes = 0, on_stair_between = 0;
  for (std::size_t i = 0; i < t.size(); ++i) {
    EXPECT_NE(t[i].level, "split") << "at x = " << t[i].pose.x << ", z = " << t[i].pose.z;
    if (i > 0 && t[i].level != t[i - 1].level) ++changes;
    if (t[i].pose.z > 0.15 && t[i].pose.z < 1.0) {
      ++on_stair_between;
      EXPECT_EQ(t[i].level, "hall");
    }
  }
  EXPECT_EQ(changes, 1);
  EXPECT_GT(on_stair_between, 5);
}

// truth/ holds the world as it was simulated: its script as world.scene whatever its name, even
// named without a folder, and what it includes, at the same relative paths so that the copy
// loads; scripts beside it that it does not use stay out, and a file that would take one of the
// simulator's own truth names is an error.
TEST(Simulator, TruthHoldsTheWorldItsIncludesAndNothingElse) {
  const fs::path base = storey::scratch_path("storey_sim_truth_copy");
  fs::remove_all(base);
  fs::create_directories(base / "rooms");
  std::string why;
  ASSERT_TRUE(write_file_atomically(base / "building.scene",
                                    std::string("include \"rooms/walls.scene\"\n") + kRoom, &why));
  ASSERT_TRUE(write_file_atomically(base / "rooms" / "walls.scene",
                                    "add wall w2 from=(-4, -5) to=(-4, 5) thickness=0.2\n", &why));
  ASSERT_TRUE(
      write_file_atomically(base / "unrelated.scene", "add wall x from=(0, 0) to=(1, 0)\n", &why));
  const fs::path before = fs::current_path();
  fs::current_path(base);
  SimulateRequest r;
  r.world = "building.scene";  // no folder
  r.path = "p";
  r.output = "run";
  r.options = noiseless();
  SimulateReport report;
  DiagnosticList diagnostics;
  const bool ok = simulate(r, &report, diagnostics);
  fs::current_path(before);
  ASSERT_TRUE(ok) << diagnostics.to_string();
  const fs::path truth = base / "run" / "truth";
  EXPECT_TRUE(fs::exists(truth / "world.scene"));
  EXPECT_FALSE(fs::exists(truth / "building.scene"));
  EXPECT_TRUE(fs::exists(truth / "rooms" / "walls.scene"));
  EXPECT_FALSE(fs::exists(truth / "unrelated.scene"));
  DiagnosticList d;
  const std::optional<script::Scene> copy = script::load_scene(truth / "world.scene", {}, d);
  ASSERT_TRUE(copy) << d.to_string();
  EXPECT_NE(copy->find("w2"), nullptr);
  EXPECT_EQ(copy->find("x"), nullptr);
  // An included file by the name of the simulator's own truth: an error, and no run.
  ASSERT_TRUE(write_file_atomically(base / "clash.scene",
                                    std::string("include \"world.scene\"\n") + kRoom, &why));
  ASSERT_TRUE(write_file_atomically(base / "world.scene", "", &why));
  r.world = base / "clash.scene";
  r.output = base / "clash_run";
  DiagnosticList clash;
  EXPECT_FALSE(simulate(r, &report, clash));
  EXPECT_NE(clash.to_string().find("rename it"), std::string::npos) << clash.to_string();
  EXPECT_FALSE(fs::exists(base / "clash_run"));
}

TEST(Simulator, OdometryDriftHasTheConfiguredStatistics) {
  SimOptions s = noiseless();
  s.odometry.translation_sigma = 0.05;
  s.odometry.scale = 1.02;
  const std::string script =
      "add floor f points=[(-5, -5), (40, -5), (40, 5), (-5, 5)]\n"
      "navigate path p speed=0.3 points=[(0, 0), (30, 0)]\n";
  SimRun run = simulate_world("odometry", script, s);
  ASSERT_TRUE(run.ok && run.dataset) << run.diagnostics.to_string();
  const auto& o = run.dataset->odometry;
  const auto& t = run.dataset->truth;
  ASSERT_EQ(o.size(), t.size());
  // Per step: measured distance = scale x true distance + N(0, sigma^2 x true distance).
  double sum = 0, sum2 = 0;
  int n = 0;
  for (std::size_t i = 1; i < o.size(); ++i) {
    const double truth = std::hypot(t[i].pose.x - t[i - 1].pose.x, t[i].pose.y - t[i - 1].pose.y);
    if (truth < 0.02) continue;
    const double measured =
        std::hypot(o[i].pose.x - o[i - 1].pose.x, o[i].pose.y - o[i - 1].pose.y);
    const double z =
        (measured - s.odometry.scale * truth) / (s.odometry.translation_sigma * std::sqrt(truth));
    sum += z;
    sum2 += z * z;
    ++n;
  }
  ASSERT_GT(n, 500);
  const double mean = sum / n, sd = std::sqrt(sum2 / n - mean * mean);
  EXPECT_NEAR(mean, 0.0, 0.15);
  EXPECT_NEAR(sd, 1.0, 0.1);
  // Over the whole run the scale error dominates: 2 % of 30 m.
  EXPECT_NEAR(o.back().pose.x - t.back().pose.x, 0.02 * 30, 0.2);
}

TEST(Simulator, StereoDisparityIsFocalTimesBaselineOverDepth) {
  SimOptions s = noiseless();
  s.stereo.disparity_sigma = 0;
  const std::string script =
      "add floor f points=[(-5, -5), (15, -5), (15, 5), (-5, 5)]\n"
      "add wall w from=(2, -5) to=(2, 5) thickness=0.2 material=brick\n"
      "navigate path p speed=0.3 points=[(0, 0), (0.3, 0)]\n";
  SimRun run = simulate_world("stereo", script, s, true);
  ASSERT_TRUE(run.ok && run.dataset) << run.diagnostics.to_string();
  ASSERT_GE(run.dataset->stereo.size(), 1u);
  const StereoFrame& frame = run.dataset->stereo.front();
  cv::Mat disparity = cv::imread((run.dir / frame.disparity).string(), cv::IMREAD_UNCHANGED);
  ASSERT_EQ(disparity.type(), CV_16UC1);
  cv::Mat left = cv::imread((run.dir / frame.left).string());
  ASSERT_EQ(left.cols, 640);
  // The optical axis meets the wall's face (x = 1.9) from the camera at x = 0.15, 1 m up,
  // pitched 25 deg down: along the axis, z = 1.75 / cos(25 deg).
  const CameraCalibration& cam = run.dataset->calibration.camera;
  const double z = 1.75 / std::cos(25 * kRadiansPerDegree);
  const double expected = cam.fx * cam.baseline / z;
  int valid = 0;
  for (int y = 235; y < 245; ++y)
    for (int x = 315; x < 325; ++x) {
      const std::uint16_t raw = disparity.at<std::uint16_t>(y, x);
      if (raw == 0) continue;
      ++valid;
      EXPECT_NEAR(raw / 256.0, expected, 0.1) << x << "," << y;
    }
  EXPECT_GT(valid, 50);
  // The left band, seen by no right image, is invalid.
  EXPECT_EQ(disparity.at<std::uint16_t>(240, 2), 0);
}

TEST(Simulator, TheSameSeedGivesTheSameBytes) {
  SimRun a = simulate_world("seed_a", kRoom, {}, true, 42);
  SimRun b = simulate_world("seed_b", kRoom, {}, true, 42);
  SimRun c = simulate_world("seed_c", kRoom, {}, false, 43);
  ASSERT_TRUE(a.ok && b.ok && c.ok);
  std::string why;
  EXPECT_EQ(read_file(a.dir / "laser.clf", &why), read_file(b.dir / "laser.clf", &why));
  EXPECT_EQ(read_file(a.dir / "imu.csv", &why), read_file(b.dir / "imu.csv", &why));
  EXPECT_NE(read_file(a.dir / "laser.clf", &why), read_file(c.dir / "laser.clf", &why));
  // Stereo frames are made on worker threads, each with its own noise seed: still the same.
  ASSERT_FALSE(a.dataset->stereo.empty());
  for (const StereoFrame& f : a.dataset->stereo) {
    EXPECT_EQ(read_file(a.dir / f.disparity, &why), read_file(b.dir / f.disparity, &why));
    EXPECT_EQ(read_file(a.dir / f.left, &why), read_file(b.dir / f.left, &why));
  }
}

TEST(Simulator, BadWorldsAreClearErrorsAndLeaveNoDataset) {
  const std::string no_floor =
      "add floor f points=[(-1, -1), (1, -1), (1, 1), (-1, 1)]\n"
      "navigate path p points=[(0, 0), (3, 0)]\n";
  SimRun a = simulate_world("no_floor", no_floor);
  EXPECT_FALSE(a.ok);
  EXPECT_NE(a.diagnostics.to_string().find("path 'p': no floor under the robot"), std::string::npos)
      << a.diagnostics.to_string();
  EXPECT_FALSE(fs::exists(a.dir));
  const std::string through_wall =
      "add floor f points=[(-5, -5), (15, -5), (15, 5), (-5, 5)]\n"
      "add wall w from=(5, -5) to=(5, 5)\nnavigate path p points=[(0, 0), (8, 0)]\n";
  SimRun b = simulate_world("wall", through_wall);
  EXPECT_FALSE(b.ok);
  EXPECT_NE(b.diagnostics.to_string().find("runs into wall 'w'"), std::string::npos)
      << b.diagnostics.to_string();
  EXPECT_FALSE(fs::exists(b.dir));
  SimRun c = simulate_world("syntax", "add wal w\n");
  EXPECT_FALSE(c.ok);
  EXPECT_NE(c.diagnostics.to_string().find("world.scene:1:5: error:"), std::string::npos)
      << c.diagnostics.to_string();
  // No temporary directory is left beside the output either.
  for (const char* name : {"no_floor", "wall"})
    for (const auto& e :
         fs::directory_iterator(storey::scratch_path("storey_sim_" + std::string(name))))
      EXPECT_EQ(e.path().filename().string().find(".partial"), std::string::npos) << e.path();
}

}  // namespace
}  // namespace storey::sim

namespace storey::sim {
namespace {

// The example worlds' simulator paths drive from end to end (without the camera, for time).
TEST(ExampleWorlds, EveryPathIsDrivenThroughItsLevels) {
  struct Case {
    const char* world;
    const char* path;
    std::vector<std::string> levels;  // in the order first visited
    double min_seconds, max_seconds;
  };
  const std::vector<Case> cases = {
      {"examples/test-site/test-site.scene", "survey", {"lab", "corridor", "street"}, 720, 840},
      {"examples/two-storey/two-storey.scene", "tour", {"ground", "terrace", "upper"}, 200, 400},
      {"examples/office/office.scene", "patrol", {"office"}, 400, 700},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.world);
    const fs::path out = storey::scratch_path("storey_sim_examples") / c.path;
    fs::create_directories(out.parent_path());
    SimulateRequest r;
    r.world = fs::path(STOREY_SOURCE_DIR) / c.world;
    r.path = c.path;
    r.output = out;
    r.stereo = false;
    SimulateReport report;
    DiagnosticList d;
    ASSERT_TRUE(simulate(r, &report, d)) << d.to_string();
    EXPECT_GE(report.simulated_seconds, c.min_seconds);
    EXPECT_LE(report.simulated_seconds, c.max_seconds);
    std::optional<Dataset> data = read_dataset(out, d);
    ASSERT_TRUE(data) << d.to_string();
    std::vector<std::string> seen;
    std::size_t returns = 0;
    for (const TruthSample& t : data->truth) {
      if (seen.empty() || seen.back() != t.level) {
        if (std::find(seen.begin(), seen.end(), t.level) != seen.end()) ++returns;
        seen.push_back(t.level);
      }
    }
    for (const std::string& level : c.levels) {
      EXPECT_NE(std::find(seen.begin(), seen.end(), level), seen.end()) << level;
    }
    if (c.levels.size() > 1) {
      EXPECT_GT(returns, 0u);  // a level visited again: the loop case
    }
  }
}

}  // namespace
}  // namespace storey::sim
