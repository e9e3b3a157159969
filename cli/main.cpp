// The `storey` command: one subcommand per stage. Only here do diagnostics become text and
// exit statuses (0 success, 2 an error in the input, 1 `fmt --check` found unformatted files).
#include <fmt/format.h>
#include <CLI/CLI.hpp>

#include <cmath>
#include <cstdio>
#include <iostream>
#include <opencv2/imgcodecs.hpp>

#include "config.hpp"
#include "storey/core/file_io.hpp"
#include "storey/core/progress.hpp"
#include "storey/renderer/walkthrough.hpp"
#include "storey/script/compile.hpp"
#include "storey/script/export.hpp"
#include "storey/script/format.hpp"
#include "storey/script/scene.hpp"
#include "storey/script/schema.hpp"
#include "storey/semantics/building.hpp"
#include "storey/semantics/evaluation.hpp"
#include "storey/semantics/options.hpp"
#include "storey/sim/simulate.hpp"
#include "storey/slam/evaluation.hpp"
#include "storey/slam/level_maps.hpp"
#include "storey/slam/mapping.hpp"
#include "storey/slam/options.hpp"
#include "train.hpp"

namespace {

constexpr int kInputError = 2;
constexpr double kDegreesPerRadian = 180.0 / 3.14159265358979323846;

int report(const storey::DiagnosticList& diagnostics) {
  std::fputs(diagnostics.to_string().c_str(), stderr);
  return diagnostics.has_errors() ? kInputError : 0;
}

int fail(const std::string& path, const std::string& message) {
  std::fprintf(stderr, "%s: error: %s\n", path.c_str(), message.c_str());
  return kInputError;
}

// The stairs and ramps model: the built-in one, or the file `path` (--classifier); nullopt,
// the error printed, when that file is no model.
std::optional<storey::semantics::GroundClassifier> ground_classifier(const std::string& path) {
  if (path.empty()) return storey::semantics::GroundClassifier::builtin();
  std::string why;
  std::optional<storey::semantics::GroundClassifier> model =
      storey::semantics::GroundClassifier::read(path, &why);
  if (!model) fail(path, why);
  return model;
}

// Loads and compiles a script, with a progress bar on a terminal. The bar is gone (its line
// cleared) when this returns, before any diagnostic is printed.
std::optional<storey::script::GltfAsset> compile_script(const std::string& input,
                                                        const storey::cli::CompileConfig& config,
                                                        storey::DiagnosticList& diagnostics) {
  storey::ProgressBar bar("storey", storey::ProgressBar::terminal_attached());
  storey::script::LoadOptions load = config.load;
  load.progress = [&](double f) { bar.update("reading", f); };
  std::optional<storey::script::Scene> scene = storey::script::load_scene(input, load, diagnostics);
  if (!scene) return std::nullopt;
  storey::script::CompileOptions options = config.compile;
  options.progress = [&](double f) { bar.update("building", f); };
  return storey::script::compile_scene(*scene, options, diagnostics);
}

std::string default_text(const storey::script::ParamSpec& p) {
  if (!p.default_text.empty()) return p.default_text;
  return p.default_value ? p.default_value->to_source() : "none";
}

std::string range_text(const storey::script::ParamSpec& p) {
  using storey::script::ParamType;
  if (p.type == ParamType::kEnum) {
    std::string out;
    for (const std::string& c : p.choices) out += (out.empty() ? "" : ", ") + c;
    return out;
  }
  if (p.type == ParamType::kReference) {
    std::string out;
    for (const std::string& c : p.reference_kinds) out += (out.empty() ? "a " : " or ") + c;
    return out;
  }
  if (p.min < -1e299 && p.max > 1e299) return "";
  const bool angle = p.type == ParamType::kAngle;
  const double f = angle ? kDegreesPerRadian : 1.0;
  const char* unit = p.type == ParamType::kLength || p.type == ParamType::kPoint2 ||
                             p.type == ParamType::kPoint3 || p.type == ParamType::kSize2 ||
                             p.type == ParamType::kSize3 || p.type == ParamType::kPolygon ||
                             p.type == ParamType::kPolygons || p.type == ParamType::kPoints
                         ? " m"
                         : (angle ? " deg" : "");
  auto number = [](double v) {
    return v == std::floor(v) && std::fabs(v) < 1e15 ? fmt::format("{}", static_cast<long long>(v))
                                                     : fmt::format("{:g}", v);
  };
  return fmt::format("{} .. {}{}", number(p.min * f), number(p.max * f), unit);
}

// The parameter tables of docs/scene-language.md.
void print_kinds_markdown() {
  for (const storey::script::KindSpec& kind : storey::script::element_kinds()) {
    std::printf(
        "### %s\n\n%s\n\n| parameter | type | default | valid | meaning |\n|---|---|---|---|---|\n",
        kind.name.c_str(), kind.doc.c_str());
    for (const storey::script::ParamSpec& p : kind.params) {
      std::printf("| `%s` | %s | %s | %s | %s |\n", p.name.c_str(),
                  storey::script::param_type_name(p.type), default_text(p).c_str(),
                  range_text(p).c_str(), p.doc.c_str());
    }
    std::printf("\n");
  }
}

void print_kinds() {
  for (const storey::script::KindSpec& kind : storey::script::element_kinds()) {
    std::printf("%s (%s): %s\n", kind.name.c_str(), kind.category.c_str(), kind.doc.c_str());
    for (const storey::script::ParamSpec& p : kind.params) {
      std::string def = p.default_text;
      if (def.empty() && p.default_value) def = p.default_value->to_source();
      std::printf("  %-16s %-16s %-14s %s\n", p.name.c_str(),
                  storey::script::param_type_name(p.type), def.c_str(), p.doc.c_str());
    }
  }
}

}  // namespace

