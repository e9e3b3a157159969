// How far the Intel log's own scans agree with the reference relations (Kuemmerle et al. 2009)
// that slam_bench measures against, relation by relation: each relation's two scans are laid
// over each other at the reference's relative pose and at the SLAM trajectory's, and scored
// both ways (the mean probability under one scan's returns in a grid of the other scan's rays,
// averaged over the two directions). Where the scans fit clearly better at the trajectory's pose
// the laser contradicts the reference there (two scans logged within the log's 10 ms timestamp
// resolution of each other, an odometry reading paired with the wrong scan), and no trajectory
// that follows the laser can score those relations well. Prints figures; never fails.
#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>

#include "intel_log.hpp"
#include "storey/core/angles.hpp"
#include "storey/core/dataset.hpp"
#include "storey/slam/evaluation.hpp"
#include "storey/slam/probability_grid.hpp"
#include "storey/slam/scan_matching.hpp"
#include "storey/slam/slam_2d.hpp"

namespace fs = std::filesystem;
using namespace storey;

namespace {

struct ScanRays {
  Eigen::Vector2d origin;
  slam::PointCloud hits, misses;  // robot frame
};

// A scan's returns and its rays with no return, in the robot frame, filtered as Slam2d's
// defaults filter them.
ScanRays rays_of(const slam::ScanInput& in) {
  const slam::ScanFilterOptions filter;
  ScanRays r;
  r.origin = in.laser_in_robot.translation();
  const LaserScan& scan = *in.scan;
  const double max_range =
      scan.max_range > 0.0 ? std::min(scan.max_range, filter.max_range) : filter.max_range;
  for (std::size_t i = 0; i < scan.ranges.size(); ++i) {
    const double range = scan.ranges[i];
    if (!std::isfinite(range) || range < filter.min_range) continue;
    const Eigen::Vector2d dir(std::cos(scan.angle(i)), std::sin(scan.angle(i)));
    if (range >= max_range)
      r.misses.push_back(in.laser_in_robot * (dir * filter.missing_data_ray_length));
    else
      r.hits.push_back(in.laser_in_robot * (dir * range));
  }
  return r;
}

slam::ProbabilityGrid grid_of(const ScanRays& r) {
  slam::ProbabilityGrid grid{slam::ProbabilityGridOptions{}};
  grid.insert(r.origin, r.hits, r.misses);
  return grid;
}

// The scans a and b fitted at b's pose `relative` in a's frame, scored both ways.
double overlap_score(const slam::ProbabilityGrid& grid_a, const ScanRays& a,
                     const slam::ProbabilityGrid& grid_b, const ScanRays& b,
                     const slam::Rigid2& relative) {
  return 0.5 * (slam::match_score(grid_a, b.hits, relative) +
                slam::match_score(grid_b, a.hits, relative.inverse()));
}

struct Row {
  double t1 = 0, t2 = 0, translation_error = 0, rotation_error = 0;  // m, rad
  double reference_score = 0, estimate_score = 0;
  double settle_translation = 0, settle_rotation = 0;  // least squares from the reference
};

}  // namespace

