// 2D SLAM on logs whose poses are right (ACES and Freiburg 079, SLAM-corrected) after adding
// the simulator's odometry error model to them (storey/core/odometry_noise.hpp): the
// trajectory's ATE against the original poses, beside odometry's, and seconds of data mapped
// per wall second. Prints figures; never fails on time.
#include <fmt/format.h>

#include <chrono>
#include <filesystem>

#include "storey/core/dataset.hpp"
#include "storey/core/odometry_noise.hpp"
#include "storey/slam/evaluation.hpp"
#include "storey/slam/options.hpp"
#include "storey/slam/slam_2d.hpp"

namespace fs = std::filesystem;
using namespace storey;

namespace {

std::vector<Eigen::Vector2d> robot_positions(const Dataset& log) {
  std::vector<Eigen::Vector2d> out;
  for (const LaserScan& s : log.laser) out.emplace_back(s.odometry.x, s.odometry.y);
  return out;
}

}  // namespace

// slam_noise_bench [SETTINGS.yaml [NAME]]: the settings of storey map --config (defaults
// without), only the logs whose name holds NAME.
int main(int argc, char** argv) {
  const fs::path data = fs::path(STOREY_SOURCE_DIR) / ".." / "shared" / "data" / "carmen";
  slam::Slam2dOptions options;
  DiagnosticList d;
  if (argc > 1 && !slam::read_slam_options(argv[1], &options, d)) {
    fmt::print(stderr, "{}", d.to_string());
    return 2;
  }
  const OdometryNoise noise;  // the simulator's defaults
  fmt::print("odometry noise: {} m/sqrt(m), {} rad/sqrt(rad), drift {} rad/m, scale {}, seed 1\n",
             noise.translation_sigma, noise.rotation_sigma, noise.drift_per_metre, noise.scale);
  fmt::print("{:<28} {:>7} {:>9} {:>12} {:>12} {:>10} {:>9} {:>10}\n", "log", "scans", "data s",
             "odom ATE m", "slam ATE m", "max m", "wall s", "x realtime");
  for (const char* name : {"aces-corrected.log.gz", "freiburg-079-corrected.log.gz"}) {
    if (argc > 2 && std::string(name).find(argv[2]) == std::string::npos) continue;
    const fs::path path = data / name;
    if (!fs::exists(path)) {
      fmt::print("{}: absent; not measured\n", path.string());
      continue;
    }
    Dataset log;
    DiagnosticList diagnostics;
    if (!read_carmen_log(path, &log, diagnostics)) {
      fmt::print(stderr, "{}", diagnostics.to_string());
      return 1;
    }
    const std::vector<Eigen::Vector2d> truth = robot_positions(log);
    add_odometry_noise(&log, noise, 1);
    const slam::PlanarAte odometry = slam::planar_ate(robot_positions(log), truth);
    const auto start = std::chrono::steady_clock::now();
    slam::SlamStatistics stats;
    const slam::TimedTrajectory t = slam::run_slam_2d(log, options, &stats, nullptr, 0.05);
    const double seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    std::vector<Eigen::Vector2d> estimate;
    for (const slam::Rigid2& p : t.poses) estimate.push_back(p.translation());
    const slam::PlanarAte ate = slam::planar_ate(estimate, truth);
    const double duration = log.laser.back().timestamp - log.laser.front().timestamp;
    fmt::print("{:<28} {:>7} {:>9.0f} {:>12.4f} {:>12.4f} {:>10.4f} {:>9.2f} {:>10.0f}\n", name,
               log.laser.size(), duration, odometry.rmse, ate.rmse, ate.max, seconds,
               duration / seconds);
    fmt::print(
        "  {} submaps, {} loop searches ({} by branch and bound, {} ambiguous), {} loop closures\n",
        stats.submaps, stats.loop_searches, stats.loop_full_searches, stats.ambiguous_loop_closures,
        stats.loop_closures);
  }
  return 0;
}
