// storey eval slam: a trajectory's relative-pose errors against relations (Kuemmerle et al.
// 2009), its ATE against a pose file, or storey map's maps against a simulated run's truth. storey
// eval semantics is in eval_semantics.cpp.
#include <cstdio>
#include <filesystem>

#include "../command.hpp"
#include "storey/core/angles.hpp"
#include "storey/core/dataset.hpp"
#include "storey/core/level_maps.hpp"
#include "storey/core/trajectory.hpp"
#include "storey/slam/evaluation.hpp"

namespace storey::cli {

void add_eval_semantics_command(CLI::App& eval, CommandList& commands);

namespace {

struct EvalSlamArgs {
  std::string relations, trajectory, log, truth, maps, truth_poses;
  double tolerance = 0.011;
};

// Reference poses: a CARMEN log's scans (a SLAM-corrected log) or lines "timestamp x y theta".
bool read_reference_poses(const std::string& path, std::vector<TimedPose>* poses,
                          DiagnosticList& diagnostics) {
  if (!(path.ends_with(".log") || path.ends_with(".log.gz") || path.ends_with(".clf") ||
        path.ends_with(".clf.gz")))
    return read_trajectory_2d(path, poses, diagnostics);
  Dataset log;
  if (!read_carmen_log(path, &log, diagnostics)) return false;
  *poses = slam::odometry_trajectory(log);  // a corrected log's poses are its odometry
  return true;
}

// A trajectory (--trajectory, or storey map's --maps) against --truth-poses: ATE and RPE.
int run_eval_slam_poses(const EvalSlamArgs& args) {
  DiagnosticList diagnostics;
  if (args.trajectory.empty() == args.maps.empty())
    return usage_error("eval slam", "--truth-poses needs one of --trajectory and --maps");
  std::vector<TimedPose> estimate, reference;
  const std::string trajectory =
      args.trajectory.empty() ? (std::filesystem::path(args.maps) / "trajectory.txt").string()
                              : args.trajectory;
  if (!read_trajectory_2d(trajectory, &estimate, diagnostics) ||
      !read_reference_poses(args.truth_poses, &reference, diagnostics))
    return report(diagnostics);
  report(diagnostics);  // warnings of the readers
  const slam::PoseFileErrors e = slam::pose_file_errors(estimate, reference, args.tolerance);
  if (!e.problem.empty()) return fail(args.truth_poses, e.problem);
  if (e.paired < 2) return fail(args.truth_poses, "fewer than two poses are paired");
  std::printf("poses paired: %zu of %zu (%s)\n", e.paired, estimate.size(),
              e.by_index ? "by index: no usable clock" : "by time");
  std::printf("ATE (m):             rms %.4f  max %.4f  (after the best rigid fit in the plane)\n",
              e.ate.rmse, e.ate.max);
  std::printf("RPE over 1 m:        %.4f m  %.3f deg  (%zu pairs)\n", e.rpe.translation_rmse,
              e.rpe.rotation_rmse * kDegreesPerRadian, e.rpe.pairs);
  return 0;
}

// The maps' levels, ATE, RPE and height errors against the simulated run's truth.
int run_eval_slam_truth(const EvalSlamArgs& args) {
  DiagnosticList diagnostics;
  if (args.maps.empty()) return usage_error("eval slam", "--truth needs --maps");
  const std::optional<Dataset> run = read_dataset(args.truth, diagnostics);
  if (!run) return report(diagnostics);
  if (run->truth.empty()) return fail(args.truth, "has no truth/poses.csv (not a simulated run)");
  const std::optional<MultiLevelMap> map = read_multi_level_map(args.maps, diagnostics);
  if (!map) return report(diagnostics);
  const slam::TruthErrors e = slam::truth_errors(*map, run->truth);
  std::printf("levels found: %zu (truth: %zu)\n", e.levels, e.truth_levels);
  std::printf("%-6s %-12s %8s %10s %10s %11s %11s %10s\n", "level", "truth level", "poses",
              "ATE rmse m", "ATE max m", "RPE/1m m", "RPE/1m deg", "z error m");
  for (const slam::LevelError& l : e.per_level)
    std::printf("%-6s %-12s %8zu %10.4f %10.4f %11.4f %11.3f %+10.4f\n", l.id.c_str(),
                l.truth_level.c_str(), l.poses, l.ate_rmse, l.ate_max, l.rpe.translation_rmse,
                l.rpe.rotation_rmse * kDegreesPerRadian, l.z_error);
  return 0;
}

// The relation errors of a trajectory (--trajectory, or a log's odometry with --log).
int run_eval_slam_relations(const EvalSlamArgs& args) {
  DiagnosticList diagnostics;
  if (args.relations.empty())
    return usage_error("eval slam", "give --relations, or --truth and --maps");
  std::vector<slam::Relation> relations;
  std::vector<TimedPose> trajectory;
  if (args.trajectory.empty() == args.log.empty())
    return usage_error("eval slam", "give one of --trajectory and --log");
  if (!slam::read_relations(args.relations, &relations, diagnostics)) return report(diagnostics);
  if (!args.trajectory.empty()) {
    if (!read_trajectory_2d(args.trajectory, &trajectory, diagnostics)) return report(diagnostics);
  } else {
    Dataset log;
    if (!read_carmen_log(args.log, &log, diagnostics)) return report(diagnostics);
    trajectory = slam::odometry_trajectory(log);
  }
  report(diagnostics);  // warnings of the log reader
  const slam::RelationErrors e = slam::relation_errors(trajectory, relations, args.tolerance);
  std::printf("relations evaluated: %zu of %zu\n", e.evaluated, e.total);
  std::printf("translation (m):     mean %.4f  std %.4f  median %.4f\n", e.translation_mean,
              e.translation_std, e.translation_median);
  std::printf("rotation (deg):      mean %.3f  std %.3f  median %.3f\n",
              e.rotation_mean * kDegreesPerRadian, e.rotation_std * kDegreesPerRadian,
              e.rotation_median * kDegreesPerRadian);
  if (e.evaluated == 0)
    return fail(args.relations, "no relation has both its times on poses of the trajectory");
  return 0;
}

}  // namespace

void add_eval_commands(CLI::App& app, CommandList& commands) {
  CLI::App* eval = app.add_subcommand("eval", "Measure a stage's output against ground truth");
  eval->require_subcommand(1);
  auto args = std::make_shared<EvalSlamArgs>();
  CLI::App* eval_slam = eval->add_subcommand(
      "slam", "Relative-pose errors of a trajectory (Kuemmerle et al. 2009) against relations");
  eval_slam->add_option("--relations", args->relations,
                        "relations file (t1 t2 dx dy dz roll pitch yaw)");
  eval_slam->add_option("--truth", args->truth,
                        "a simulated dataset, whose truth/ is the reference");
  eval_slam->add_option("--maps", args->maps,
                        "storey map's output, measured against --truth or --truth-poses");
  eval_slam->add_option("--truth-poses", args->truth_poses,
                        "reference poses for an ATE: a SLAM-corrected CARMEN log (.log, .log.gz, "
                        ".clf) or lines 'timestamp x y theta'");
  eval_slam->add_option("--trajectory", args->trajectory,
                        "trajectory: lines 'timestamp x y theta'");
  eval_slam->add_option("--log", args->log,
                        "a CARMEN log whose odometry poses are the trajectory (the baseline)");
  eval_slam->add_option("--tolerance", args->tolerance, "seconds within which times match")
      ->check(finite_range(0.0, 10.0))
      ->capture_default_str();
  commands.push_back({eval_slam, [args] {
                        if (!args->truth_poses.empty()) return run_eval_slam_poses(*args);
                        return args->truth.empty() ? run_eval_slam_relations(*args)
                                                   : run_eval_slam_truth(*args);
                      }});
  add_eval_semantics_command(*eval, commands);
}

}  // namespace storey::cli
