#include "storey/core/odometry_noise.hpp"

#include <cmath>

#include "storey/core/angles.hpp"

namespace storey {
namespace {}  // namespace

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
  Pose2 odometry;  // starts at 0, 0, 0 as a robot's does
  bool first = true;
  Pose2 previous_truth;
  for (LaserScan& scan : log->laser) {
    if (!scan.has_pose) continue;
    const Pose2 truth = scan.odometry;
    if (!first) {
      const double distance = std::hypot(truth.x - previous_truth.x, truth.y - previous_truth.y);
      const double turn = wrap_angle(truth.theta - previous_truth.theta);
      const double direction =
          distance > 0.0
              ? wrap_angle(std::atan2(truth.y - previous_truth.y, truth.x - previous_truth.x) -
                           previous_truth.theta)
              : 0.0;
      const double n_translation = normal(rng);
      const double n_rotation = normal(rng);
      odometry =
          advance_odometry(odometry, distance, direction, turn, noise, n_translation, n_rotation);
    }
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

}  // namespace storey
