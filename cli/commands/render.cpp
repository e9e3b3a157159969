// storey render: a .glb, .gltf or scene script drawn off-screen from its views, along its paths
// or a trajectory, into images, depth, labels and video.
#include <cstdio>
#include <memory>

#include "../command.hpp"
#include "storey/core/progress.hpp"
#include "storey/renderer/walkthrough.hpp"

namespace storey::cli {
namespace {

struct RenderArgs {
  renderer::WalkthroughRequest request;
  std::string input, size = "1280x720", frames, egl = "auto", interpolation = "smooth", output,
                     video;
  bool unlit = false, no_color = false;
};

int run_render(RenderArgs args) {
  renderer::WalkthroughRequest& request = args.request;
  request.input = args.input;
  int width = 0, height = 0;
  char tail = 0;
  if (std::sscanf(args.size.c_str(), "%dx%d%c", &width, &height, &tail) != 2 || width < 1 ||
      height < 1 || width > 16384 || height > 16384)
    return fail(args.size, "--size must be WxH with each side in 1..16384, e.g. 1280x720");
  request.render.width = width;
  request.render.height = height;
  if (!args.frames.empty()) {
    unsigned long long first = 0, last = 0;
    if (std::sscanf(args.frames.c_str(), "%llu:%llu%c", &first, &last, &tail) != 2 || first > last)
      return fail(args.frames, "--frames must be FIRST:LAST with FIRST <= LAST, e.g. 0:99");
    request.frames = {static_cast<std::size_t>(first), static_cast<std::size_t>(last)};
  }
  renderer::parse_egl_platform(args.egl, &request.egl.platform);
  request.interpolation = args.interpolation == "linear" ? renderer::PathInterpolation::kAsAuthored
                                                         : renderer::PathInterpolation::kSmooth;
  if (args.unlit) request.render.shading = renderer::Shading::kUnlit;
  request.output.directory = args.output;
  request.output.video = args.video;
  request.output.color = !args.no_color;
  if (args.output.empty() && args.video.empty())
    return fail(args.input, "nothing to write: give -o DIR for images or --video FILE.mp4");
  if (!args.video.empty() && std::filesystem::path(args.video).extension() != ".mp4")
    return fail(args.video, "the video must be an .mp4 file");
  std::vector<std::filesystem::path> inputs = {args.input};
  if (!request.trajectory.empty()) inputs.emplace_back(request.trajectory);
  if (!request.compare.empty()) inputs.emplace_back(request.compare);
  if (!args.video.empty()) {
    if (const int refused = refuse_destroying_inputs(args.video, OutputKind::kFile, inputs))
      return refused;
  }
  if (!args.output.empty()) {
    // The frames' files in the directory (color_000000.png, ..., labels.json) must not be inputs.
    for (const std::filesystem::path& input : inputs) {
      const std::string name = input.filename().string();
      const bool frame_name = name == "labels.json" || name.starts_with("color_") ||
                              name.starts_with("depth_") || name.starts_with("labels_");
      if (frame_name && refuse_destroying_inputs(std::filesystem::path(args.output) / name,
                                                 OutputKind::kFile, {input}) != 0)
        return kInputError;
    }
  }
  auto bar = std::make_unique<ProgressBar>("storey render", ProgressBar::terminal_attached());
  request.progress = [&](double f) { bar->update("frames", f); };
  DiagnosticList diagnostics;
  renderer::WalkthroughReport result;
  const bool ok = renderer::render_walkthrough(request, &result, diagnostics);
  bar.reset();  // the bar's line is cleared before anything is printed
  if (!ok) return report(diagnostics);
  report(diagnostics);  // warnings
  std::fprintf(stderr, "rendered %zu of %zu frames at %dx%d in %.2f s (%.1f frames/s) on %s\n",
               result.frames, result.total_frames, width, height, result.seconds,
               result.seconds > 0 ? result.frames / result.seconds : 0.0, result.device.c_str());
  return 0;
}

}  // namespace

void add_render_command(CLI::App& app, CommandList& commands) {
  auto args = std::make_shared<RenderArgs>();
  renderer::WalkthroughRequest& request = args->request;
  CLI::App* render = app.add_subcommand(
      "render", "Render a .glb, .gltf or scene script off-screen: images, depth, labels, video");
  render->add_option("FILE", args->input, ".glb, .gltf or scene script")->required();
  render->add_option("--view", request.view, "a view (glTF camera) by name");
  render->add_option("--path", request.path, "a path (camera animation) by name");
  render->add_option("--trajectory", request.trajectory,
                     "trajectory file: 'timestamp x y z yaw pitch roll' lines (s, m, deg)");
  render->add_option("--compare", request.compare,
                     "side by side: lines 'IMAGE x y z yaw pitch roll'; writes real | rendered");
  render->add_option("--size", args->size, "image size WxH")->capture_default_str();
  render->add_option("-o,--output", args->output, "directory for the frames");
  render->add_option("--video", args->video, "MP4 video (H.264, yuv420p)");
  render->add_flag("--depth", request.output.depth,
                   "depth images: 16-bit PNG in mm and float TIFF in m");
  render->add_flag("--labels", request.output.labels,
                   "label images: a colour per element kind (legend in labels.json)");
  render->add_flag("--no-color", args->no_color,
                   "write no colour PNGs (only depth, labels or video)");
  render->add_option("--frames", args->frames, "frames FIRST:LAST of the walkthrough, inclusive");
  render->add_option("--fps", request.fps, "frame rate of paths and trajectories")
      ->check(finite_range(0.01, 1000.0));
  render
      ->add_option("--fov", request.fov,
                   "vertical field of view (deg) for trajectories and --compare")
      ->check(finite_range(1.0, 179.0))
      ->capture_default_str();
  render->add_flag("--allow-outside-uris", request.model.allow_outside_uris,
                   "let a .gltf's URIs name files outside its folder (absolute, '..', links)");
  render->add_flag("--unlit", args->unlit, "base colours only, no lighting");
  render->add_flag("--shadows", request.render.shadows, "sun shadows");
  render->add_option("--msaa", request.render.msaa, "samples per pixel for colour (1: off)")
      ->check(CLI::Range(1, 16))
      ->capture_default_str();
  render->add_option("--egl", args->egl, "EGL platform: auto, surfaceless (Mesa) or device")
      ->check(CLI::IsMember({"auto", "surfaceless", "device"}))
      ->capture_default_str();
  render
      ->add_option("--interpolation", args->interpolation,
                   "smooth (C1 spline through the keys) or linear (as the glTF says)")
      ->check(CLI::IsMember({"smooth", "linear"}))
      ->capture_default_str();
  render->add_option("--threads", request.output.threads, "image encoding threads (0: cores - 1)")
      ->check(CLI::Range(0, 256));
  commands.push_back({render, [args] { return run_render(*args); }});
}

}  // namespace storey::cli
