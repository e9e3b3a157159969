// storey extract: the maps (a directory of storey map's, or one map_server map) to a scene
// script of walls, doorways, floors and obstacles, with the stairs and ramps of the run's stereo
// frames (--run); the script must load before it is written.
#include <fmt/format.h>

#include <cstdio>
#include <memory>

#include "../command.hpp"
#include "storey/core/dataset.hpp"
#include "storey/core/file_io.hpp"
#include "storey/core/level_maps.hpp"
#include "storey/core/progress.hpp"
#include "storey/script/format.hpp"
#include "storey/script/scene.hpp"
#include "storey/semantics/building.hpp"
#include "storey/semantics/flights.hpp"
#include "storey/semantics/options.hpp"

namespace storey::cli {
namespace {

namespace fs = std::filesystem;

struct ExtractArgs {
  std::string input, output, debug_dir, config, run_dir, classifier;
  bool print_config = false;
};

// The maps at `input`: storey map's directory, or one map_server map as level "0".
std::optional<MultiLevelMap> read_maps(const std::string& input, const MapReadOptions& options,
                                       DiagnosticList& diagnostics) {
  std::error_code ec;
  if (fs::is_directory(input, ec)) return read_multi_level_map(input, diagnostics, options);
  std::optional<OccupancyGrid> grid = read_map(input, diagnostics, options);
  if (!grid) return std::nullopt;
  MultiLevelMap maps;
  LevelMap level;
  level.id = "0";
  level.grid = std::move(*grid);
  maps.levels.push_back(std::move(level));
  return maps;
}

// Adds the stairs and ramps of the run's stereo frames, placed by the maps' trajectory; false,
// the error printed, when the run cannot give them.
bool add_run_flights(const ExtractArgs& args, const Dataset* run, const MultiLevelMap& maps,
                     const semantics::ExtractionOptions& options, semantics::Building* building,
                     DiagnosticList& diagnostics) {
  if (run->stereo.empty())
    return fail(args.run_dir, "has no stereo frames: no stairs or ramps can be found"), false;
  const std::optional<semantics::GroundClassifier> model = ground_classifier(args.classifier);
  if (!model) return false;
  semantics::FlightDetection detection;
  auto bar = std::make_unique<ProgressBar>("storey extract", ProgressBar::terminal_attached());
  const bool found =
      semantics::detect_flights(args.run_dir, *run, maps, *model, options.flights, &detection,
                                diagnostics, [&](double f) { bar->update("stereo frames", f); });
  bar.reset();
  if (!found) return report(diagnostics), false;
  semantics::add_flights(building, std::move(detection.flights), options);
  return true;
}

// kInputError, the reason printed, when the script or a debug image would be written over one of
// the files extract reads: the maps, the run's files, the classifier, the settings.
int refuse_overwriting_inputs(const ExtractArgs& args, const Dataset* run) {
  std::vector<fs::path> inputs = map_input_files(args.input);
  for (const std::string& file : {args.config, args.classifier}) {
    if (!file.empty()) inputs.emplace_back(file);
  }
  if (run != nullptr) {
    const std::vector<fs::path> run_files = dataset_input_files(args.run_dir, *run);
    inputs.insert(inputs.end(), run_files.begin(), run_files.end());
  }
  if (const int refused = refuse_destroying_inputs(args.output, OutputKind::kFile, inputs))
    return refused;
  if (args.debug_dir.empty()) return 0;
  for (const fs::path& input : inputs) {
    // The debug images are level_ID_STEP.png in --debug-dir.
    if (input.filename().string().starts_with("level_") &&
        refuse_destroying_inputs(fs::path(args.debug_dir) / input.filename(), OutputKind::kFile,
                                 {input}) != 0)
      return kInputError;
  }
  return 0;
}

int run_extract(const ExtractArgs& args, const semantics::ExtractionOptions& options) {
  if (args.input.empty() || args.output.empty())
    return usage_error("extract", "INPUT and -o are required");
  DiagnosticList diagnostics;
  std::error_code ec;
  if (!args.run_dir.empty() && fs::is_regular_file(args.input, ec))
    return fail(args.input,
                "--run needs storey map's output directory (the run's trajectory), not one map");
  MapReadOptions limits;
  limits.max_pixels = static_cast<std::uint64_t>(options.max_map_megapixels * 1e6);
  const std::optional<MultiLevelMap> maps = read_maps(args.input, limits, diagnostics);
  if (!maps) return report(diagnostics);
  std::optional<Dataset> run;
  if (!args.run_dir.empty()) {
    run = read_dataset(args.run_dir, diagnostics);
    if (!run) return report(diagnostics);
  }
  if (const int refused = refuse_overwriting_inputs(args, run ? &*run : nullptr)) return refused;
  std::vector<std::string> image_errors;
  const auto debug = [&](const std::string& level, const semantics::WallDebugImages& images) {
    for (const auto& [name, image] : images.steps()) {
      const fs::path file = fs::path(args.debug_dir) / fmt::format("level_{}_{}.png", level, name);
      if (std::string why; !write_png(file, *image, &why))
        image_errors.push_back(file.string() + ": " + why);
    }
  };
  if (!args.debug_dir.empty()) {
    fs::create_directories(args.debug_dir, ec);
    if (ec) return fail(args.debug_dir, "cannot create the directory: " + ec.message());
  }
  semantics::Building building = semantics::extract_building(
      *maps, options,
      args.debug_dir.empty()
          ? std::function<void(const std::string&, const semantics::WallDebugImages&)>()
          : debug);
  for (const std::string& e : image_errors)
    std::fprintf(stderr, "%s: error: %s\n", args.debug_dir.c_str(), e.c_str());
  if (!args.run_dir.empty() &&
      !add_run_flights(args, &*run, *maps, options, &building, diagnostics))
    return kInputError;
  std::size_t walls = 0, doors = 0, obstacles = 0, floors = 0;
  for (const semantics::LevelStructures& l : building.levels) {
    walls += l.walls.walls.size();
    doors += l.walls.doorways.size();
    obstacles += l.obstacles.size();
    floors += l.floors.size();
    if (l.walls.walls.empty())
      diagnostics.warning({args.input, 0, 0}, fmt::format("level {} has no walls", l.map_id));
  }
  if (walls == 0 && floors == 0)
    return fail(args.input,
                "no level holds a wall or a floor: the maps show no free space and no wall");
  const std::string text =
      semantics::format_building_scene(building, "building extracted from " + args.input);
  // The script is checked as the compiler will read it, in the layout storey fmt gives.
  std::optional<std::string> formatted = script::format_script(text, args.output, diagnostics);
  if (formatted) script::load_scene_from_string(*formatted, args.output, {}, diagnostics);
  if (!formatted || diagnostics.has_errors()) {
    report(diagnostics);
    std::fprintf(stderr, "%s: error: the extracted script does not load (a bug: please report)\n",
                 args.output.c_str());
    return 1;
  }
  std::string why;
  if (!write_file_atomically(args.output, *formatted, &why)) return fail(args.output, why);
  report(diagnostics);
  std::size_t stairs = 0, ramps = 0;
  for (const semantics::Flight& f : building.flights) (f.kind == "stairs" ? stairs : ramps)++;
  std::fprintf(stderr,
               "extracted %zu level(s): %zu walls, %zu doorways, %zu floors, %zu obstacles, %zu "
               "stairs, %zu ramps\n",
               building.levels.size(), walls, doors, floors, obstacles, stairs, ramps);
  return image_errors.empty() ? 0 : kInputError;
}

}  // namespace

void add_extract_command(CLI::App& app, CommandList& commands) {
  auto args = std::make_shared<ExtractArgs>();
  CLI::App* extractor = app.add_subcommand(
      "extract",
      "Semantic extraction: walls, doors, floors and obstacles of maps, as a scene script");
  extractor->add_option("INPUT", args->input,
                        "storey map's output directory, or one map_server map (.yaml)");
  extractor->add_option("-o,--output", args->output, "the scene script to write (building.scene)");
  extractor->add_option("--debug-dir", args->debug_dir,
                        "write each level's five wall extraction steps there as PNG images");
  extractor->add_option("--run", args->run_dir,
                        "the dataset the maps were made from: stairs and ramps from its stereo "
                        "frames");
  extractor->add_option("--classifier", args->classifier,
                        "a stairs and ramps model (storey train ground-classifier) instead of "
                        "the built-in one");
  extractor->add_option("--config", args->config,
                        "YAML file of extraction settings (see --print-config)");
  extractor->add_flag("--print-config", args->print_config,
                      "print the effective settings and exit");
  commands.push_back(
      {extractor, [args] {
         semantics::ExtractionOptions options;
         if (!args->config.empty()) {
           DiagnosticList diagnostics;
           if (!semantics::read_extraction_options(args->config, &options, diagnostics))
             return report(diagnostics);
         }
         if (args->print_config) {
           std::fputs(semantics::format_extraction_options(options).c_str(), stdout);
           return 0;
         }
         return run_extract(*args, options);
       }});
}

}  // namespace storey::cli
