// storey plan: a survey path for a world, planned from its geometry (sim/include/storey/sim/
// survey_plan.hpp), written as a script that includes the world and adds the path.
#include <cstdio>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "../command.hpp"
#include "storey/core/file_io.hpp"
#include "storey/sim/survey_plan.hpp"

namespace storey::cli {
namespace {

namespace fs = std::filesystem;

struct PlanArgs {
  std::string world, output, name = "planned", level;
  std::vector<double> start;
  std::optional<double> speed;
  sim::SurveyPlanOptions options;
};

int run_plan(PlanArgs args) {
  if (!args.start.empty() && args.start.size() != 2)
    return usage_error("plan", "--start takes two numbers: X Y");
  if (args.options.turn_clearance < args.options.pass_clearance)
    return usage_error("plan", "--turn-clearance is less than --pass-clearance");
  if (const int refused = refuse_destroying_inputs(args.output, OutputKind::kFile, {args.world}))
    return refused;
  sim::SurveyPlanOptions& o = args.options;
  o.start_level = args.level;
  if (!args.start.empty()) o.start = Eigen::Vector2d(args.start[0], args.start[1]);
  DiagnosticList diagnostics;
  const std::optional<sim::SurveyPlan> plan = sim::plan_survey_of_file(args.world, o, diagnostics);
  if (!plan) return report(diagnostics);
  // The world named from the plan's folder, so that the plan loads wherever it is run from.
  std::error_code ec;
  const fs::path out_dir = fs::absolute(args.output, ec).parent_path();
  const fs::path world = fs::absolute(args.world, ec);
  std::string reference = world.lexically_relative(out_dir).generic_string();
  if (reference.empty()) reference = world.generic_string();
  const std::string script = sim::format_survey_script(*plan, reference, args.name, args.speed);
  std::string why;
  if (!write_file_atomically(args.output, script, &why)) return fail(args.output, why);
  report(diagnostics);
  std::string levels;
  for (const std::string& l : plan->levels) levels += (levels.empty() ? "" : " > ") + l;
  std::printf(
      "%s: path %s, %zu waypoints, %d viewpoints, %.0f m, %.0f%% of the floor seen; "
      "levels %s\n",
      args.output.c_str(), args.name.c_str(), plan->points.size(), plan->viewpoints, plan->length,
      100.0 * plan->coverage, levels.c_str());
  return 0;
}

}  // namespace

void add_plan_command(CLI::App& app, CommandList& commands) {
  auto args = std::make_shared<PlanArgs>();
  CLI::App* plan = app.add_subcommand(
      "plan", "Plan a survey path through a world: every room of every level, back to the start");
  plan->add_option("WORLD", args->world, "the world, a scene script")->required();
  plan->add_option("-o,--output", args->output,
                   "the script to write: it includes WORLD and adds the path")
      ->required();
  plan->add_option("--name", args->name, "the path's id (default planned)");
  plan->add_option("--level", args->level, "the level it starts on (default the first)");
  plan->add_option("--start", args->start, "where it starts on that level: X Y (m)")->expected(2);
  plan->add_option("--speed", args->speed, "the robot's speed along it (m/s; default the robot's)")
      ->check(finite_range(0.01, 10.0));
  sim::SurveyPlanOptions& o = args->options;
  plan->add_option("--reach", o.reach, "m: every floor cell is seen from a viewpoint this close")
      ->check(finite_range(0.3, 30.0));
  plan->add_option("--pass-clearance", o.pass_clearance,
                   "m from walls and furniture where the robot drives")
      ->check(finite_range(0.05, 5.0));
  plan->add_option("--turn-clearance", o.turn_clearance,
                   "m from walls and furniture where it turns, where the floor allows")
      ->check(finite_range(0.05, 5.0));
  plan->add_option("--cell", o.cell, "m, the ground grid")->check(finite_range(0.02, 1.0));
  commands.push_back({plan, [args] { return run_plan(*args); }});
}

}  // namespace storey::cli
