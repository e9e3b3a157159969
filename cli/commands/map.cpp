// storey map: SLAM over a recording (a dataset directory or a CARMEN log), its multi-level map
// and trajectory written as a directory of map_server maps.
#include <fmt/format.h>

#include <cstdio>
#include <memory>
#include <string>

#include "../command.hpp"
#include "storey/core/level_maps.hpp"
#include "storey/core/progress.hpp"
#include "storey/slam/mapping.hpp"
#include "storey/slam/options.hpp"

namespace storey::cli {
namespace {

struct MapArgs {
  std::string input, output, config;
  bool print_config = false;
  slam::MappingOptions options;
  double resolution = slam::MappingOptions{}.map_resolution;
  CLI::Option* resolution_option = nullptr;
  std::string backend;
  CLI::Option* backend_option = nullptr;
};

// The recording at `input`: a dataset directory or a CARMEN log.
std::optional<Dataset> read_recording(const std::string& input, const CarmenLimits& limits,
                                      DiagnosticList& diagnostics) {
  std::error_code ec;
  if (std::filesystem::is_directory(input, ec)) return read_dataset(input, diagnostics, limits);
  Dataset log;
  if (read_carmen_log(input, &log, diagnostics, limits)) return log;
  return std::nullopt;
}

void print_mapping_report(const MultiLevelMap& map, const slam::MappingReport& result) {
  using Identity = slam::Transition::Identity;
  for (const slam::Transition& t : result.transitions)
    std::fprintf(stderr,
                 "transition %.1f-%.1f s: level %zu -> %zu, dz %+.3f m over %d stereo frames "
                 "(%d pairs by IMU and odometry)%s\n",
                 t.start, t.end, t.from_level, t.to_level, t.motion.translation().z(), t.frames,
                 t.fallback_pairs,
                 t.identity == Identity::kRecognised
                     ? "; the level its first scan matched, not the nearest in height"
                 : t.identity == Identity::kToldApart
                     ? "; a new level: its first scan contradicts every level near in height"
                 : t.identity == Identity::kUndecided
                     ? "; by height alone: its first scan told the levels near in height apart "
                       "from none"
                     : "");
  // Without a usable clock there is no data time to compare with.
  const std::string data = result.usable_clock
                               ? fmt::format("{:.0f} s of data", result.data_seconds)
                               : std::string("the log has no usable clock");
  const std::string speed =
      result.usable_clock ? fmt::format(" ({:.0f}x real time)",
                                        result.data_seconds / std::max(result.wall_seconds, 1e-9))
                          : std::string();
  std::fprintf(stderr,
               "mapped %zu scans (%s, %zu transitions) into %zu level(s): %zu "
               "in the graphs, %zu submaps, %zu loop closures, in %.2f s%s\n",
               map.trajectory.size(), data.c_str(), result.transitions.size(), map.levels.size(),
               result.slam.scans, result.slam.submaps,
               result.slam.loop_closures - result.slam.rejected_loop_closures, result.wall_seconds,
               speed.c_str());
}

int run_map(MapArgs args) {
  DiagnosticList diagnostics;
  slam::MappingOptions& options = args.options;
  if (!args.config.empty() && !slam::read_mapping_options(args.config, &options, diagnostics))
    return report(diagnostics);
  if (args.resolution_option->count() > 0) options.map_resolution = args.resolution;
  if (args.backend_option->count() > 0) options.backend = args.backend;
  if (args.print_config) {
    std::fputs(slam::format_mapping_options(options).c_str(), stdout);
    return 0;
  }
  if (args.input.empty() || args.output.empty())
    return usage_error("map", "INPUT and -o are required");
  std::vector<std::filesystem::path> inputs = {args.input};
  if (!args.config.empty()) inputs.emplace_back(args.config);
  if (const int refused = refuse_destroying_inputs(args.output, OutputKind::kDirectory, inputs))
    return refused;
  std::optional<Dataset> recording =
      read_recording(args.input, options.carmen_limits(), diagnostics);
  if (!recording) return report(diagnostics);
  if (recording->name.empty()) recording->name = args.input;
  auto bar = std::make_unique<ProgressBar>("storey map", ProgressBar::terminal_attached());
  slam::MappingReport result;
  std::error_code ec;
  const std::optional<MultiLevelMap> map = slam::map_recording(
      *recording, options, diagnostics, &result, [&](double f) { bar->update("scans", f); },
      std::filesystem::is_directory(args.input, ec) ? std::filesystem::path(args.input)
                                                    : std::filesystem::path());
  bar.reset();
  if (!map || !write_multi_level_map(*map, args.output, diagnostics)) return report(diagnostics);
  report(diagnostics);
  print_mapping_report(*map, result);
  return 0;
}

}  // namespace

void add_map_command(CLI::App& app, CommandList& commands) {
  auto args = std::make_shared<MapArgs>();
  CLI::App* mapper = app.add_subcommand(
      "map", "SLAM: the multi-level occupancy map and trajectory of a recording");
  mapper->add_option("INPUT", args->input,
                     "a dataset directory (storey simulate's) or a CARMEN log (one level)");
  mapper->add_option("-o,--output", args->output, "the map directory");
  mapper->add_option("--config", args->config, "YAML file of SLAM settings (see --print-config)");
  mapper->add_flag("--print-config", args->print_config, "print the effective settings and exit");
  args->resolution_option =
      mapper
          ->add_option("--resolution", args->resolution,
                       "m per cell of the written maps (over the settings' mapping.map_resolution)")
          ->check(finite_range(0.005, 1.0))
          ->capture_default_str();
  args->backend_option =
      mapper
          ->add_option("--backend", args->backend,
                       "the 2D SLAM back end of each level (over the settings' mapping.backend)")
          ->check(CLI::IsMember(slam::slam_backend_names()));
  commands.push_back({mapper, [args] { return run_map(*args); }});
}

}  // namespace storey::cli
