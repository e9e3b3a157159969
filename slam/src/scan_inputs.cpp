// A log's scans as the SLAM back ends take them (each with its odometry pose and the laser's
// mount), and a whole log mapped by the grid SLAM (run_slam_2d).
#include <cmath>

#include "storey/slam/slam_2d.hpp"

namespace storey::slam {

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

TimedTrajectory run_slam_2d(const Dataset& log, const Slam2dOptions& options,
                            SlamStatistics* statistics, OccupancyGrid* map, double map_resolution,
                            const std::function<void(std::size_t)>& progress) {
  Slam2d slam(options);
  TimedTrajectory out;
  std::size_t done = 0;
  for (const ScanInput& in : scan_inputs(log)) {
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