// slam_relation_audit [TRAJECTORY|"" [MARGIN]]: the trajectory of storey map (lines 'timestamp x
// y theta'), or SLAM with the default settings without (or with ""); the scans fit one pose
// clearly better than the other when their scores differ by MARGIN (0.05) or more.
int main(int argc, char** argv) {
  int status = 0;
  std::optional<bench::IntelLog> intel = bench::read_intel_log("slam_relation_audit", &status);
  if (!intel) return status;
  const Dataset& log = intel->log;
  const std::vector<slam::Relation>& relations = intel->relations;
  DiagnosticList d;
  const std::vector<slam::ScanInput> inputs = slam::scan_inputs(log);
  std::vector<TimedPose> trajectory;
  if (argc > 1 && argv[1][0] != '\0') {
    if (!read_trajectory_2d(argv[1], &trajectory, d)) {
      fmt::print(stderr, "{}", d.to_string());
      return 2;
    }
  } else {
    const slam::TimedTrajectory t =
        slam::run_slam_2d(log, slam::Slam2dOptions{}, nullptr, nullptr, 0.05);
    for (std::size_t i = 0; i < t.poses.size(); ++i)
      trajectory.push_back({t.timestamps[i], t.poses[i].to_pose()});
  }
  if (trajectory.size() != log.laser.size()) {
    fmt::print(stderr, "slam_relation_audit: the trajectory has {} poses, the log {} scans\n",
               trajectory.size(), log.laser.size());
    return 2;
  }
  std::vector<double> timestamps;
  for (const LaserScan& s : log.laser) timestamps.push_back(s.timestamp);
  const double t0 = timestamps.front();

  std::vector<Row> rows;
  for (const slam::MatchedRelation& m : slam::match_relations(timestamps, relations)) {
    const ScanRays a = rays_of(inputs[m.first]), b = rays_of(inputs[m.second]);
    const slam::ProbabilityGrid grid_a = grid_of(a), grid_b = grid_of(b);
    const slam::Rigid2 reference = slam::Rigid2::from_pose(relations[m.relation].delta);
    const slam::Rigid2 estimate = slam::Rigid2::from_pose(trajectory[m.first].pose).inverse() *
                                  slam::Rigid2::from_pose(trajectory[m.second].pose);
    const slam::Rigid2 error = reference.inverse() * estimate;
    // Where least squares on the scans alone settles from each pose: a pose a little off (up to
    // 5 cm and 1 deg) is given the better score of the two.
    slam::LeastSquaresMatchOptions free;
    free.translation_weight = 0.0;
    free.rotation_weight = 0.0;
    const auto best_near = [&](const slam::Rigid2& pose, slam::Rigid2* moved) {
      const slam::Rigid2 settled = slam::refine_match(grid_a, b.hits, pose, pose, free);
      *moved = pose.inverse() * settled;
      const double here = overlap_score(grid_a, a, grid_b, b, pose);
      if (moved->translation().norm() > 0.05 || std::abs(moved->theta()) > 1.0 / kDegreesPerRadian)
        return here;
      return std::max(here, overlap_score(grid_a, a, grid_b, b, settled));
    };
    slam::Rigid2 moved, unused;
    const double reference_score = best_near(reference, &moved);
    const double estimate_score = best_near(estimate, &unused);
    rows.push_back({relations[m.relation].t1 - t0, relations[m.relation].t2 - t0,
                    error.translation().norm(), std::abs(error.theta()), reference_score,
                    estimate_score, moved.translation().norm(), std::abs(moved.theta())});
  }
  std::sort(rows.begin(), rows.end(), [](const Row& x, const Row& y) {
    return x.translation_error + x.rotation_error > y.translation_error + y.rotation_error;
  });

  // The scans fit one pose clearly better than the other when their scores differ this much.
  const double kMargin = argc > 2 ? std::atof(argv[2]) : 0.05;
  fmt::print(
      "intel-raw.clf: {} relations evaluated; the scans' overlap score (0.1 .. 0.9) at "
      "the reference's pose and at the trajectory's\n\n",
      rows.size());
  fmt::print("{:>8} {:>8} {:>9} {:>8} {:>9} {:>9} {:>14}  {}\n", "t1 s", "t2 s", "error m",
             "err deg", "ref score", "est score", "settles m/deg", "the scans fit");
  const auto verdict = [&](const Row& r) {
    if (r.estimate_score >= r.reference_score + kMargin) return "the trajectory";
    if (r.reference_score >= r.estimate_score + kMargin) return "the reference";
    return "both";
  };
  for (std::size_t i = 0; i < std::min<std::size_t>(rows.size(), 20); ++i) {
    const Row& r = rows[i];
    fmt::print("{:8.1f} {:8.1f} {:9.3f} {:8.2f} {:9.3f} {:9.3f} {:7.3f}/{:<6.1f}  {}\n", r.t1, r.t2,
               r.translation_error, r.rotation_error * kDegreesPerRadian, r.reference_score,
               r.estimate_score, r.settle_translation, r.settle_rotation * kDegreesPerRadian,
               verdict(r));
  }
  double all_t = 0, all_r = 0;
  for (const Row& r : rows) {
    all_t += r.translation_error;
    all_r += r.rotation_error;
  }
  const double n = static_cast<double>(std::max<std::size_t>(rows.size(), 1));
  fmt::print(
      "\nall {} relations: error sums {:.3f} m and {:.1f} deg (means {:.4f} m, {:.3f} deg)\n",
      rows.size(), all_t, all_r * kDegreesPerRadian, all_t / n, all_r * kDegreesPerRadian / n);
  for (const char* who : {"the trajectory", "the reference", "both"}) {
    std::size_t count = 0;
    double sum_t = 0, sum_r = 0;
    for (const Row& r : rows)
      if (std::string(verdict(r)) == who) {
        ++count;
        sum_t += r.translation_error;
        sum_r += r.rotation_error;
      }
    const std::string label = std::string(who) == "both"
                                  ? "neither pose clearly"
                                  : fmt::format("{} by {} or more", who, kMargin);
    fmt::print(
        "the scans fit {:<30} on {:>3}: error sums {:.3f} m, {:.1f} deg ({:.4f} m, "
        "{:.3f} deg of the means)\n",
        label, count, sum_t, sum_r * kDegreesPerRadian, sum_t / n, sum_r * kDegreesPerRadian / n);
  }
  return 0;
}
