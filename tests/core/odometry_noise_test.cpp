// The odometry error model shared by the simulator and the SLAM benches.
#include "storey/core/odometry_noise.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "storey/core/angles.hpp"

namespace storey {
namespace {

// A log of scans along a square of side 5 m, one every 0.25 m, turning on the spot at corners.
Dataset square_drive() {
  Dataset log;
  Pose2 p;
  double t = 0.0;
  for (int side = 0; side < 4; ++side) {
    for (int step = 0; step < 20; ++step) {
      LaserScan s;
      s.timestamp = t += 1.0;
      s.odometry = p;
      // The laser 0.2 m ahead of the robot.
      s.laser = {p.x + 0.2 * std::cos(p.theta), p.y + 0.2 * std::sin(p.theta), p.theta};
      log.laser.push_back(s);
      p.x += 0.25 * std::cos(p.theta);
      p.y += 0.25 * std::sin(p.theta);
    }
    p.theta = std::remainder(p.theta + kPi / 2, 2 * kPi);
  }
  log.odometry.resize(3);
  return log;
}

TEST(OdometryNoise, WithoutNoiseOdometryIsTheTruth) {
  Dataset log = square_drive();
  const Dataset truth = log;
  add_odometry_noise(&log, {0.0, 0.0, 0.0, 1.0}, 1);
  ASSERT_EQ(log.laser.size(), truth.laser.size());
  for (std::size_t i = 0; i < log.laser.size(); ++i) {
    EXPECT_NEAR(log.laser[i].odometry.x, truth.laser[i].odometry.x, 1e-9) << i;
    EXPECT_NEAR(log.laser[i].odometry.y, truth.laser[i].odometry.y, 1e-9) << i;
    EXPECT_NEAR(log.laser[i].laser.x, truth.laser[i].laser.x, 1e-9) << i;
    EXPECT_NEAR(log.laser[i].laser.theta, truth.laser[i].laser.theta, 1e-9) << i;
  }
  EXPECT_TRUE(log.odometry.empty());  // the scans carry it
}

TEST(OdometryNoise, ScaleAndDriftShowAndTheSeedRepeats) {
  // Scale alone: every distance reads 1 % long, along the true directions.
  Dataset scaled = square_drive();
  add_odometry_noise(&scaled, {0.0, 0.0, 0.0, 1.01}, 1);
  EXPECT_NEAR(scaled.laser[19].odometry.x, 1.01 * 19 * 0.25, 1e-9);
  // Drift alone: the heading turns 0.01 rad per metre driven.
  Dataset drifted = square_drive();
  add_odometry_noise(&drifted, {0.0, 0.0, 0.01, 1.0}, 1);
  EXPECT_NEAR(drifted.laser[19].odometry.theta, 0.01 * 19 * 0.25, 1e-9);
  // The laser keeps its mounting offset from the robot.
  const LaserScan& s = drifted.laser[19];
  EXPECT_NEAR(std::hypot(s.laser.x - s.odometry.x, s.laser.y - s.odometry.y), 0.2, 1e-9);
  // Noise: the same seed gives the same poses, another seed others.
  Dataset a = square_drive(), b = square_drive(), c = square_drive();
  add_odometry_noise(&a, {}, 7);
  add_odometry_noise(&b, {}, 7);
  add_odometry_noise(&c, {}, 8);
  EXPECT_EQ(a.laser.back().odometry.x, b.laser.back().odometry.x);
  EXPECT_NE(a.laser.back().odometry.x, c.laser.back().odometry.x);
}

TEST(StepOdometryNoise, WithoutNoiseOdometryIsTheTruth) {
  Dataset log = square_drive();
  const Dataset truth = log;
  add_step_odometry_noise(&log, {0.0, 0.0, 0.0}, 1);
  for (std::size_t i = 0; i < log.laser.size(); ++i) {
    EXPECT_NEAR(log.laser[i].odometry.x, truth.laser[i].odometry.x, 1e-9) << i;
    EXPECT_NEAR(log.laser[i].odometry.y, truth.laser[i].odometry.y, 1e-9) << i;
    EXPECT_NEAR(log.laser[i].odometry.theta, truth.laser[i].odometry.theta, 1e-9) << i;
  }
}

TEST(StepOdometryNoise, ErrorsHaveTheirSigmasPerStepAndTheSeedRepeats) {
  // Straight steps of 0.25 m: the heading's error per step is rotation_per_metre x 0.25 m, the
  // translation's translation_per_metre x 0.25 m each way; measured over many seeds at the
  // first step (no turn there).
  const StepOdometryNoise noise{0.04, 0.05, 0.02};
  double sum_x = 0, sum_xx = 0, sum_yy = 0, sum_aa = 0;
  const int runs = 2000;
  for (int seed = 1; seed <= runs; ++seed) {
    Dataset log = square_drive();
    add_step_odometry_noise(&log, noise, static_cast<std::uint64_t>(seed));
    const Pose2& p = log.laser[1].odometry;
    sum_x += p.x - 0.25;
    sum_xx += (p.x - 0.25) * (p.x - 0.25);
    sum_yy += p.y * p.y;
    sum_aa += p.theta * p.theta;
  }
  EXPECT_NEAR(sum_x / runs, 0.0, 0.001);  // unbiased
  EXPECT_NEAR(std::sqrt(sum_xx / runs), 0.04 * 0.25, 0.001);
  EXPECT_NEAR(std::sqrt(sum_yy / runs), 0.04 * 0.25, 0.001);
  EXPECT_NEAR(std::sqrt(sum_aa / runs), 0.02 * 0.25, 0.0005);
  // A turn on the spot of pi/2 (scans 19 to 20 turn at the corner, then move 0.25 m):
  // rotation_per_radian of it, plus the step's distance.
  Dataset a = square_drive(), b = square_drive();
  add_step_odometry_noise(&a, harsh_step_noise(), 7);
  add_step_odometry_noise(&b, harsh_step_noise(), 7);
  for (std::size_t i = 0; i < a.laser.size(); ++i) {
    EXPECT_EQ(a.laser[i].odometry.x, b.laser[i].odometry.x) << i;
    EXPECT_EQ(a.laser[i].laser.theta, b.laser[i].laser.theta) << i;
  }
  EXPECT_DOUBLE_EQ(harsh_step_noise().rotation_per_metre, 2.0 / kDegreesPerRadian);
  EXPECT_DOUBLE_EQ(moderate_step_noise().rotation_per_metre, 0.5 / kDegreesPerRadian);
  EXPECT_DOUBLE_EQ(moderate_step_noise().translation_per_metre, 0.05);
}

}  // namespace
}  // namespace storey