int run_render(storey::renderer::WalkthroughRequest request, const std::string& input,
               const std::string& size, const std::string& frames, const std::string& egl,
               const std::string& interpolation, const std::string& output,
               const std::string& video, bool unlit, bool no_color) {
  request.input = input;
  int width = 0, height = 0;
  char tail = 0;
  if (std::sscanf(size.c_str(), "%dx%d%c", &width, &height, &tail) != 2 || width < 1 ||
      height < 1 || width > 16384 || height > 16384)
    return fail(size, "--size must be WxH with each side in 1..16384, e.g. 1280x720");
  request.render.width = width;
  request.render.height = height;
  if (!frames.empty()) {
    unsigned long long first = 0, last = 0;
    if (std::sscanf(frames.c_str(), "%llu:%llu%c", &first, &last, &tail) != 2 || first > last)
      return fail(frames, "--frames must be FIRST:LAST with FIRST <= LAST, e.g. 0:99");
    request.frames = {static_cast<std::size_t>(first), static_cast<std::size_t>(last)};
  }
  storey::renderer::parse_egl_platform(egl, &request.egl.platform);
  request.interpolation = interpolation == "linear"
                              ? storey::renderer::PathInterpolation::kAsAuthored
                              : storey::renderer::PathInterpolation::kSmooth;
  if (unlit) request.render.shading = storey::renderer::Shading::kUnlit;
  request.output.directory = output;
  request.output.video = video;
  request.output.color = !no_color;
  if (output.empty() && video.empty())
    return fail(input, "nothing to write: give -o DIR for images or --video FILE.mp4");
  if (!video.empty() && std::filesystem::path(video).extension() != ".mp4")
    return fail(video, "the video must be an .mp4 file");
  auto bar = std::make_unique<storey::ProgressBar>("storey render",
                                                   storey::ProgressBar::terminal_attached());
  request.progress = [&](double f) { bar->update("frames", f); };
  storey::DiagnosticList diagnostics;
  storey::renderer::WalkthroughReport result;
  const bool ok = storey::renderer::render_walkthrough(request, &result, diagnostics);
  bar.reset();  // the bar's line is cleared before anything is printed
  if (!ok) return report(diagnostics);
  report(diagnostics);  // warnings
  std::fprintf(stderr, "rendered %zu of %zu frames at %dx%d in %.2f s (%.1f frames/s) on %s\n",
               result.frames, result.total_frames, width, height, result.seconds,
               result.seconds > 0 ? result.frames / result.seconds : 0.0, result.device.c_str());
  return 0;
}

// An image as a PNG file, written whole or not at all.
bool write_png(const std::filesystem::path& file, const cv::Mat& image, std::string* why) {
  std::vector<unsigned char> png;
  *why = "cannot encode the image";
  return !image.empty() && cv::imencode(".png", image, png) &&
         storey::write_file_atomically(
             file, std::string_view(reinterpret_cast<const char*>(png.data()), png.size()), why);
}

