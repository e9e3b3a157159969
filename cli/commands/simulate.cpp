// storey simulate: a robot driven through a world along one of its paths, and the dataset it
// records written.
#include <cstdio>
#include <memory>

#include "../command.hpp"
#include "storey/core/progress.hpp"
#include "storey/sim/simulate.hpp"

namespace storey::cli {
namespace {

struct SimulateArgs {
  sim::SimulateRequest request;
  std::string world, output, config, egl = "auto";
  bool no_stereo = false, print_config = false;
};

int run_simulate(SimulateArgs args) {
  sim::SimulateRequest& request = args.request;
  DiagnosticList diagnostics;
  if (!args.config.empty() && !sim::read_sim_options(args.config, &request.options, diagnostics))
    return report(diagnostics);
  if (args.print_config) {
    std::fputs(sim::format_sim_options(request.options).c_str(), stdout);
    return 0;
  }
  if (args.world.empty() || request.path.empty() || args.output.empty())
    return usage_error("simulate", "WORLD, --path and -o are required");
  std::vector<std::filesystem::path> inputs = {args.world};
  if (!args.config.empty()) inputs.emplace_back(args.config);
  if (const int refused = refuse_destroying_inputs(args.output, OutputKind::kDirectory, inputs))
    return refused;
  request.world = args.world;
  request.output = args.output;
  request.stereo = !args.no_stereo;
  renderer::parse_egl_platform(args.egl, &request.egl.platform);
  auto bar = std::make_unique<ProgressBar>("storey simulate", ProgressBar::terminal_attached());
  request.progress = [&](double f) { bar->update(f < 0.8 ? "driving" : "stereo", f); };
  sim::SimulateReport result;
  const bool ok = sim::simulate(request, &result, diagnostics);
  bar.reset();
  if (!ok) return report(diagnostics);
  report(diagnostics);
  std::fprintf(stderr,
               "simulated %.1f s (%.1f m): %zu scans, %zu IMU readings, %zu stereo frames, "
               "%.1f MB, in %.1f s (%.1f simulated s per s)\n",
               result.simulated_seconds, result.path_length, result.laser_scans,
               result.imu_readings, result.stereo_frames, result.bytes / 1e6, result.wall_seconds,
               result.simulated_seconds / std::max(result.wall_seconds, 1e-9));
  return 0;
}

}  // namespace

void add_simulate_command(CLI::App& app, CommandList& commands) {
  auto args = std::make_shared<SimulateArgs>();
  CLI::App* simulate = app.add_subcommand(
      "simulate", "Drive a robot through a world along a path and write the dataset it records");
  simulate->add_option("WORLD", args->world, "the world, a scene script");
  simulate->add_option("--path", args->request.path, "a navigate path of the world");
  simulate->add_option("-o,--output", args->output, "the dataset directory");
  simulate->add_option("--seed", args->request.seed, "seed of every random draw")
      ->check(seed_check())
      ->capture_default_str();
  simulate->add_option("--config", args->config, "YAML file of robot and sensor settings");
  simulate->add_flag("--print-config", args->print_config, "print the effective settings and exit");
  simulate->add_flag("--no-stereo", args->no_stereo, "no stereo camera (no rendering)");
  simulate->add_option("--egl", args->egl, "EGL platform for the camera: auto, surfaceless, device")
      ->check(CLI::IsMember({"auto", "surfaceless", "device"}));
  commands.push_back({simulate, [args] { return run_simulate(*args); }});
}

}  // namespace storey::cli
