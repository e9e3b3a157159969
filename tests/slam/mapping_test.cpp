// The steps of the multi-level SLAM stage on small made-up inputs: transitions from the IMU's
// pitch, the levels' heights from the transitions (1D SLAM on z), the back ends by name. The
// whole stage on a simulated run is in tests/pipeline/.
#include "storey/slam/mapping.hpp"

#include <gtest/gtest.h>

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

}  // namespace
}  // namespace storey::slam
