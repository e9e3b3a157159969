// storey eval semantics: an extracted building against a simulated world: the walls' recall and
// precision by length, their ends, the doorways, the stairs and ramps, and the stairs and ramps
// classifier on the run's stereo frames.
#include <cstdio>

#include "../command.hpp"
#include "storey/core/dataset.hpp"
#include "storey/core/level_maps.hpp"
#include "storey/script/scene.hpp"
#include "storey/semantics/evaluation.hpp"
#include "storey/semantics/ground_classifier.hpp"
#include "storey/semantics/ground_training.hpp"

namespace storey::cli {
namespace {

struct EvalSemanticsArgs {
  std::string truth, maps, scene, debug_dir, classifier;
};

void print_semantic_errors(const semantics::SemanticErrors& e,
                           const semantics::SemanticEvaluationOptions& options) {
  std::printf("maps aligned to the truth within %.3f m rms (one fit for all levels)\n",
              e.alignment_rmse);
  std::printf("%-6s %-12s %8s %12s %12s %9s %14s %12s %10s %8s %8s %10s\n", "level", "truth level",
              "fit m", "truth seen m", "recalled m", "recall", "extracted m", "matched m",
              "precision", "twice m", "other m", "floor IoU");
  for (const semantics::LevelSemanticErrors& l : e.per_level)
    std::printf(
        "%-6s %-12s %8.3f %12.2f %12.2f %8.1f%% %14.2f %12.2f %9.1f%% %8.2f %8.2f %9.1f%%\n",
        l.level.c_str(), l.truth_level.c_str(), l.alignment_rmse, l.truth_seen_length,
        l.recalled_length, 100.0 * l.recalled_length / std::max(l.truth_seen_length, 1e-9),
        l.extracted_length, l.precise_length,
        100.0 * l.precise_length / std::max(l.extracted_length, 1e-9), l.duplicate_length,
        l.wrong_level_length, 100.0 * l.floor_iou);
  std::printf(
      "walls: recall %.1f%%, precision %.1f%% by length (within %.0f cm and %.0f deg; "
      "%.2f m written twice and %.2f m on another level than the truth's count as "
      "false)\n",
      100.0 * e.recall(), 100.0 * e.precision(), 100.0 * options.distance, options.angle_deg,
      e.duplicate_length, e.wrong_level_length);
  std::printf("levels, poses by truth level (rows) and map level:\n");
  for (const auto& [truth_level, found] : e.level_assignment) {
    std::printf("  %-12s", truth_level.c_str());
    for (const auto& [level, count] : found) std::printf(" %s: %zu", level.c_str(), count);
    std::printf("\n");
  }
  std::printf("elements, extracted / world:");
  for (const auto& [kind, counts] : e.element_counts)
    std::printf(" %s %zu/%zu", kind.c_str(), counts.first, counts.second);
  std::printf("\n");
  std::printf("wall ends: %zu within 0.5 m of a truth wall's end, %.3f m from it on average\n",
              e.endpoints, e.endpoint_error_mean);
  std::printf("doorways: %zu of %zu seen found (within %.1f m), centres %.3f m off on average\n",
              e.doors_found, e.truth_doors_seen, options.door_distance, e.door_centre_error_mean);
  for (const auto& [id, centre] : e.missed_doors)
    std::printf("  door %s at (%.2f, %.2f): not found\n", id.c_str(), centre.x(), centre.y());
  std::printf("doors extracted where the world has none: %zu", e.false_doors.size());
  for (const std::string& id : e.false_doors) std::printf(" %s", id.c_str());
  std::printf("\n");
  std::printf("stairs and ramps: %zu in the world, %zu extracted, %zu of them false\n",
              e.flights.size(), e.extracted_flights, e.false_flights);
  for (const semantics::FlightMatch& f : e.flights) {
    if (f.found_id.empty()) {
      std::printf("  %s %s: not found\n", f.kind.c_str(), f.truth_id.c_str());
      continue;
    }
    std::printf("  %s %s as %s: foot %.3f m off, yaw %.1f deg, width %+.1f%%", f.kind.c_str(),
                f.truth_id.c_str(), f.found_id.c_str(), f.position_error, f.yaw_error_deg,
                100.0 * f.width_error);
    if (f.kind == "stairs")
      std::printf(", rise %+.1f%%, tread %+.1f%%, risers %+d\n", 100.0 * f.rise_error,
                  100.0 * f.tread_error, f.count_error);
    else
      std::printf(", slope %+.2f deg\n", f.slope_error_deg);
  }
}

// The classifier on the run's stereo frames against the world: per frame and fused.
int print_classifier_errors(const EvalSemanticsArgs& args, const Dataset& run,
                            const script::Scene& truth_scene) {
  if (run.stereo.empty()) {
    std::printf("classifier: the run has no stereo frames\n");
    return 0;
  }
  const std::optional<semantics::GroundClassifier> model = ground_classifier(args.classifier);
  if (!model) return kInputError;
  semantics::LabelledRun labelled{{}, run.imu, run.odometry};
  DiagnosticList diagnostics;
  if (!semantics::read_ground_frames(args.truth, run, model->profile_options(), &truth_scene, {},
                                     &labelled.frames, diagnostics))
    return report(diagnostics);
  const semantics::GroundClassifierErrors e =
      semantics::evaluate_ground_classifier(*model, labelled, semantics::GroundFusionOptions{});
  std::printf("classifier, per frame (%zu frames looking across a flight not scored):\n%s",
              e.unscored, e.per_frame.to_text().c_str());
  std::printf("classifier, fused over frames and filtered by the IMU:\n%s",
              e.fused.to_text().c_str());
  return 0;
}

int run_eval_semantics(const EvalSemanticsArgs& args) {
  if (args.truth.empty() || args.maps.empty() || args.scene.empty())
    return usage_error("eval semantics", "--truth, --maps and --scene are required");
  DiagnosticList diagnostics;
  const std::optional<Dataset> run = read_dataset(args.truth, diagnostics);
  if (!run) return report(diagnostics);
  if (run->truth.empty()) return fail(args.truth, "has no truth/poses.csv (not a simulated run)");
  const std::filesystem::path world = std::filesystem::path(args.truth) / "truth" / "world.scene";
  const std::optional<script::Scene> truth_scene = script::load_scene(world, {}, diagnostics);
  const std::optional<script::Scene> extracted = script::load_scene(args.scene, {}, diagnostics);
  const std::optional<MultiLevelMap> maps = read_multi_level_map(args.maps, diagnostics);
  if (!truth_scene || !extracted || !maps) return report(diagnostics);
  semantics::SemanticEvaluationOptions options;
  options.laser_height = run->calibration.laser_to_robot.z;
  std::vector<semantics::SemanticEvaluationImage> images;
  const semantics::SemanticErrors e =
      semantics::evaluate_semantics(*extracted, *truth_scene, *maps, run->truth, options,
                                    args.debug_dir.empty() ? nullptr : &images);
  if (!args.debug_dir.empty()) {
    std::error_code ec;
    std::filesystem::create_directories(args.debug_dir, ec);
    if (ec) return fail(args.debug_dir, "cannot create the directory: " + ec.message());
    for (const semantics::SemanticEvaluationImage& i : images) {
      const std::filesystem::path file =
          std::filesystem::path(args.debug_dir) / ("level_" + i.level + "_eval.png");
      if (std::string why; !write_png(file, i.image, &why)) return fail(file.string(), why);
    }
  }
  print_semantic_errors(e, options);
  return print_classifier_errors(args, *run, *truth_scene);
}

}  // namespace

void add_eval_semantics_command(CLI::App& eval, CommandList& commands) {
  auto args = std::make_shared<EvalSemanticsArgs>();
  CLI::App* eval_semantics = eval.add_subcommand(
      "semantics", "Walls and doorways of an extracted building against a simulated world");
  eval_semantics->add_option("--truth", args->truth,
                             "the simulated dataset (its truth/ holds the world and the poses)");
  eval_semantics->add_option("--maps", args->maps, "the maps the building was extracted from");
  eval_semantics->add_option("--scene", args->scene, "storey extract's scene script");
  eval_semantics->add_option("--debug-dir", args->debug_dir,
                             "write an image a level there: matched and missed walls");
  eval_semantics->add_option("--classifier", args->classifier,
                             "the stairs and ramps model to measure instead of the built-in one");
  commands.push_back({eval_semantics, [args] { return run_eval_semantics(*args); }});
}

}  // namespace storey::cli
