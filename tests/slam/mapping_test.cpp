// The steps of the multi-level SLAM stage on small made-up inputs: transitions from the IMU's
// pitch, the levels' heights from the transitions (1D SLAM on z), the back ends by name. The
// whole stage on a simulated run is in tests/pipeline/.
#include "storey/slam/mapping.hpp"

#include <gtest/gtest.h>

#include <functional>
#include <limits>

#include <cmath>

#include "slam_test_util.hpp"
#include "storey/core/angles.hpp"
#include "storey/slam/options.hpp"

namespace storey::slam {
namespace {

Transition climbing(double dz) {
  Transition t;
  t.motion.translation().z() = dz;
  return t;
}

TEST(DetectTransitions, JoinsNearExcursionsOfThePitchAndWidensThem) {
  std::vector<ImuReading> imu;
  for (int i = 0; i <= 200; ++i) {
    ImuReading r;
    r.timestamp = 0.1 * i;
    // Tilted from 5 to 6 s and from 6.5 to 7 s (one transition), and from 15 to 16 s.
    const bool tilted = (r.timestamp > 4.95 && r.timestamp < 6.05) ||
                        (r.timestamp > 6.45 && r.timestamp < 7.05) ||
                        (r.timestamp > 14.95 && r.timestamp < 16.05);
    r.pitch = tilted ? -0.2 : 0.01;
    imu.push_back(r);
  }
  const std::vector<Transition> t = detect_transitions(imu, TransitionOptions{});
  ASSERT_EQ(t.size(), 2u);
  EXPECT_NEAR(t[0].start, 4.5, 1e-9);
  EXPECT_NEAR(t[0].end, 7.5, 1e-9);
  EXPECT_NEAR(t[1].start, 14.5, 1e-9);
  EXPECT_NEAR(t[1].end, 16.5, 1e-9);
}

// The candidates after a climb are the known levels within the gate, nearest in height first;
// entering one fuses the height, entering size() makes a new level.
TEST(LevelHeights, CandidatesAreTheLevelsWithinTheGateNearestFirst) {
  LevelHeights h(LevelOptions{});
  EXPECT_TRUE(h.candidates(3.0).empty());
  EXPECT_EQ(h.enter(h.size(), 3.0), 1u);
  EXPECT_EQ(h.enter(h.size(), 0.04), 2u);  // a split level 4 cm above the first storey
  ASSERT_EQ(h.size(), 3u);
  // Down 3.02 m from 3.04 m: the ground (2 cm off) first, nothing else within the gate.
  EXPECT_EQ(h.candidates(-3.02), std::vector<std::size_t>({0u}));
  // From the split level down 3 cm: the first storey 1 cm off, then the split level itself.
  EXPECT_EQ(h.candidates(-0.03), std::vector<std::size_t>({1u, 2u}));
  EXPECT_EQ(h.enter(1, -0.03), 1u);
  EXPECT_EQ(h.current(), 1u);
  EXPECT_NEAR(h.z()[1], 3.0, 0.02);
}

TEST(LevelHeights, AReturnToAKnownHeightMergesAndANewOneMakesALevel) {
  // Up 3 m, down again (2 cm short), up 3 m again, then up 2.9 m more.
  std::vector<Transition> transitions = {climbing(3.0), climbing(-2.98), climbing(3.0),
                                         climbing(2.9)};
  const std::vector<double> z = level_heights(&transitions, LevelOptions{});
  ASSERT_EQ(z.size(), 3u);
  EXPECT_EQ(z[0], 0.0);  // the first level is the reference
  EXPECT_NEAR(z[1], 3.0, 0.03);
  EXPECT_NEAR(z[2], z[1] + 2.9, 0.03);
  EXPECT_EQ(transitions[0].from_level, 0u);
  EXPECT_EQ(transitions[0].to_level, 1u);
  EXPECT_EQ(transitions[1].to_level, 0u);  // back on the first level, within the gate
  EXPECT_EQ(transitions[2].from_level, 0u);
  EXPECT_EQ(transitions[2].to_level, 1u);
  EXPECT_EQ(transitions[3].to_level, 2u);
}

TEST(LevelHeights, HeightsCloserThanTheMergeDistanceAreOneLevel) {
  LevelOptions options;
  options.dz_sigma = 0.0;
  options.dz_sigma_per_metre = 0.0;
  std::vector<Transition> transitions = {climbing(0.02), climbing(0.1)};
  const std::vector<double> z = level_heights(&transitions, options);
  ASSERT_EQ(z.size(), 2u);  // 2 cm: the same level; 12 cm: another
  EXPECT_EQ(transitions[0].to_level, 0u);
  EXPECT_EQ(transitions[1].to_level, 1u);
  EXPECT_NEAR(z[1], 0.1, 1e-9);  // the first level keeps z = 0: its variance is 0
}

// A run whose IMU turns the prediction gives local matching the gyro's rotation sigmas; one
// with no IMU, or with imu_heading off, keeps the wheels'. Nothing else changes.
TEST(MappingOptions, TheLevelsTakeTheGyrosRotationSigmasWhereTheImuTurnsThePrediction) {
  MappingOptions o;
  o.slam.local.imu_rotation_sigma_per_radian = 0.003;
  o.slam.local.imu_rotation_sigma_per_metre = 0.004;
  const LocalSlamOptions with = o.for_levels(true).slam.local;
  EXPECT_EQ(with.rotation_sigma_per_radian, 0.003);
  EXPECT_EQ(with.rotation_sigma_per_metre, 0.004);
  EXPECT_EQ(with.translation_sigma_per_metre, o.slam.local.translation_sigma_per_metre);
  EXPECT_EQ(with.rotation_sigma, o.slam.local.rotation_sigma);
  const LocalSlamOptions without = o.for_levels(false).slam.local;
  EXPECT_EQ(without.rotation_sigma_per_radian, o.slam.local.rotation_sigma_per_radian);
  EXPECT_EQ(without.rotation_sigma_per_metre, o.slam.local.rotation_sigma_per_metre);
  o.imu_heading = false;
  EXPECT_EQ(o.for_levels(true).slam.local.rotation_sigma_per_radian,
            o.slam.local.rotation_sigma_per_radian);
  EXPECT_LT(MappingOptions{}.slam.local.imu_rotation_sigma_per_radian,
            MappingOptions{}.slam.local.rotation_sigma_per_radian);
}

TEST(MakeLevelSlam, TheGridBackEndByNameAndNoneForAnUnknownName) {
  MappingOptions options;
  EXPECT_EQ(options.backend, "grid");
  ASSERT_EQ(slam_backend_names().size(), 1u);
  std::unique_ptr<LevelSlam> grid = make_level_slam(options);
  ASSERT_NE(grid, nullptr);
  EXPECT_NE(dynamic_cast<Slam2d*>(grid.get()), nullptr);
  options.backend = "gmapping";
  EXPECT_EQ(make_level_slam(options), nullptr);
}

TEST(MapRecording, AnUnknownBackEndIsAnError) {
  Dataset recording;
  recording.name = "run";
  LaserScan scan;
  scan.ranges = {1.0, 1.0, 1.0};
  recording.laser = {scan};
  MappingOptions options;
  options.backend = "nope";
  DiagnosticList diagnostics;
  EXPECT_FALSE(map_recording(recording, options, diagnostics, nullptr));
  EXPECT_NE(diagnostics.to_string().find("run: error: no SLAM back end 'nope'"), std::string::npos)
      << diagnostics.to_string();
}

// A drive through the test room: `n` scans 0.1 m apart, each with its line in a log.
Dataset room_drive(int n) {
  Dataset d;
  d.name = "drive";
  d.laser_file = "drive.clf";
  const std::vector<test::Segment> room = test::test_room();
  for (int i = 0; i < n; ++i) {
    const Rigid2 pose(0.1 * i, 0.5, 0.02 * i);
    LaserScan s = test::scan_at(room, pose, 20.0, 180);
    s.odometry = pose.to_pose();
    s.laser = s.odometry;
    s.timestamp = 0.2 * i;
    s.line = static_cast<std::uint32_t>(10 + i);
    d.laser.push_back(s);
  }
  return d;
}

TEST(BelieveOdometry, JumpsAndFarMountsAreNoMotionAndTheRestStaysAsItWas) {
  Dataset d = room_drive(5);
  std::vector<ScanInput> inputs = scan_inputs(d);
  const std::vector<ScanInput> before = inputs;
  EXPECT_EQ(believe_odometry(&inputs, ScanFilterOptions{}), 0u);
  for (std::size_t i = 0; i < inputs.size(); ++i)
    EXPECT_EQ(inputs[i].odometry.x(), before[i].odometry.x());
  // One reading 1000 m off (and its laser pose with it): two steps not believed.
  d.laser[2].odometry.x += 1000.0;
  d.laser[2].laser.x += 1000.0;
  inputs = scan_inputs(d);
  std::vector<std::uint32_t> lines;
  EXPECT_EQ(
      believe_odometry(&inputs, ScanFilterOptions{},
                       [&](const ScanInput& in, const std::string& what) {
                         lines.push_back(in.scan->line);
                         EXPECT_NE(what.find("filter.max_odometry_step (10 m)"), std::string::npos)
                             << what;
                       }),
      2u);
  EXPECT_EQ(lines, (std::vector<std::uint32_t>{12, 13}));
  // From the identity: scan 1's step, none to 2 and to 3, then scan 4's.
  EXPECT_NEAR(inputs[0].odometry.x(), 0.0, 1e-12);
  EXPECT_NEAR(inputs[2].odometry.x(), inputs[1].odometry.x(), 1e-12);
  EXPECT_NEAR(inputs[3].odometry.x(), inputs[1].odometry.x(), 1e-12);
  EXPECT_NEAR((inputs[4].odometry.translation() - inputs[3].odometry.translation()).norm(), 0.1,
              1e-9);
  // 1e308 overflows the step to inf: not believed either, and nothing is left non-finite.
  d = room_drive(3);
  d.laser[1].odometry = {1e308, -1e308, 1e308};
  inputs = scan_inputs(d);
  EXPECT_GE(believe_odometry(&inputs, ScanFilterOptions{}), 2u);
  for (const ScanInput& in : inputs) {
    EXPECT_TRUE(std::isfinite(in.odometry.x()) && std::isfinite(in.odometry.theta()));
    EXPECT_TRUE(std::isfinite(in.laser_in_robot.x()));
  }
}

// Scans every 0.1 s, `step` metres on along x each, and IMU readings every 0.05 s over the
// same time with the pitch `pitch_at(t)`.
struct StraightDrive {
  Dataset log;
  std::vector<ImuReading> imu;
};
StraightDrive straight_drive(int scans, double step,
                             const std::function<double(double)>& pitch_at) {
  StraightDrive out;
  for (int i = 0; i <= scans; ++i) {
    LaserScan s;
    s.timestamp = 0.1 * i;
    s.odometry = {step * i, 0.0, 0.0};
    s.laser = s.odometry;
    out.log.laser.push_back(s);
  }
  for (int i = 0; i <= 2 * scans; ++i) {
    ImuReading r;
    r.timestamp = 0.05 * i;
    r.pitch = pitch_at(r.timestamp);
    out.imu.push_back(r);
  }
  return out;
}

// Up a 30 deg flight: the wheels count 2 m along it, 10 cm a scan; the IMU reads the pitch.
// Dead reckoning puts the robot 1.73 m on in the plane and 1 m up, not 2 m on.
TEST(DeadReckoning, OnAFlightTheDistanceAlongTheGroundIsCosPitchOnAndSinPitchUp) {
  const double pitch = -30.0 * kPi / 180.0;  // nose up
  const StraightDrive drive = straight_drive(20, 0.1, [&](double) { return pitch; });
  const std::vector<ImuReading>& imu = drive.imu;
  const std::vector<ScanInput> inputs = scan_inputs(drive.log);
  const Eigen::Isometry3d m = dead_reckoning(inputs, imu, 0.0, 2.0);
  EXPECT_NEAR(m.translation().x(), 2.0 * std::cos(pitch), 0.01);
  EXPECT_NEAR(m.translation().y(), 0.0, 1e-9);
  EXPECT_NEAR(m.translation().z(), 1.0, 0.01);
  // Between two times within a scan's interval: its share of the step.
  const Eigen::Isometry3d part = dead_reckoning(inputs, imu, 1.02, 1.07);
  EXPECT_NEAR(part.translation().x(), 0.05 * std::cos(pitch), 1e-6);
  EXPECT_NEAR(part.translation().z(), 0.025, 1e-6);
  // On the level, the plane's motion is the odometry's and there is no climb.
  std::vector<ImuReading> level = imu;
  for (ImuReading& r : level) r.pitch = 0.0;
  const Eigen::Isometry3d flat = dead_reckoning(inputs, level, 0.0, 2.0);
  EXPECT_NEAR(flat.translation().x(), 2.0, 1e-9);
  EXPECT_NEAR(flat.translation().z(), 0.0, 1e-9);
}

// At a flight's foot the pitch goes from 0 to 30 deg nose up within a frame pair: odometry
// cannot say where in the pair, so the climb allowed is anything from none to all of the
// distance at 30 deg; on the flight, the pitch's own spread.
TEST(ClimbBounds, AreTheDistanceTimesTheSineOfTheLeastAndMostPitchOverThePair) {
  const StraightDrive drive = straight_drive(
      10, 0.04, [](double t) { return -std::min(1.0, 2.0 * t) * 30.0 * kPi / 180.0; });
  const std::vector<ImuReading>& imu = drive.imu;
  const std::vector<ScanInput> inputs = scan_inputs(drive.log);
  const auto [low, high] = climb_bounds(inputs, imu, 0.0, 1.0);
  EXPECT_NEAR(low, 0.0, 1e-9);
  EXPECT_NEAR(high, 0.4 * 0.5, 1e-9);
  const auto [on_low, on_high] = climb_bounds(inputs, imu, 0.6, 1.0);
  EXPECT_NEAR(on_low, 0.16 * 0.5, 1e-9);
  EXPECT_NEAR(on_high, 0.16 * 0.5, 1e-9);
}

TEST(MapRecording, AnOdometryJumpIsAWarningAtItsLineAndTheMapStaysTheRoomsSize) {
  for (const double jump : {1000.0, 1e5, 1e20, 1e308}) {
    Dataset d = room_drive(40);
    d.laser[20].odometry.x = jump;
    d.laser[20].laser.x = jump;
    DiagnosticList diagnostics;
    MappingReport report;
    const std::optional<MultiLevelMap> map =
        map_recording(d, MappingOptions{}, diagnostics, &report);
    ASSERT_TRUE(map) << diagnostics.to_string();
    EXPECT_NE(diagnostics.to_string().find("drive.clf:30:1: warning: odometry moves"),
              std::string::npos)
        << diagnostics.to_string();
    EXPECT_EQ(report.odometry_faults, 2u);
    // The room is 12 x 8 m and the laser sees 20 m.
    const OccupancyGrid& g = map->levels[0].grid;
    EXPECT_LT(g.width() * g.resolution(), 60.0) << jump;
    EXPECT_LT(g.height() * g.resolution(), 60.0) << jump;
    // The drive's end where it was (3.9 m on), the jump matched away.
    const Pose2& last = map->trajectory.back().pose;
    EXPECT_TRUE(std::isfinite(last.x) && std::isfinite(last.y));
    EXPECT_NEAR(std::hypot(last.x, last.y), 3.9, 0.3) << jump;
  }
}

TEST(MapRecording, ARobotStandingForMinutesAndALaserSeeingNothingAreBoundedWarnings) {
  // 40 scans of the drive, then 10 minutes standing at scan 20 (3000 scans 0.2 s apart), then
  // 30 scans with no return at all (+inf), then the rest of the drive.
  const Dataset drive = room_drive(40);
  Dataset d = drive;
  d.laser.assign(drive.laser.begin(), drive.laser.begin() + 21);
  double t = d.laser.back().timestamp;
  std::uint32_t line = d.laser.back().line;
  for (int i = 0; i < 3000; ++i) {
    LaserScan s = drive.laser[20];
    s.timestamp = t += 0.2;
    s.line = ++line;
    d.laser.push_back(s);
  }
  for (int i = 0; i < 30; ++i) {
    LaserScan s = drive.laser[20];
    s.ranges.assign(s.ranges.size(), std::numeric_limits<double>::infinity());
    s.timestamp = t += 0.2;
    s.line = ++line;
    d.laser.push_back(s);
  }
  for (std::size_t i = 21; i < drive.laser.size(); ++i) {
    LaserScan s = drive.laser[i];
    s.timestamp = t += 0.2;
    s.line = ++line;
    d.laser.push_back(s);
  }
  DiagnosticList diagnostics;
  MappingReport report;
  const std::optional<MultiLevelMap> map = map_recording(d, MappingOptions{}, diagnostics, &report);
  ASSERT_TRUE(map) << diagnostics.to_string();
  const std::string text = diagnostics.to_string();
  EXPECT_NE(text.find("drive.clf:30:1: warning: the robot stands still for 3031 scans (606 s"),
            std::string::npos)
      << text;
  EXPECT_NE(text.find("30 scan(s) had no usable reading"), std::string::npos) << text;
  // Every scan has a pose; the standing scans joined the map once per 5 s, not 3000 times.
  EXPECT_EQ(map->trajectory.size(), d.laser.size());
  EXPECT_LT(report.slam.scans, 40u + 606u / 5u + 10u);
  const Pose2& last = map->trajectory.back().pose;
  EXPECT_NEAR(std::hypot(last.x, last.y), 3.9, 0.3);
}

TEST(MapRecording, AMapBeyondMaxMapCellsIsAnErrorNamingTheSetting) {
  Dataset d = room_drive(10);
  MappingOptions options;
  options.slam.max_map_cells = 1e4;
  DiagnosticList diagnostics;
  EXPECT_FALSE(map_recording(d, options, diagnostics, nullptr));
  EXPECT_NE(diagnostics.to_string().find("drive.clf: error: a submap would grow beyond "
                                         "mapping.max_map_cells (10000 cells)"),
            std::string::npos)
      << diagnostics.to_string();
}

TEST(MapRecording, ALogWithoutAClockSaysSo) {
  Dataset d = room_drive(12);
  MappingReport report;
  DiagnosticList diagnostics;
  ASSERT_TRUE(map_recording(d, MappingOptions{}, diagnostics, &report));
  EXPECT_TRUE(report.usable_clock);
  // All 0 (orebro's), wrapping negative, and going back and forth: mapped all the same.
  for (int kind = 0; kind < 3; ++kind) {
    for (std::size_t i = 0; i < d.laser.size(); ++i)
      d.laser[i].timestamp = kind == 0   ? 0.0
                             : kind == 1 ? (i < 6 ? 2147483.0 + i : -2147483.0 + i)
                                         : (i % 2 ? 5.0 : 1.0) + 0.01 * i;
    DiagnosticList warnings;
    ASSERT_TRUE(map_recording(d, MappingOptions{}, warnings, &report)) << kind;
    EXPECT_FALSE(report.usable_clock) << kind;
    // A warning each, and every scan mapped in the order recorded.
    EXPECT_NE(warnings.to_string().find("the scans' timestamps are no clock"), std::string::npos)
        << kind << warnings.to_string();
    EXPECT_GT(report.slam.scans, 1u) << kind;
  }
}

}  // namespace
}  // namespace storey::slam
