// 2D SLAM on logs whose poses are right (ACES and Freiburg 079, SLAM-corrected) after adding
// the simulator's odometry error model to them (storey/core/odometry_noise.hpp): the
// trajectory's ATE against the original poses, beside odometry's, and seconds of data mapped
// per wall second. Prints figures; never fails on time.
#include <fmt/format.h>

#include <chrono>
#include <filesystem>

#include "storey/core/angles.hpp"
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

std::vector<Pose2> robot_poses(const Dataset& log) {
  std::vector<Pose2> out;
  for (const LaserScan& s : log.laser) out.push_back(s.odometry);
  return out;
}

}  // namespace

// slam_noise_bench [SETTINGS.yaml [NAME [SEEDS]]]: the settings of storey map --config
// (defaults without, or with ""), only the logs whose name holds NAME (all: ""), the noise drawn
// with seeds 1 .. SEEDS (1), a line each and their mean and worst.
int main(int argc, char** argv) {
  const fs::path data = fs::path(STOREY_SOURCE_DIR) / ".." / "shared" / "data" / "carmen";
  slam::Slam2dOptions options;
  DiagnosticList d;
  if (argc > 1 && argv[1][0] != '\0' && !slam::read_slam_options(argv[1], &options, d)) {
    fmt::print(stderr, "{}", d.to_string());
    return 2;
  }
  const int seeds = argc > 3 ? std::max(1, std::atoi(argv[3])) : 1;
  const OdometryNoise noise;  // the simulator's defaults
  fmt::print("odometry noise: {} m/sqrt(m), {} rad/sqrt(rad), drift {} rad/m, scale {}\n",
             noise.translation_sigma, noise.rotation_sigma, noise.drift_per_metre, noise.scale);
  fmt::print("{:<30} {:>5} {:>6} {:>8} {:>10} {:>10} {:>8} {:>8} {:>8} {:>7} {:>6} {:>6}\n", "log",
             "seed", "scans", "data s", "odom ATE", "slam ATE", "max m", "RPE 1m", "RPE deg",
             "wall s", "x real", "loops");
  for (const char* name : {"aces-corrected.log.gz", "freiburg-079-corrected.log.gz"}) {
    if (argc > 2 && std::string(name).find(argv[2]) == std::string::npos) continue;
    const fs::path path = data / name;
    if (!fs::exists(path)) {
      fmt::print("{}: absent; not measured\n", path.string());
      continue;
    }
    Dataset original;
    DiagnosticList diagnostics;
    if (!read_carmen_log(path, &original, diagnostics)) {
      fmt::print(stderr, "{}", diagnostics.to_string());
      return 1;
    }
    const std::vector<Eigen::Vector2d> truth = robot_positions(original);
    const std::vector<Pose2> true_poses = robot_poses(original);
    const double duration = original.laser.back().timestamp - original.laser.front().timestamp;
    double ate_sum = 0.0, ate_worst = 0.0, rpe_sum = 0.0, seconds_sum = 0.0;
    for (int seed = 1; seed <= seeds; ++seed) {
      Dataset log = original;
      add_odometry_noise(&log, noise, static_cast<std::uint64_t>(seed));
      const slam::PlanarAte odometry = slam::planar_ate(robot_positions(log), truth);
      const auto start = std::chrono::steady_clock::now();
      slam::SlamStatistics stats;
      const slam::TimedTrajectory t = slam::run_slam_2d(log, options, &stats, nullptr, 0.05);
      const double seconds =
          std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
      std::vector<Eigen::Vector2d> estimate;
      std::vector<Pose2> estimate_poses;
      for (const slam::Rigid2& p : t.poses) {
        estimate.push_back(p.translation());
        estimate_poses.push_back({p.x(), p.y(), p.theta()});
      }
      const slam::PlanarAte ate = slam::planar_ate(estimate, truth);
      const slam::PlanarRpe rpe = slam::planar_rpe(estimate_poses, true_poses, 1.0);
      fmt::print(
          "{:<30} {:>5} {:>6} {:>8.0f} {:>10.4f} {:>10.4f} {:>8.4f} {:>8.4f} {:>8.3f} {:>7.2f} "
          "{:>6.0f} {:>6}\n",
          name, seed, log.laser.size(), duration, odometry.rmse, ate.rmse, ate.max,
          rpe.translation_rmse, rpe.rotation_rmse * storey::kDegreesPerRadian, seconds,
          duration / seconds, stats.loop_closures);
      fmt::print(
          "  {} submaps, {} loop searches ({} by branch and bound, {} ambiguous); motion model "
          "calibrated to {:.3f} (translation) and {:.3f} (rotation) of its sigmas\n",
          stats.submaps, stats.loop_searches, stats.loop_full_searches,
          stats.ambiguous_loop_closures, stats.translation_sigma_scale, stats.rotation_sigma_scale);
      ate_sum += ate.rmse;
      ate_worst = std::max(ate_worst, ate.rmse);
      rpe_sum += rpe.translation_rmse;
      seconds_sum += seconds;
    }
    if (seeds > 1)
      fmt::print(
          "{:<30} over {} seeds: ATE mean {:.4f} m, worst {:.4f} m; RPE mean {:.4f} m; "
          "{:.0f}x real time\n",
          name, seeds, ate_sum / seeds, ate_worst, rpe_sum / seeds, duration * seeds / seconds_sum);
  }
  return 0;
}
