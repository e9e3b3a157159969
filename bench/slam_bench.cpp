// 2D SLAM on real logs: the relation errors of Kuemmerle et al. 2009 on the Intel log, seconds
// of data mapped per wall second, peak memory. Prints figures; never fails on time.
#include <fmt/format.h>
#include <sys/resource.h>

#include <chrono>
#include <filesystem>

#include "intel_log.hpp"
#include "storey/core/angles.hpp"
#include "storey/core/dataset.hpp"
#include "storey/core/file_io.hpp"
#include "storey/slam/evaluation.hpp"
#include "storey/slam/options.hpp"
#include "storey/slam/slam_2d.hpp"

namespace fs = std::filesystem;
using namespace storey;

// slam_bench [SETTINGS.yaml [TRAJECTORY_OUT]]: the settings of storey map --config, defaults
// without.
int main(int argc, char** argv) {
  int status = 0;
  std::optional<bench::IntelLog> intel = bench::read_intel_log("slam_bench", &status);
  if (!intel) return status;
  const Dataset& log = intel->log;
  const std::vector<slam::Relation>& relations = intel->relations;
  DiagnosticList d;
  const double duration = log.laser.back().timestamp - log.laser.front().timestamp;
  const auto start = std::chrono::steady_clock::now();
  slam::SlamStatistics stats;
  slam::Slam2dOptions options;
  if (argc > 1 && !slam::read_slam_options(argv[1], &options, d)) {
    fmt::print(stderr, "{}", d.to_string());
    return 2;
  }
  const slam::TimedTrajectory t = slam::run_slam_2d(log, options, &stats, nullptr, 0.05);
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  std::vector<TimedPose> trajectory;
  for (std::size_t i = 0; i < t.poses.size(); ++i)
    trajectory.push_back({t.timestamps[i], t.poses[i].to_pose()});
  if (argc > 2) {
    std::string why;
    if (!write_file_atomically(argv[2], format_trajectory_2d(trajectory), &why))
      fmt::print(stderr, "{}\n", why);
  }
  const slam::RelationErrors e = slam::relation_errors(trajectory, relations);
  const slam::RelationErrors odo = slam::relation_errors(slam::odometry_trajectory(log), relations);
  rusage usage{};
  getrusage(RUSAGE_SELF, &usage);
  fmt::print("intel-raw.clf: {} scans, {:.0f} s of data, {} relations evaluated of {}\n",
             log.laser.size(), duration, e.evaluated, e.total);
  fmt::print("{:<14} {:>10} {:>10} {:>10} {:>10} {:>9} {:>10} {:>8}\n", "", "mean m", "std m",
             "median m", "rot deg", "wall s", "x realtime", "peak MB");
  fmt::print("{:<14} {:>10.4f} {:>10.4f} {:>10.4f} {:>10.3f} {:>9} {:>10} {:>8}\n", "odometry",
             odo.translation_mean, odo.translation_std, odo.translation_median,
             odo.rotation_mean * kDegreesPerRadian, "-", "-", "-");
  fmt::print("{:<14} {:>10.4f} {:>10.4f} {:>10.4f} {:>10.3f} {:>9.2f} {:>10.0f} {:>8.1f}\n",
             "storey slam", e.translation_mean, e.translation_std, e.translation_median,
             e.rotation_mean * kDegreesPerRadian, seconds, duration / seconds,
             static_cast<double>(usage.ru_maxrss) / 1024.0);
  fmt::print("{:<14} {:>10.4f} {:>10} {:>10.4f} {:>10.3f} {:>9} {:>10} {:>8}\n", "GMapping (30)",
             0.058, "-", 0.030, 1.2, "69", "38", "304");
  fmt::print(
      "{} submaps, {} loop searches ({} by branch and bound, {} ambiguous), {} loop closures ({} "
      "sliding along their scan, {} dropped as outliers), {} optimisations\n",
      stats.submaps, stats.loop_searches, stats.loop_full_searches, stats.ambiguous_loop_closures,
      stats.loop_closures, stats.sliding_loop_closures, stats.rejected_loop_closures,
      stats.optimizations);
  fmt::print(
      "motion model calibrated to {:.3f} (translation) and {:.3f} (rotation) of its sigmas\n",
      stats.translation_sigma_scale, stats.rotation_sigma_scale);
  fmt::print(
      "seconds: {:.2f} in add_scan, {:.2f} searching loop closures, {:.2f} optimising (these two "
      "in add_scan and in finish)\n",
      stats.scan_seconds, stats.loop_seconds, stats.optimization_seconds);
  return 0;
}
