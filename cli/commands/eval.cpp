// storey eval slam: a trajectory's relative-pose errors against relations (Kuemmerle et al.
// 2009), or storey map's maps against a simulated run's truth. storey eval semantics is in
// eval_semantics.cpp.
#include <cstdio>

#include "../command.hpp"
#include "storey/core/angles.hpp"
#include "storey/core/dataset.hpp"
#include "storey/core/level_maps.hpp"
#include "storey/slam/evaluation.hpp"

namespace storey::cli {

void add_eval_semantics_command(CLI::App& eval, CommandList& commands);

namespace {

struct EvalSlamArgs {
  std::string relations, trajectory, log, truth, maps;
  double tolerance = 0.011;
};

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
  eval_slam->add_option("--maps", args->maps, "storey map's output, measured against --truth");
  eval_slam->add_option("--trajectory", args->trajectory,
                        "trajectory: lines 'timestamp x y theta'");
  eval_slam->add_option("--log", args->log,
                        "a CARMEN log whose odometry poses are the trajectory (the baseline)");
  eval_slam->add_option("--tolerance", args->tolerance, "seconds within which times match")
      ->check(finite_range(0.0, 10.0))
      ->capture_default_str();
  commands.push_back({eval_slam, [args] {
                        return args->truth.empty() ? run_eval_slam_relations(*args)
                                                   : run_eval_slam_truth(*args);
                      }});
  add_eval_semantics_command(*eval, commands);
}

}  // namespace storey::cli
