#include "storey/slam/slam_2d.hpp"

#include <gtest/gtest.h>

#include <random>

#include "slam_test_util.hpp"

namespace storey::slam {
namespace {

// A drive around the test room: forward steps and turns on the spot, as the Intel log has.
std::vector<Rigid2> room_drive() {
  std::vector<Rigid2> poses;
  Rigid2 p(0.0, 0.0, 0.0);
  const auto go = [&](int steps, double step, double turn) {
    for (int i = 0; i < steps; ++i) {
      p = p * Rigid2(step, 0.0, turn);
      poses.push_back(p);
    }
  };
  go(1, 0.0, 0.0);
  go(14, 0.5, 0.0);  // east along y = 0 to x = 7
  go(3, 0.0, 0.52);  // turn left on the spot
  go(3, 0.5, 0.0);
  go(3, 0.0, 0.52);  // facing west
  go(12, 0.5, 0.0);
  go(3, 0.0, 0.52);  // facing south
  go(2, 0.5, 0.0);
  go(3, 0.0, 0.52);  // east again: a loop
  go(6, 0.5, 0.0);
  return poses;
}

struct Drive {
  std::vector<LaserScan> scans;
  std::vector<Rigid2> truth, odometry;
};

// East along y = 0 and back, `passes` times (turning on the spot at each end): a corridor
// driven again and again.
std::vector<Rigid2> back_and_forth(int passes) {
  std::vector<Rigid2> poses;
  Rigid2 p(0.0, 0.0, 0.0);
  poses.push_back(p);
  for (int k = 0; k < passes; ++k) {
    for (int i = 0; i < 12; ++i) poses.push_back(p = p * Rigid2(0.5, 0.0, 0.0));
    for (int i = 0; i < 6; ++i)
      poses.push_back(p = p * Rigid2(0.0, 0.0, 3.14159265358979323846 / 6));
  }
  return poses;
}

Drive simulate(double translation_noise, double rotation_noise, double fov, unsigned seed,
               const std::vector<Rigid2>& truth = room_drive(),
               const std::vector<test::Segment>& world = test::test_room(),
               double max_range = 20.0) {
  Drive d;
  d.truth = truth;
  std::mt19937 rng(seed);
  std::normal_distribution<double> n(0.0, 1.0);
  Rigid2 odo = d.truth.front();
  for (std::size_t i = 0; i < d.truth.size(); ++i) {
    if (i > 0) {
      const Rigid2 step = d.truth[i - 1].inverse() * d.truth[i];
      const double len = step.translation().norm();
      odo = odo * Rigid2(step.x() * (1.0 + translation_noise * n(rng)),
                         step.y() + translation_noise * len * n(rng),
                         step.theta() + rotation_noise * (std::abs(step.theta()) + len) * n(rng));
    }
    d.odometry.push_back(odo);
    const int beams = static_cast<int>(std::lround(fov / (3.14159265358979323846 / 180.0)));
    LaserScan s = test::scan_at(world, d.truth[i], max_range, 360);
    // Keep the front `fov` of the 360-degree scan.
    LaserScan front;
    front.max_range = s.max_range;
    front.angular_resolution = s.angular_resolution;
    front.start_angle = -0.5 * fov;
    for (int b = 0; b < beams; ++b)
      front.ranges.push_back(s.ranges[static_cast<std::size_t>((180 - beams / 2 + b + 360) % 360)]);
    front.timestamp = static_cast<double>(i);
    d.scans.push_back(front);
  }
  return d;
}

double worst_relative_error(const std::vector<Rigid2>& estimate, const std::vector<Rigid2>& truth) {
  double worst = 0.0;
  for (std::size_t i = 1; i < truth.size(); ++i) {
    const Rigid2 e =
        (truth[i - 1].inverse() * truth[i]).inverse() * (estimate[i - 1].inverse() * estimate[i]);
    worst = std::max(worst, e.translation().norm());
  }
  return worst;
}

double worst_absolute_error(const std::vector<Rigid2>& estimate, const std::vector<Rigid2>& truth) {
  double worst = 0.0;
  for (std::size_t i = 0; i < truth.size(); ++i)
    worst = std::max(worst, (estimate[i].translation() - truth[i].translation()).norm());
  return worst;
}

TEST(Slam2d, FollowsADriveWithNoisyOdometry) {
  const Drive d = simulate(0.1, 0.1, 3.14159265358979323846, 7);
  Slam2dOptions o;
  Slam2d slam(o);
  for (std::size_t i = 0; i < d.scans.size(); ++i)
    slam.add_scan(d.scans[i], d.odometry[i], Rigid2());
  slam.finish();
  const std::vector<Rigid2> t = slam.trajectory();
  ASSERT_EQ(t.size(), d.truth.size());
  EXPECT_LT(worst_relative_error(t, d.truth), 0.02);
  EXPECT_LT(worst_absolute_error(t, d.truth), 0.05);
  EXPECT_GT(worst_absolute_error(d.odometry, d.truth), 0.3);  // odometry alone is far off
}

// The calibration of the motion model measures odometry against the laser: ten times the
// odometry error gives several times the scale, good odometry gets sigmas well below the
// configured ones (0.12 m for a 0.5 m step), and the map stays as good.
TEST(Slam2d, CalibratesItsMotionModelToTheOdometry) {
  std::vector<double> scales, rotation_scales;
  for (double noise : {0.01, 0.1}) {
    const Drive d = simulate(noise, noise, 3.14159265358979323846, 7);
    Slam2dOptions o;
    o.local.calibration_min_scans = 10;
    o.local.calibration_max_scale = 4.0;
    Slam2d slam(o);
    for (std::size_t i = 0; i < d.scans.size(); ++i)
      slam.add_scan(d.scans[i], d.odometry[i], Rigid2());
    slam.finish();
    EXPECT_LT(worst_absolute_error(slam.trajectory(), d.truth), 0.05) << noise;
    scales.push_back(slam.statistics().translation_sigma_scale);
    rotation_scales.push_back(slam.statistics().rotation_sigma_scale);
  }
  EXPECT_LT(scales[0], 0.25);
  EXPECT_GT(scales[1], 2.0 * scales[0]);
  // 10 % of (turn + distance) is 0.05 rad a step, more than the configured 0.03 rad.
  EXPECT_LT(rotation_scales[0], 0.5);
  EXPECT_GT(rotation_scales[1], 1.0);
  // Switched off, the sigmas are the configured ones.
  const Drive d = simulate(0.01, 0.01, 3.14159265358979323846, 7);
  Slam2dOptions o;
  o.local.calibration_window = 0;
  Slam2d slam(o);
  for (std::size_t i = 0; i < d.scans.size(); ++i)
    slam.add_scan(d.scans[i], d.odometry[i], Rigid2());
  EXPECT_EQ(slam.statistics().translation_sigma_scale, 1.0);
}

// The loop closure budgets bound the work per scan: at most max_closures_per_scan closures and
// max_failed_searches_per_scan failed searches a scan; a closure that corrects the graph more
// than max_correction waits, with agreement_scans, for another that agrees with it.
TEST(Slam2d, LoopClosureBudgetsAndAgreementBoundWhatIsBelieved) {
  const Drive d = simulate(0.05, 0.05, 3.14159265358979323846, 7, back_and_forth(8));
  const auto run = [&](const Slam2dOptions& o) {
    Slam2d slam(o);
    for (std::size_t i = 0; i < d.scans.size(); ++i)
      slam.add_scan(d.scans[i], d.odometry[i], Rigid2());
    slam.finish();
    EXPECT_LT(worst_absolute_error(slam.trajectory(), d.truth), 0.05);
    return slam.statistics();
  };
  Slam2dOptions unlimited;
  unlimited.loop.max_closures_per_scan = 0;
  unlimited.loop.max_failed_searches_per_scan = 0;
  const SlamStatistics all = run(unlimited);
  ASSERT_GT(all.loop_closures, 0u);
  Slam2dOptions one = unlimited;
  one.loop.max_closures_per_scan = 1;
  const SlamStatistics capped = run(one);
  EXPECT_GT(capped.loop_closures, 0u);
  EXPECT_LE(capped.loop_closures, capped.scans);
  EXPECT_LT(capped.loop_closures, all.loop_closures);
  // A score no match reaches: every search fails, and each scan is searched until it failed
  // once (every third scan is searched).
  Slam2dOptions failing = unlimited;
  failing.loop.search.min_score = 0.95;
  failing.loop.quick_accept_margin = 0.0;
  const SlamStatistics failed = run(failing);
  failing.loop.max_failed_searches_per_scan = 1;
  const SlamStatistics bounded = run(failing);
  EXPECT_EQ(failed.loop_closures, 0u);
  EXPECT_GT(failed.loop_searches, bounded.loop_searches);
  EXPECT_LE(bounded.loop_searches, bounded.scans / 3 + 1);
  // Every closure corrects the graph by more than 1 mm: each must find another that agrees.
  Slam2dOptions agreeing = unlimited;
  agreeing.loop.max_correction = 0.001;
  agreeing.loop.max_heading_correction = 1e-4;
  agreeing.loop.agreement_scans = 30;
  const SlamStatistics agreed = run(agreeing);
  EXPECT_GT(agreed.loop_closures, 0u);
  EXPECT_GT(agreed.unconfirmed_loop_closures, 0u);
  // With no tolerance at all nothing agrees: only closures that correct by under 1 mm remain.
  agreeing.loop.agreement_distance = 0.0;
  agreeing.loop.agreement_angle = 0.0;
  const SlamStatistics strict = run(agreeing);
  EXPECT_LT(strict.loop_closures, agreed.loop_closures / 4);
  EXPECT_GT(strict.unconfirmed_loop_closures, agreed.unconfirmed_loop_closures);
}

// A level's first scan, placed by set_next_pose (a level entered for the first time), starts its
// map: the entry's uncertainty says where the map lies in the building, not how far its scans are
// off it. So it opens no loop closure window: the same drive placed with a sigma of 2 m searches
// and closes its loops as the one placed with none. (The entry's 3 sigmas were each early
// scan's drift, every closure to the level's first submaps searched a window of up to 4 m, and
// a generated building's gallery storey closed loops 3 m off: ATE 0.62 m instead of 0.04.)
TEST(Slam2d, ALevelsFirstScanPlacedWithUncertaintyStartsItsMapWithNoDrift) {
  const Drive d = simulate(0.05, 0.05, 3.14159265358979323846, 7, back_and_forth(8));
  const auto run = [&](double sigma) {
    Slam2dOptions o;
    o.loop.quick_accept_margin = -1.0;  // every closure by branch and bound, in its window
    Slam2d slam(o);
    slam.set_next_pose(d.truth.front(), sigma, sigma / 4.0);
    for (std::size_t i = 0; i < d.scans.size(); ++i)
      slam.add_scan(d.scans[i], d.odometry[i], Rigid2());
    slam.finish();
    EXPECT_LT(worst_absolute_error(slam.trajectory(), d.truth), 0.05) << sigma;
    return std::pair{slam.statistics(), slam.trajectory()};
  };
  const auto [sure, sure_path] = run(1e-3);
  const auto [unsure, unsure_path] = run(2.0);
  ASSERT_GT(sure.loop_closures, 0u);
  EXPECT_EQ(unsure.loop_searches, sure.loop_searches);
  EXPECT_EQ(unsure.loop_full_searches, sure.loop_full_searches);
  EXPECT_EQ(unsure.loop_closures, sure.loop_closures);
  EXPECT_GT(sure.widest_loop_window, 0.0);
  EXPECT_EQ(unsure.widest_loop_window, sure.widest_loop_window);
  EXPECT_LT(worst_absolute_error(unsure_path, sure_path), 0.01);
}

// A corridor 2 m wide and 26 m long, its ends and a niche near the west end further than the
// laser's 6 m from its middle: there a scan sees two walls and fixes nothing along them.
std::vector<test::Segment> long_corridor() {
  std::vector<test::Segment> s{{{-1, -1}, {25, -1}}, {{25, -1}, {25, 1}}, {{25, 1}, {3, 1}},
                               {{3, 1}, {3, 2}},     {{3, 2}, {1, 2}},    {{1, 2}, {1, 1}},
                               {{1, 1}, {-1, 1}},    {{-1, 1}, {-1, -1}}};
  for (test::Segment& g : s) {
    g.a.array() += 0.025;
    g.b.array() += 0.025;
  }
  return s;
}

// Along the corridor and back, `passes` times, turning on the spot at each end.
std::vector<Rigid2> corridor_drive(int passes) {
  std::vector<Rigid2> poses;
  Rigid2 p(0.0, 0.0, 0.0);
  poses.push_back(p);
  for (int k = 0; k < 2 * passes; ++k) {
    for (int i = 0; i < 46; ++i) poses.push_back(p = p * Rigid2(0.5, 0.0, 0.0));
    for (int i = 0; i < 6; ++i)
      poses.push_back(p = p * Rigid2(0.0, 0.0, 3.14159265358979323846 / 6));
  }
  return poses;
}

// A loop closure in the corridor's middle matches its scan about as well a few cells along the
// walls, and is made where the graph had the scan, odometry's drift included. Held at the loop
// sigma along the corridor, such closures outweigh the closures at the ends, which see where
// the corridor ends; held along it only as far as their match fixes it (the spread of the
// score), they give way. Three drives with odometry of 2 % a step: the worst error 0.13 to 0.21
// m with every closure held at the loop sigma, 0.08 to 0.12 m so. (The test site's survey with
// the defaults: corridor ATE 17.7 cm to 2.5 cm.)
TEST(Slam2d, ALoopClosureThatSlidesAlongACorridorHoldsItOnlyAsFarAsItsMatchFixesIt) {
  for (const unsigned seed : {3u, 7u, 11u}) {
    const Drive d =
        simulate(0.02, 0.02, 3.14159265358979323846, seed, corridor_drive(3), long_corridor(), 6.0);
    const auto run = [&](double spread_limit) {
      Slam2dOptions o;
      o.graph.loop_spread_limit = spread_limit;
      Slam2d slam(o);
      for (std::size_t i = 0; i < d.scans.size(); ++i)
        slam.add_scan(d.scans[i], d.odometry[i], Rigid2());
      slam.finish();
      return std::pair{slam.statistics(), slam.trajectory()};
    };
    const auto [held, held_path] = run(0.0);
    const auto [sliding, sliding_path] = run(4.0);
    EXPECT_EQ(held.sliding_loop_closures, 0u);
    EXPECT_GT(sliding.sliding_loop_closures, 0u) << seed;
    EXPECT_LT(sliding.sliding_loop_closures, sliding.loop_closures) << seed;
    const double before = worst_absolute_error(held_path, d.truth);
    const double after = worst_absolute_error(sliding_path, d.truth);
    EXPECT_LT(after, 0.15) << seed;
    EXPECT_LT(after, 0.75 * before) << seed << ": " << before;
  }
}

}  // namespace
}  // namespace storey::slam
