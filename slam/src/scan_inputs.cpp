// A log's scans as the SLAM back ends take them (each with its odometry pose and the laser's
// mount), and a whole log mapped by the grid SLAM (run_slam_2d).
#include <fmt/format.h>

#include <cmath>

#include "storey/slam/slam_2d.hpp"

namespace storey::slam {
namespace {

bool finite(const Rigid2& r) {
  return std::isfinite(r.x()) && std::isfinite(r.y()) && std::isfinite(r.theta());
}

}  // namespace

std::vector<ScanInput> scan_inputs(const Dataset& log) {
  std::vector<ScanInput> out;
  out.reserve(log.laser.size());
  std::size_t o = 0;
  for (const LaserScan& scan : log.laser) {
    ScanInput in;
    in.scan = &scan;
    if (scan.has_pose) {
      in.odometry = Rigid2::from_pose(scan.odometry);
      in.laser_in_robot = in.odometry.inverse() * Rigid2::from_pose(scan.laser);
    } else if (!log.odometry.empty()) {
      // The ODOM reading nearest in time (logs carry them at a higher rate than scans).
      while (o + 1 < log.odometry.size() &&
             std::abs(log.odometry[o + 1].timestamp - scan.timestamp) <=
                 std::abs(log.odometry[o].timestamp - scan.timestamp))
        ++o;
      in.odometry = Rigid2::from_pose(log.odometry[o].pose);
      const Pose3& l = log.calibration.laser_to_robot;
      in.laser_in_robot = Rigid2(l.x, l.y, l.yaw);
    }
    out.push_back(in);
  }
  return out;
}

std::size_t believe_odometry(
    std::vector<ScanInput>* inputs, const ScanFilterOptions& filter,
    const std::function<void(const ScanInput&, const std::string&)>& fault) {
  std::vector<ScanInput>& in = *inputs;
  std::vector<Rigid2> steps(in.size());
  std::size_t faults = 0;
  const auto tell = [&](const ScanInput& input, const std::string& what) {
    ++faults;
    if (fault) fault(input, what);
  };
  Rigid2 mount;  // the last believed mount
  for (std::size_t i = 0; i < in.size(); ++i) {
    const Rigid2& m = in[i].laser_in_robot;
    if (!finite(m) || m.translation().norm() > filter.max_odometry_step) {
      tell(in[i], fmt::format("the laser is {:.6g} m from the robot, more than "
                              "filter.max_odometry_step ({} m); the mount of the scan before is "
                              "used",
                              m.translation().norm(), filter.max_odometry_step));
      in[i].laser_in_robot = mount;
    }
    mount = in[i].laser_in_robot;
    if (i == 0) continue;
    const Rigid2 step = in[i - 1].odometry.inverse() * in[i].odometry;
    const double distance = step.translation().norm();
    if (!finite(in[i].odometry) || !finite(step) || distance > filter.max_odometry_step ||
        std::abs(step.theta()) > filter.max_odometry_turn) {
      tell(in[i],
           fmt::format("odometry moves {:.6g} m and turns {:.6g} deg from the scan before, more "
                       "than filter.max_odometry_step ({} m) or max_odometry_turn_deg ({} deg); "
                       "taken as no motion",
                       distance, std::abs(step.theta()) * 180.0 / 3.14159265358979323846,
                       filter.max_odometry_step,
                       filter.max_odometry_turn * 180.0 / 3.14159265358979323846));
      steps[i] = Rigid2();
    } else {
      steps[i] = step;
    }
  }
  if (faults == 0) return 0;
  // The chain from the identity: a fault's far-off pose would otherwise be its origin (and
  // poses far from the origin keep no centimetres).
  Rigid2 pose;
  for (std::size_t i = 0; i < in.size(); ++i) {
    if (i > 0) pose = pose * steps[i];
    in[i].odometry = pose;
  }
  return faults;
}

TimedTrajectory run_slam_2d(const Dataset& log, const Slam2dOptions& options,
                            SlamStatistics* statistics, OccupancyGrid* map, double map_resolution,
                            const std::function<void(std::size_t)>& progress) {
  Slam2d slam(options);
  TimedTrajectory out;
  std::size_t done = 0;
  std::vector<ScanInput> inputs = scan_inputs(log);
  believe_odometry(&inputs, options.filter);
  for (const ScanInput& in : inputs) {
    slam.add_scan(*in.scan, in.odometry, in.laser_in_robot);
    out.timestamps.push_back(in.scan->timestamp);
    if (progress) progress(++done);
  }
  slam.finish();
  out.poses = slam.trajectory();
  if (statistics) *statistics = slam.statistics();
  if (map) *map = slam.occupancy_grid(map_resolution);
  return out;
}

}  // namespace storey::slam