// storey extract: the maps (a directory of storey map's, or one map_server map) to a scene
// script that must load before it is written.
int run_extract(const std::string& input, const std::string& output, const std::string& debug_dir,
                const std::string& run_dir, const std::string& classifier_path,
                const storey::semantics::ExtractionOptions& options) {
  namespace fs = std::filesystem;
  if (input.empty() || output.empty()) {
    std::fprintf(stderr, "storey extract: error: INPUT and -o are required\n");
    return kInputError;
  }
  storey::DiagnosticList diagnostics;
  std::error_code ec;
  storey::slam::MultiLevelMap maps;
  if (!run_dir.empty() && fs::is_regular_file(input, ec))
    return fail(input,
                "--run needs storey map's output directory (the run's trajectory), not one map");
  if (fs::is_directory(input, ec)) {
    std::optional<storey::slam::MultiLevelMap> read =
        storey::slam::read_multi_level_map(input, diagnostics);
    if (!read) return report(diagnostics);
    maps = std::move(*read);
  } else {
    std::optional<storey::OccupancyGrid> grid = storey::read_map(input, diagnostics);
    if (!grid) return report(diagnostics);
    storey::slam::LevelMap level;
    level.id = "0";
    level.grid = std::move(*grid);
    maps.levels.push_back(std::move(level));
  }
  std::vector<std::string> image_errors;
  const auto debug = [&](const std::string& level,
                         const storey::semantics::WallDebugImages& images) {
    for (const auto& [name, image] : images.steps()) {
      const fs::path file = fs::path(debug_dir) / fmt::format("level_{}_{}.png", level, name);
      if (std::string why; !write_png(file, *image, &why))
        image_errors.push_back(file.string() + ": " + why);
    }
  };
  if (!debug_dir.empty()) {
    fs::create_directories(debug_dir, ec);
    if (ec) return fail(debug_dir, "cannot create the directory: " + ec.message());
  }
  storey::semantics::Building building = storey::semantics::extract_building(
      maps, options,
      debug_dir.empty()
          ? std::function<void(const std::string&, const storey::semantics::WallDebugImages&)>()
          : debug);
  for (const std::string& e : image_errors)
    std::fprintf(stderr, "%s: error: %s\n", debug_dir.c_str(), e.c_str());
  if (!run_dir.empty()) {
    // Stairs and ramps from the run's stereo frames, placed by the maps' trajectory.
    const std::optional<storey::Dataset> run = storey::read_dataset(run_dir, diagnostics);
    if (!run) return report(diagnostics);
    if (run->stereo.empty())
      return fail(run_dir, "has no stereo frames: no stairs or ramps can be found");
    const std::optional<storey::semantics::GroundClassifier> model =
        ground_classifier(classifier_path);
    if (!model) return kInputError;
    storey::semantics::FlightDetection detection;
    std::string why;
    auto bar = std::make_unique<storey::ProgressBar>("storey extract",
                                                     storey::ProgressBar::terminal_attached());
    const bool found =
        storey::semantics::detect_flights(run_dir, *run, maps, *model, {}, &detection, &why,
                                          [&](double f) { bar->update("stereo frames", f); });
    bar.reset();
    if (!found) return fail(run_dir, why);
    storey::semantics::add_flights(&building, std::move(detection.flights));
  }
  std::size_t walls = 0, doors = 0, obstacles = 0, floors = 0;
  for (const storey::semantics::LevelStructures& l : building.levels) {
    walls += l.walls.walls.size();
    doors += l.walls.doorways.size();
    obstacles += l.obstacles.size();
    floors += l.floors.size();
    if (l.walls.walls.empty())
      diagnostics.warning({input, 0, 0}, fmt::format("level {} has no walls", l.map_id));
  }
  if (walls == 0 && floors == 0)
    return fail(input, "no level holds a wall or a floor: the maps show no free space and no wall");
  const std::string text =
      storey::semantics::format_building_scene(building, "building extracted from " + input);
  // The script is checked as the compiler will read it, in the layout storey fmt gives.
  std::optional<std::string> formatted = storey::script::format_script(text, output, diagnostics);
  if (formatted) storey::script::load_scene_from_string(*formatted, output, {}, diagnostics);
  if (!formatted || diagnostics.has_errors()) {
    report(diagnostics);
    std::fprintf(stderr, "%s: error: the extracted script does not load (a bug: please report)\n",
                 output.c_str());
    return 1;
  }
  std::string why;
  if (!storey::write_file_atomically(output, *formatted, &why)) return fail(output, why);
  report(diagnostics);
  std::size_t stairs = 0, ramps = 0;
  for (const storey::semantics::Flight& f : building.flights)
    (f.kind == "stairs" ? stairs : ramps)++;
  std::fprintf(stderr,
               "extracted %zu level(s): %zu walls, %zu doorways, %zu floors, %zu obstacles, %zu "
               "stairs, %zu ramps\n",
               building.levels.size(), walls, doors, floors, obstacles, stairs, ramps);
  return image_errors.empty() ? 0 : kInputError;
}

