#include "storey/renderer/walkthrough.hpp"

#include <fmt/format.h>

#include <chrono>
#include <cmath>
#include <fstream>
#include <sstream>

#include "storey/core/angles.hpp"
#include "storey/core/file_io.hpp"
#include "storey/script/compile.hpp"
#include "storey/script/scene.hpp"

namespace storey::renderer {
namespace {

bool is_gltf(const std::filesystem::path& path) {
  std::string ext = path.extension().string();
  for (char& c : ext) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return ext == ".glb" || ext == ".gltf";
}

// Reads 'IMAGE x y z yaw pitch roll' lines.
bool read_compare_file(const std::filesystem::path& file, double fov, std::vector<Camera>* cameras,
                       std::vector<std::filesystem::path>* images, DiagnosticList& diagnostics) {
  const Eigen::Matrix4d to_gltf = z_up_to_gltf();
  const bool ok =
      for_each_line(file, diagnostics, [&](std::uint32_t number, const std::string& line) {
        std::istringstream fields(line.substr(0, line.find('#')));
        std::string image;
        if (!(fields >> image)) return true;
        double v[6];
        for (double& x : v)
          if (!(fields >> x) || !std::isfinite(x)) {
            diagnostics.error({file.string(), number, 1},
                              "expected 'IMAGE x y z yaw pitch roll' (m and degrees)");
            return false;
          }
        std::string extra;
        if (fields >> extra) {
          diagnostics.error({file.string(), number, 1},
                            fmt::format("unexpected '{}' after the pose", extra));
          return false;
        }
        std::filesystem::path path = image;
        if (path.is_relative()) path = file.parent_path() / path;
        if (!std::filesystem::is_regular_file(path)) {
          diagnostics.error({file.string(), number, 1},
                            fmt::format("image '{}' does not exist", path.string()));
          return false;
        }
        Eigen::Affine3d pose = Eigen::Affine3d::Identity();
        pose.translate(Eigen::Vector3d(v[0], v[1], v[2]));
        pose.rotate(script::robot_camera_orientation(
            v[3] * kRadiansPerDegree, v[4] * kRadiansPerDegree, v[5] * kRadiansPerDegree));
        Camera c;
        c.world = to_gltf * pose.matrix();
        c.yfov = fov * kRadiansPerDegree;
        cameras->push_back(c);
        images->push_back(path);
        return true;
      });
  if (!ok) return false;
  if (cameras->empty()) {
    diagnostics.error({file.string(), 0, 0}, "no image poses");
    return false;
  }
  return true;
}

}  // namespace

std::optional<Model> load_input(const std::filesystem::path& input, DiagnosticList& diagnostics,
                                const LoadModelOptions& options) {
  if (is_gltf(input)) return load_model(input, options, diagnostics);
  std::optional<script::Scene> scene = script::load_scene(input, {}, diagnostics);
  if (!scene) return std::nullopt;
  std::optional<script::GltfAsset> asset = script::compile_scene(*scene, {}, diagnostics);
  if (!asset) return std::nullopt;
  const std::string glb = script::encode_glb(*asset);
  return load_model_from_memory(glb, input.parent_path(), input.string(), options, diagnostics);
}

bool render_walkthrough(const WalkthroughRequest& request, WalkthroughReport* report,
                        DiagnosticList& diagnostics) {
  const int sources = !request.view.empty() + !request.path.empty() + !request.trajectory.empty() +
                      !request.compare.empty();
  if (sources > 1) {
    diagnostics.error({request.input.string(), 0, 0},
                      "give at most one of a view, a path, a trajectory and a comparison list");
    return false;
  }
  std::optional<Model> model = load_input(request.input, diagnostics, request.model);
  if (!model) return false;

  std::vector<Camera> cameras;
  double fps = request.fps > 0 ? request.fps : 30.0;
  FrameOutputOptions output = request.output;
  if (!request.view.empty()) {
    std::optional<Camera> c = view_camera(*model, request.view, diagnostics);
    if (!c) return false;
    cameras.push_back(*c);
  } else if (!request.path.empty()) {
    std::optional<Walkthrough> w = path_walkthrough(
        *model, request.path, request.fps, request.interpolation, diagnostics, request.max_frames);
    if (!w) return false;
    cameras = std::move(w->frames);
    fps = w->fps;
  } else if (!request.trajectory.empty()) {
    auto keys = read_trajectory(request.trajectory.string(), diagnostics);
    if (!keys) return false;
    if (!keys->empty() &&
        !planned_frames(keys->back().time - keys->front().time, fps, request.max_frames,
                        {request.trajectory.string(), 0, 0}, diagnostics))
      return false;
    cameras =
        keys_walkthrough(*keys, fps, request.fov * kRadiansPerDegree, request.interpolation).frames;
  } else if (!request.compare.empty()) {
    if (!read_compare_file(request.compare, request.fov, &cameras, &output.real_images,
                           diagnostics))
      return false;
  } else {
    cameras.push_back(default_camera(*model));
  }
  report->total_frames = cameras.size();
  std::size_t first = 0, last = cameras.size() - 1;
  if (request.frames) {
    first = request.frames->first;
    last = request.frames->second;
    if (first > last || last >= cameras.size()) {
      diagnostics.error({request.input.string(), 0, 0},
                        fmt::format("frames {}:{} are outside this walkthrough's 0:{}", first, last,
                                    cameras.size() - 1));
      return false;
    }
  }
  std::vector<Camera> selected(cameras.begin() + static_cast<std::ptrdiff_t>(first),
                               cameras.begin() + static_cast<std::ptrdiff_t>(last) + 1);
  if (!output.real_images.empty())
    output.real_images = std::vector<std::filesystem::path>(
        output.real_images.begin() + static_cast<std::ptrdiff_t>(first),
        output.real_images.begin() + static_cast<std::ptrdiff_t>(last) + 1);
  output.first_frame = first;
  output.fps = fps;

  std::string why;
  std::unique_ptr<EglContext> context = EglContext::create(request.egl, diagnostics);
  if (!context) return false;
  report->device = fmt::format("EGL {}: {}", context->platform(), context->description());
  RenderOptions render = request.render;
  render.color = output.color || !output.video.empty();
  render.depth = output.depth;
  render.labels = output.labels;
  std::unique_ptr<Renderer> renderer =
      Renderer::create(*model, render, {request.input.string(), 0, 0}, diagnostics);
  if (!renderer) return false;
  Diagnostic write_error;
  std::unique_ptr<FrameWriter> writer =
      FrameWriter::create(output, render.width, render.height, &write_error);
  if (!writer) {
    diagnostics.error(write_error.location, write_error.message);
    return false;
  }
  if (output.labels && !output.directory.empty()) {
    // The legend of the label colours.
    std::string legend = "{\n";
    for (std::size_t i = 0; i < model->kinds.size(); ++i) {
      const auto c = label_color(model->kinds[i]);
      legend += fmt::format("  \"{}\": [{}, {}, {}]{}\n", model->kinds[i], c[0], c[1], c[2],
                            i + 1 < model->kinds.size() ? "," : "");
    }
    legend += "}\n";
    if (!write_file_atomically(output.directory / "labels.json", legend, &why)) {
      diagnostics.error({(output.directory / "labels.json").string(), 0, 0}, why);
      return false;
    }
  }
  const auto start = std::chrono::steady_clock::now();
  std::size_t done = 0;
  renderer->render(selected, first, [&](Frame&& frame) {
    writer->write(std::move(frame));
    ++done;
    if (request.progress) request.progress(static_cast<double>(done) / selected.size());
  });
  if (!writer->finish(&write_error)) {
    diagnostics.error(write_error.location, write_error.message);
    return false;
  }
  report->frames = selected.size();
  report->seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return true;
}

}  // namespace storey::renderer
