#include "storey/core/odometry_noise.hpp"

#include <cmath>
#include <functional>
#include <random>

#include "storey/core/angles.hpp"

namespace storey {
namespace {

// Drives the odometry of every scan with a pose through `advance(odometry, previous truth,
// truth)`, from 0, 0, 0 as a robot's starts; each laser pose keeps its offset from its robot
// pose, and ODOM messages are dropped.
void replace_odometry(
    Dataset* log, const std::function<Pose2(const Pose2&, const Pose2&, const Pose2&)>& advance) {
  Pose2 odometry;
  bool first = true;
  Pose2 previous_truth;
  for (LaserScan& scan : log->laser) {
    if (!scan.has_pose) continue;
    const Pose2 truth = scan.odometry;
    if (!first) odometry = advance(odometry, previous_truth, truth);
    // The laser's pose in the robot frame, carried over to the new odometry pose.
    const double c = std::cos(truth.theta), s = std::sin(truth.theta);
    const double lx = c * (scan.laser.x - truth.x) + s * (scan.laser.y - truth.y);
    const double ly = -s * (scan.laser.x - truth.x) + c * (scan.laser.y - truth.y);
    const double lt = wrap_angle(scan.laser.theta - truth.theta);
    const double oc = std::cos(odometry.theta), os = std::sin(odometry.theta);
    scan.odometry = odometry;
    scan.laser = {odometry.x + oc * lx - os * ly, odometry.y + os * lx + oc * ly,
                  wrap_angle(odometry.theta + lt)};
    previous_truth = truth;
    first = false;
  }
  log->odometry.clear();
}

}  // namespace

Pose2 advance_odometry(const Pose2& odometry, double distance, double direction, double turn,
                       const OdometryNoise& noise, double n_translation, double n_rotation) {
  const double d =
      noise.scale * distance + noise.translation_sigma * std::sqrt(distance) * n_translation;
  const double a = turn + noise.rotation_sigma * std::sqrt(std::abs(turn)) * n_rotation +
                   noise.drift_per_metre * distance;
  const double mid = odometry.theta + direction + (a - turn) / 2.0;
  return {odometry.x + d * std::cos(mid), odometry.y + d * std::sin(mid),
          wrap_angle(odometry.theta + a)};
}

void add_odometry_noise(Dataset* log, const OdometryNoise& noise, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> normal(0.0, 1.0);
  replace_odometry(log, [&](const Pose2& odometry, const Pose2& previous, const Pose2& truth) {
    const double distance = std::hypot(truth.x - previous.x, truth.y - previous.y);
    const double turn = wrap_angle(truth.theta - previous.theta);
    const double direction =
        distance > 0.0
            ? wrap_angle(std::atan2(truth.y - previous.y, truth.x - previous.x) - previous.theta)
            : 0.0;
    const double n_translation = normal(rng);
    const double n_rotation = normal(rng);
    return advance_odometry(odometry, distance, direction, turn, noise, n_translation, n_rotation);
  });
}

StepOdometryNoise moderate_step_noise() {
  return {};
}

StepOdometryNoise harsh_step_noise() {
  StepOdometryNoise noise;
  noise.rotation_per_metre = 2.0 / kDegreesPerRadian;
  return noise;
}

void add_step_odometry_noise(Dataset* log, const StepOdometryNoise& noise, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> normal(0.0, 1.0);
  replace_odometry(log, [&](const Pose2& odometry, const Pose2& previous, const Pose2& truth) {
    // The true step in the previous pose's frame.
    const double c = std::cos(previous.theta), s = std::sin(previous.theta);
    const double wx = truth.x - previous.x, wy = truth.y - previous.y;
    const double dx = c * wx + s * wy, dy = -s * wx + c * wy;
    const double da = wrap_angle(truth.theta - previous.theta);
    const double d = std::hypot(dx, dy);
    const double nx = normal(rng), ny = normal(rng), na = normal(rng);
    const double sx = dx + noise.translation_per_metre * d * nx;
    const double sy = dy + noise.translation_per_metre * d * ny;
    const double sa =
        da + (noise.rotation_per_radian * std::abs(da) + noise.rotation_per_metre * d) * na;
    const double oc = std::cos(odometry.theta), os = std::sin(odometry.theta);
    return Pose2{odometry.x + oc * sx - os * sy, odometry.y + os * sx + oc * sy,
                 wrap_angle(odometry.theta + sa)};
  });
}

}  // namespace storey