// storey eval semantics: recall and precision by length of the walls, their ends, the doorways.
int run_eval_semantics(const std::string& truth, const std::string& maps_dir,
                       const std::string& scene_path, const std::string& debug_dir,
                       const std::string& classifier_path) {
  if (truth.empty() || maps_dir.empty() || scene_path.empty()) {
    std::fprintf(stderr,
                 "storey eval semantics: error: --truth, --maps and --scene are required\n");
    return kInputError;
  }
  storey::DiagnosticList diagnostics;
  const std::optional<storey::Dataset> run = storey::read_dataset(truth, diagnostics);
  if (!run) return report(diagnostics);
  if (run->truth.empty()) return fail(truth, "has no truth/poses.csv (not a simulated run)");
  const std::filesystem::path world = std::filesystem::path(truth) / "truth" / "world.scene";
  const std::optional<storey::script::Scene> truth_scene =
      storey::script::load_scene(world, {}, diagnostics);
  const std::optional<storey::script::Scene> extracted =
      storey::script::load_scene(scene_path, {}, diagnostics);
  const std::optional<storey::slam::MultiLevelMap> maps =
      storey::slam::read_multi_level_map(maps_dir, diagnostics);
  if (!truth_scene || !extracted || !maps) return report(diagnostics);
  storey::semantics::SemanticEvaluationOptions options;
  options.laser_height = run->calibration.laser_to_robot.z;
  std::vector<storey::semantics::SemanticEvaluationImage> images;
  const storey::semantics::SemanticErrors e = storey::semantics::evaluate_semantics(
      *extracted, *truth_scene, *maps, run->truth, options, debug_dir.empty() ? nullptr : &images);
  if (!debug_dir.empty()) {
    std::error_code ec;
    std::filesystem::create_directories(debug_dir, ec);
    if (ec) return fail(debug_dir, "cannot create the directory: " + ec.message());
    for (const storey::semantics::SemanticEvaluationImage& i : images) {
      const std::filesystem::path file =
          std::filesystem::path(debug_dir) / ("level_" + i.level + "_eval.png");
      if (std::string why; !write_png(file, i.image, &why)) return fail(file.string(), why);
    }
  }
  std::printf("maps aligned to the truth within %.3f m rms (one fit for all levels)\n",
              e.alignment_rmse);
  std::printf("%-6s %-12s %8s %12s %12s %9s %14s %12s %10s\n", "level", "truth level", "fit m",
              "truth seen m", "recalled m", "recall", "extracted m", "matched m", "precision");
  for (const storey::semantics::LevelSemanticErrors& l : e.per_level)
    std::printf("%-6s %-12s %8.3f %12.2f %12.2f %8.1f%% %14.2f %12.2f %9.1f%%\n", l.level.c_str(),
                l.truth_level.c_str(), l.alignment_rmse, l.truth_seen_length, l.recalled_length,
                100.0 * l.recalled_length / std::max(l.truth_seen_length, 1e-9), l.extracted_length,
                l.precise_length, 100.0 * l.precise_length / std::max(l.extracted_length, 1e-9));
  std::printf("walls: recall %.1f%%, precision %.1f%% by length (within %.0f cm and %.0f deg)\n",
              100.0 * e.recall(), 100.0 * e.precision(), 100.0 * options.distance,
              options.angle_deg);
  std::printf("wall ends: %zu within 0.5 m of a truth wall's end, %.3f m from it on average\n",
              e.endpoints, e.endpoint_error_mean);
  std::printf("doorways: %zu of %zu seen found (within %.1f m), centres %.3f m off on average\n",
              e.doors_found, e.truth_doors_seen, options.door_distance, e.door_centre_error_mean);
  std::printf("stairs and ramps: %zu in the world, %zu extracted\n", e.flights.size(),
              e.extracted_flights);
  for (const storey::semantics::FlightMatch& f : e.flights) {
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
  // The classifier on the run's stereo frames against the world.
  if (run->stereo.empty()) {
    std::printf("classifier: the run has no stereo frames\n");
    return 0;
  }
  const std::optional<storey::semantics::GroundClassifier> model =
      ground_classifier(classifier_path);
  if (!model) return kInputError;
  std::string why;
  storey::semantics::RunGroundFrames frames;
  if (!storey::semantics::read_ground_frames(truth, *run, model->profile_options(), &*truth_scene,
                                             {}, &frames, &why))
    return fail(truth, why);
  std::vector<storey::semantics::GroundFrame> classified;
  for (std::size_t i = 0; i < frames.features.size(); ++i)
    classified.push_back({frames.timestamps[i], model->classify(frames.features[i])});
  const std::vector<storey::semantics::GroundClass> fused = storey::semantics::fuse_ground_classes(
      classified, run->imu, run->odometry, storey::semantics::GroundFusionOptions{});
  storey::semantics::ConfusionMatrix per_frame, after_fusion;
  std::size_t across = 0;
  for (std::size_t i = 0; i < classified.size(); ++i) {
    if (!frames.truth[i]) {
      ++across;
      continue;
    }
    per_frame.add(*frames.truth[i], storey::semantics::most_likely(classified[i].probabilities));
    after_fusion.add(*frames.truth[i], fused[i]);
  }
  std::printf("classifier, per frame (%zu frames looking across a flight not scored):\n%s", across,
              per_frame.to_text().c_str());
  std::printf("classifier, fused over frames and filtered by the IMU:\n%s",
              after_fusion.to_text().c_str());
  return 0;
}

int run(int argc, char** argv);

int main(int argc, char** argv) {
  try {
    return run(argc, argv);
  } catch (const std::bad_alloc&) {
    std::fprintf(stderr, "storey: error: out of memory\n");
  } catch (const std::exception& e) {
    std::fprintf(stderr, "storey: error: %s\n", e.what());
  }
  return 1;
}

int run(int argc, char** argv) {
  CLI::App app{
      "storey: robot recordings to multi-level semantic 3D building models (scene scripts, glTF)"};
  app.set_version_flag("--version", std::string("storey ") + STOREY_VERSION);
  app.require_subcommand(1);

  std::string compile_input, compile_output, layout_name = "elements";
  CLI::App* compile =
      app.add_subcommand("compile", "Compile a scene script into glTF 2.0 (.glb or .gltf + .bin)");
  compile->add_option("FILE", compile_input, "scene script");
  compile->add_option("-o,--output", compile_output,
                      "output .glb or .gltf (default: FILE with .glb)");
  std::string config_file;
  bool print_config = false;
  compile->add_option("--config", config_file, "YAML file of compile options (see --print-config)");
  compile->add_flag("--print-config", print_config, "print the effective options as YAML and exit");
  CLI::Option* layout_option =
      compile
          ->add_option(
              "--layout", layout_name,
              "elements: a mesh per element (shared when identical); merged: one mesh per level, "
              "a primitive per material")
          ->check(CLI::IsMember({"elements", "merged"}));

  std::string check_input;
  CLI::App* check =
      app.add_subcommand("check", "Check a scene script and print its diagnostics; writes nothing");
  check->add_option("FILE", check_input, "scene script")->required();

  std::vector<std::string> fmt_inputs;
  bool fmt_in_place = false, fmt_check = false;
  CLI::App* format = app.add_subcommand("fmt", "Print scene scripts in the canonical layout");
  format->add_option("FILE", fmt_inputs, "scene scripts")->required();
  format->add_flag("-i,--in-place", fmt_in_place, "rewrite the files instead of printing them");
  format->add_flag("--check", fmt_check, "print nothing; exit 1 if a file is not formatted");

  std::string export_input, export_output;
  CLI::App* exporter =
      app.add_subcommand("export", "Export a scene script or a .glb to OBJ, Collada, STL or PLY");
  exporter->add_option("FILE", export_input, "scene script or .glb")->required();
  exporter->add_option("-o,--output", export_output, "output .obj, .dae, .stl or .ply")->required();

  bool kinds_markdown = false;
  CLI::App* kinds = app.add_subcommand("kinds", "List the element kinds and their parameters");
  kinds->add_flag("--markdown", kinds_markdown,
                  "print the parameter tables of docs/scene-language.md");

  storey::renderer::WalkthroughRequest render_request;
  std::string render_input, render_size = "1280x720", render_frames, render_egl = "auto",
                            render_interpolation = "smooth", render_output, render_video;
  bool render_unlit = false, render_no_color = false;
  CLI::App* render = app.add_subcommand(
      "render", "Render a .glb, .gltf or scene script off-screen: images, depth, labels, video");
  render->add_option("FILE", render_input, ".glb, .gltf or scene script")->required();
  render->add_option("--view", render_request.view, "a view (glTF camera) by name");
  render->add_option("--path", render_request.path, "a path (camera animation) by name");
  render->add_option("--trajectory", render_request.trajectory,
                     "trajectory file: 'timestamp x y z yaw pitch roll' lines (s, m, deg)");
  render->add_option("--compare", render_request.compare,
                     "side by side: lines 'IMAGE x y z yaw pitch roll'; writes real | rendered");
  render->add_option("--size", render_size, "image size WxH")->capture_default_str();
  render->add_option("-o,--output", render_output, "directory for the frames");
  render->add_option("--video", render_video, "MP4 video (H.264, yuv420p)");
  render->add_flag("--depth", render_request.output.depth,
                   "depth images: 16-bit PNG in mm and float TIFF in m");
  render->add_flag("--labels", render_request.output.labels,
                   "label images: a colour per element kind (legend in labels.json)");
  render->add_flag("--no-color", render_no_color,
                   "write no colour PNGs (only depth, labels or video)");
  render->add_option("--frames", render_frames, "frames FIRST:LAST of the walkthrough, inclusive");
  render->add_option("--fps", render_request.fps, "frame rate of paths and trajectories")
      ->check(CLI::Range(0.01, 1000.0));
  render
      ->add_option("--fov", render_request.fov,
                   "vertical field of view (deg) for trajectories and --compare")
      ->check(CLI::Range(1.0, 179.0))
      ->capture_default_str();
  render->add_flag("--unlit", render_unlit, "base colours only, no lighting");
  render->add_flag("--shadows", render_request.render.shadows, "sun shadows");
  render->add_option("--msaa", render_request.render.msaa, "samples per pixel for colour (1: off)")
      ->check(CLI::Range(1, 16))
      ->capture_default_str();
  render->add_option("--egl", render_egl, "EGL platform: auto, surfaceless (Mesa) or device")
      ->check(CLI::IsMember({"auto", "surfaceless", "device"}))
      ->capture_default_str();
  render
      ->add_option("--interpolation", render_interpolation,
                   "smooth (C1 spline through the keys) or linear (as the glTF says)")
      ->check(CLI::IsMember({"smooth", "linear"}))
      ->capture_default_str();
  render
      ->add_option("--threads", render_request.output.threads,
                   "image encoding threads (0: cores - 1)")
      ->check(CLI::Range(0, 256));

  storey::sim::SimulateRequest sim_request;
  std::string sim_world, sim_output, sim_config;
  bool sim_no_stereo = false, sim_print_config = false;
  CLI::App* simulate = app.add_subcommand(
      "simulate", "Drive a robot through a world along a path and write the dataset it records");
  simulate->add_option("WORLD", sim_world, "the world, a scene script");
  simulate->add_option("--path", sim_request.path, "a navigate path of the world");
  simulate->add_option("-o,--output", sim_output, "the dataset directory");
  simulate->add_option("--seed", sim_request.seed, "seed of every random draw")
      ->capture_default_str();
  simulate->add_option("--config", sim_config, "YAML file of robot and sensor settings");
  simulate->add_flag("--print-config", sim_print_config, "print the effective settings and exit");
  simulate->add_flag("--no-stereo", sim_no_stereo, "no stereo camera (no rendering)");
  simulate
      ->add_option("--egl", render_egl, "EGL platform for the camera: auto, surfaceless, device")
      ->check(CLI::IsMember({"auto", "surfaceless", "device"}));

  std::string extract_input, extract_output, extract_debug;
  CLI::App* extractor = app.add_subcommand(
      "extract",
      "Semantic extraction: walls, doors, floors and obstacles of maps, as a scene script");
  extractor->add_option("INPUT", extract_input,
                        "storey map's output directory, or one map_server map (.yaml)");
  extractor->add_option("-o,--output", extract_output,
                        "the scene script to write (building.scene)");
  extractor->add_option("--debug-dir", extract_debug,
                        "write each level's five wall extraction steps there as PNG images");
  std::string extract_config, extract_run, extract_classifier;
  bool extract_print_config = false;
  extractor->add_option("--run", extract_run,
                        "the dataset the maps were made from: stairs and ramps from its stereo "
                        "frames");
  extractor->add_option("--classifier", extract_classifier,
                        "a stairs and ramps model (storey train ground-classifier) instead of "
                        "the built-in one");
  extractor->add_option("--config", extract_config,
                        "YAML file of extraction settings (see --print-config)");
  extractor->add_flag("--print-config", extract_print_config,
                      "print the effective settings and exit");

  storey::cli::TrainRequest train_request;
  CLI::App* trainer = app.add_subcommand("train", "Train a classifier on simulated worlds");
  trainer->require_subcommand(1);
  CLI::App* train_ground = trainer->add_subcommand(
      "ground-classifier",
      "The stairs and ramps classifier: simulate generated worlds, train, measure on held-out "
      "ones");
  train_ground->add_option("--work", train_request.work,
                           "directory of the worlds and their runs (kept, and reused)");
  train_ground->add_option("-o,--output", train_request.output, "the model file to write (.yml)");
  train_ground->add_option("--worlds", train_request.worlds, "training worlds (seeds 1..N)")
      ->check(CLI::Range(1, 100000))
      ->capture_default_str();
  train_ground->add_option("--held-out", train_request.held_out, "held-out worlds")
      ->check(CLI::Range(0, 100000))
      ->capture_default_str();
  train_ground
      ->add_option("--held-out-seed", train_request.held_out_seed,
                   "the first held-out world's seed")
      ->check(CLI::Range(1, 1000000))
      ->capture_default_str();
  train_ground->add_option("--hidden", train_request.hidden, "neurons of the hidden layer")
      ->check(CLI::Range(2, 1024))
      ->capture_default_str();
  train_ground->add_option("--iterations", train_request.iterations, "training iterations")
      ->check(CLI::Range(1, 1000000))
      ->capture_default_str();

  std::string map_input, map_output, map_config;
  bool map_print_config = false;
  storey::slam::MappingOptions map_options;
  CLI::App* mapper = app.add_subcommand(
      "map", "SLAM: the multi-level occupancy map and trajectory of a recording");
  mapper->add_option("INPUT", map_input,
                     "a dataset directory (storey simulate's) or a CARMEN log (one level)");
  mapper->add_option("-o,--output", map_output, "the map directory");
  mapper->add_option("--config", map_config, "YAML file of SLAM settings (see --print-config)");
  mapper->add_flag("--print-config", map_print_config, "print the effective settings and exit");
  double map_resolution = map_options.map_resolution;
  CLI::Option* map_resolution_option =
      mapper
          ->add_option("--resolution", map_resolution,
                       "m per cell of the written maps (over the settings' mapping.map_resolution)")
          ->check(CLI::Range(0.005, 1.0))
          ->capture_default_str();

  std::string eval_relations, eval_trajectory, eval_log;
  double eval_tolerance = 0.011;
  CLI::App* eval = app.add_subcommand("eval", "Measure a stage's output against ground truth");
  eval->require_subcommand(1);
  CLI::App* eval_slam = eval->add_subcommand(
      "slam", "Relative-pose errors of a trajectory (Kuemmerle et al. 2009) against relations");
  std::string eval_truth, eval_maps;
  eval_slam->add_option("--relations", eval_relations,
                        "relations file (t1 t2 dx dy dz roll pitch yaw)");
  eval_slam->add_option("--truth", eval_truth,
                        "a simulated dataset, whose truth/ is the reference");
  eval_slam->add_option("--maps", eval_maps, "storey map's output, measured against --truth");
  eval_slam->add_option("--trajectory", eval_trajectory, "trajectory: lines 'timestamp x y theta'");
  eval_slam->add_option("--log", eval_log,
                        "a CARMEN log whose odometry poses are the trajectory (the baseline)");
  eval_slam->add_option("--tolerance", eval_tolerance, "seconds within which times match")
      ->capture_default_str();

  CLI::App* eval_semantics = eval->add_subcommand(
      "semantics", "Walls and doorways of an extracted building against a simulated world");
  std::string sem_truth, sem_maps, sem_scene;
  eval_semantics->add_option("--truth", sem_truth,
                             "the simulated dataset (its truth/ holds the world and the poses)");
  eval_semantics->add_option("--maps", sem_maps, "the maps the building was extracted from");
  eval_semantics->add_option("--scene", sem_scene, "storey extract's scene script");
  std::string sem_debug;
  eval_semantics->add_option("--debug-dir", sem_debug,
                             "write an image a level there: matched and missed walls");
  std::string sem_classifier;
  eval_semantics->add_option("--classifier", sem_classifier,
                             "the stairs and ramps model to measure instead of the built-in one");

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    // --help and --version end here with status 0; a wrong command line is the user's error.
    return app.exit(e) == 0 ? 0 : kInputError;
  }

  if (*compile) {
    storey::cli::CompileConfig config;
    if (!config_file.empty()) {
      storey::DiagnosticList diagnostics;
      if (!storey::cli::read_config(config_file, &config, diagnostics)) return report(diagnostics);
    }
    if (layout_option->count() > 0) {  // the command line wins over the file
      config.compile.layout = layout_name == "merged" ? storey::script::GltfLayout::kMerged
                                                      : storey::script::GltfLayout::kElements;
    }
    if (print_config) {
      std::fputs(storey::cli::print_config(config).c_str(), stdout);
      return 0;
    }
    if (compile_input.empty()) {
      std::fprintf(stderr, "storey compile: error: FILE is required\n");
      return kInputError;
    }
    std::filesystem::path out = compile_output;
    if (out.empty()) out = std::filesystem::path(compile_input).replace_extension(".glb");
    if (out.extension() != ".glb" && out.extension() != ".gltf") {
      return fail(out.string(), "the output must end in .glb or .gltf");
    }
    storey::DiagnosticList diagnostics;
    const std::optional<storey::script::GltfAsset> asset =
        compile_script(compile_input, config, diagnostics);
    if (!asset) return report(diagnostics);
    report(diagnostics);  // warnings
    std::string error;
    if (!storey::script::write_gltf(*asset, out, &error)) return fail(out.string(), error);
    return 0;
  }
  if (*check) {
    storey::DiagnosticList diagnostics;
    compile_script(check_input, {}, diagnostics);  // building finds unreadable files too
    return report(diagnostics);
  }
  if (*format) {
    int status = 0;
    for (const std::string& input : fmt_inputs) {
      std::string error;
      std::optional<std::string> source = storey::read_file(input, &error);
      if (!source) {
        status = fail(input, error);
        continue;
      }
      storey::DiagnosticList diagnostics;
      std::optional<std::string> formatted =
          storey::script::format_script(*source, input, diagnostics);
      if (!formatted) {
        status = report(diagnostics);
        continue;
      }
      if (fmt_check) {
        if (*formatted != *source) {
          std::fprintf(stderr, "%s: not formatted\n", input.c_str());
          if (status == 0) status = 1;
        }
      } else if (fmt_in_place) {
        if (*formatted != *source && !storey::write_file_atomically(input, *formatted, &error)) {
          status = fail(input, error);
        }
      } else {
        std::fwrite(formatted->data(), 1, formatted->size(), stdout);
      }
    }
    return status;
  }
  if (*exporter) {
    std::string glb;
    const std::string input_ext = std::filesystem::path(export_input).extension().string();
    if (input_ext == ".glb" || input_ext == ".gltf") {
      std::string error;
      if (!std::filesystem::exists(export_input))
        return fail(export_input, "cannot open: no such file");
      if (!storey::script::export_gltf_file(export_input, export_output, &error))
        return fail(export_output, error);
      return 0;
    } else {
      storey::DiagnosticList diagnostics;
      const std::optional<storey::script::GltfAsset> asset =
          compile_script(export_input, {}, diagnostics);
      if (!asset) return report(diagnostics);
      glb = storey::script::encode_glb(*asset);
    }
    std::string error;
    if (!storey::script::export_mesh(glb, export_output, &error)) return fail(export_output, error);
    return 0;
  }
  if (*eval_semantics)
    return run_eval_semantics(sem_truth, sem_maps, sem_scene, sem_debug, sem_classifier);
  if (*eval_slam && !eval_truth.empty()) {
    storey::DiagnosticList diagnostics;
    if (eval_maps.empty()) {
      std::fprintf(stderr, "storey eval slam: error: --truth needs --maps\n");
      return kInputError;
    }
    const std::optional<storey::Dataset> run = storey::read_dataset(eval_truth, diagnostics);
    if (!run) return report(diagnostics);
    if (run->truth.empty()) return fail(eval_truth, "has no truth/poses.csv (not a simulated run)");
    const std::optional<storey::slam::MultiLevelMap> map =
        storey::slam::read_multi_level_map(eval_maps, diagnostics);
    if (!map) return report(diagnostics);
    const storey::slam::TruthErrors e = storey::slam::truth_errors(*map, run->truth);
    std::printf("levels found: %zu (truth: %zu)\n", e.levels, e.truth_levels);
    std::printf("%-6s %-12s %8s %10s %10s %11s %11s %10s\n", "level", "truth level", "poses",
                "ATE rmse m", "ATE max m", "RPE/1m m", "RPE/1m deg", "z error m");
    for (const storey::slam::LevelError& l : e.per_level)
      std::printf("%-6s %-12s %8zu %10.4f %10.4f %11.4f %11.3f %+10.4f\n", l.id.c_str(),
                  l.truth_level.c_str(), l.poses, l.ate_rmse, l.ate_max, l.rpe.translation_rmse,
                  l.rpe.rotation_rmse * kDegreesPerRadian, l.z_error);
    return 0;
  }
  if (*eval_slam) {
    storey::DiagnosticList diagnostics;
    if (eval_relations.empty()) {
      std::fprintf(stderr, "storey eval slam: error: give --relations, or --truth and --maps\n");
      return kInputError;
    }
    std::vector<storey::slam::Relation> relations;
    std::vector<storey::slam::TimedPose> trajectory;
    if ((eval_trajectory.empty()) == (eval_log.empty())) {
      std::fprintf(stderr, "storey eval slam: error: give one of --trajectory and --log\n");
      return kInputError;
    }
    if (!storey::slam::read_relations(eval_relations, &relations, diagnostics))
      return report(diagnostics);
    if (!eval_trajectory.empty()) {
      if (!storey::slam::read_trajectory_2d(eval_trajectory, &trajectory, diagnostics))
        return report(diagnostics);
    } else {
      storey::Dataset log;
      if (!storey::read_carmen_log(eval_log, &log, diagnostics)) return report(diagnostics);
      trajectory = storey::slam::odometry_trajectory(log);
    }
    report(diagnostics);  // warnings of the log reader
    const storey::slam::RelationErrors e =
        storey::slam::relation_errors(trajectory, relations, eval_tolerance);
    std::printf("relations evaluated: %zu of %zu\n", e.evaluated, e.total);
    std::printf("translation (m):     mean %.4f  std %.4f  median %.4f\n", e.translation_mean,
                e.translation_std, e.translation_median);
    std::printf("rotation (deg):      mean %.3f  std %.3f  median %.3f\n",
                e.rotation_mean * kDegreesPerRadian, e.rotation_std * kDegreesPerRadian,
                e.rotation_median * kDegreesPerRadian);
    if (e.evaluated == 0) {
      std::fprintf(stderr, "%s: error: no relation has both its times on poses of the trajectory\n",
                   eval_relations.c_str());
      return kInputError;
    }
    return 0;
  }
  if (*simulate) {
    storey::DiagnosticList diagnostics;
    if (!sim_config.empty() &&
        !storey::sim::read_sim_settings(sim_config, &sim_request.settings, diagnostics))
      return report(diagnostics);
    if (sim_print_config) {
      std::fputs(storey::sim::format_sim_settings(sim_request.settings).c_str(), stdout);
      return 0;
    }
    if (sim_world.empty() || sim_request.path.empty() || sim_output.empty()) {
      std::fprintf(stderr, "storey simulate: error: WORLD, --path and -o are required\n");
      return kInputError;
    }
    sim_request.world = sim_world;
    sim_request.output = sim_output;
    sim_request.stereo = !sim_no_stereo;
    storey::renderer::parse_egl_platform(render_egl, &sim_request.egl.platform);
    auto bar = std::make_unique<storey::ProgressBar>("storey simulate",
                                                     storey::ProgressBar::terminal_attached());
    sim_request.progress = [&](double f) { bar->update(f < 0.8 ? "driving" : "stereo", f); };
    storey::sim::SimulateReport result;
    const bool ok = storey::sim::simulate(sim_request, &result, diagnostics);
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
  if (*train_ground) {
    storey::renderer::parse_egl_platform(render_egl, &train_request.egl.platform);
    return storey::cli::run_train_ground_classifier(train_request);
  }
  if (*mapper) {
    storey::DiagnosticList diagnostics;
    if (!map_config.empty() &&
        !storey::slam::read_mapping_options(map_config, &map_options, diagnostics))
      return report(diagnostics);
    if (map_resolution_option->count() > 0) map_options.map_resolution = map_resolution;
    if (map_print_config) {
      std::fputs(storey::slam::format_mapping_options(map_options).c_str(), stdout);
      return 0;
    }
    if (map_input.empty() || map_output.empty()) {
      std::fprintf(stderr, "storey map: error: INPUT and -o are required\n");
      return kInputError;
    }
    std::optional<storey::Dataset> recording;
    std::error_code ec;
    if (std::filesystem::is_directory(map_input, ec)) {
      recording = storey::read_dataset(map_input, diagnostics);
    } else {
      storey::Dataset log;
      if (storey::read_carmen_log(map_input, &log, diagnostics)) recording = std::move(log);
    }
    if (!recording) return report(diagnostics);
    if (recording->name.empty()) recording->name = map_input;
    auto bar = std::make_unique<storey::ProgressBar>("storey map",
                                                     storey::ProgressBar::terminal_attached());
    storey::slam::MappingReport result;
    const std::optional<storey::slam::MultiLevelMap> map = storey::slam::map_recording(
        *recording, map_options, diagnostics, &result, [&](double f) { bar->update("scans", f); },
        std::filesystem::is_directory(map_input, ec) ? std::filesystem::path(map_input)
                                                     : std::filesystem::path());
    bar.reset();
    if (!map || !storey::slam::write_multi_level_map(*map, map_output, diagnostics))
      return report(diagnostics);
    report(diagnostics);
    for (const storey::slam::Transition& t : result.transitions)
      std::fprintf(stderr,
                   "transition %.1f-%.1f s: level %zu -> %zu, dz %+.3f m over %d stereo frames "
                   "(%d pairs by IMU and odometry)\n",
                   t.start, t.end, t.from_level, t.to_level, t.motion.translation().z(), t.frames,
                   t.fallback_pairs);
    std::fprintf(stderr,
                 "mapped %zu scans (%.0f s of data, %zu transitions) into %zu level(s): %zu "
                 "in the graphs, %zu submaps, %zu loop closures, in %.2f s (%.0fx real time)\n",
                 map->trajectory.size(), result.data_seconds, result.transitions.size(),
                 map->levels.size(), result.slam.scans, result.slam.submaps,
                 result.slam.loop_closures - result.slam.rejected_loop_closures,
                 result.wall_seconds, result.data_seconds / std::max(result.wall_seconds, 1e-9));
    return 0;
  }
  if (*extractor) {
    storey::semantics::ExtractionOptions options;
    if (!extract_config.empty()) {
      storey::DiagnosticList diagnostics;
      if (!storey::semantics::read_extraction_options(extract_config, &options, diagnostics))
        return report(diagnostics);
    }
    if (extract_print_config) {
      std::fputs(storey::semantics::format_extraction_options(options).c_str(), stdout);
      return 0;
    }
    return run_extract(extract_input, extract_output, extract_debug, extract_run,
                       extract_classifier, options);
  }
  if (*render) {
    return run_render(render_request, render_input, render_size, render_frames, render_egl,
                      render_interpolation, render_output, render_video, render_unlit,
                      render_no_color);
  }
  if (*kinds) {
    if (kinds_markdown) {
      print_kinds_markdown();
    } else {
      print_kinds();
    }
    return 0;
  }
  return 0;
}
