// The whole render job behind `storey render`: load a .glb, .gltf or .scene, pick the cameras
// (a view, a path, a trajectory file, real images with their poses, or the default view),
// render the requested frames and write them.
#pragma once

#include <filesystem>
#include <functional>
#include <optional>
#include <string>
#include <utility>

#include "storey/core/diagnostic.hpp"
#include "storey/renderer/camera.hpp"
#include "storey/renderer/egl_context.hpp"
#include "storey/renderer/frame_writer.hpp"
#include "storey/renderer/model.hpp"
#include "storey/renderer/renderer.hpp"

namespace storey::renderer {

struct WalkthroughRequest {
  std::filesystem::path input;  // .glb / .gltf, or a scene script (anything else)
  // At most one source of cameras; none: the start view, the first camera, or fit_camera().
  std::string view, path;
  std::filesystem::path trajectory;  // 'timestamp x y z yaw pitch roll' lines
  // Side by side: lines 'IMAGE x y z yaw pitch roll' (the robot pose of each real image, in
  // storey's world frame, m and deg; image paths relative to this file).
  std::filesystem::path compare;
  // Frames first..last (inclusive) of the walkthrough; nullopt: all.
  std::optional<std::pair<std::size_t, std::size_t>> frames;
  double fps = 0.0;   // paths and trajectories; <= 0: the path's own, else 30
  double fov = 60.0;  // degrees, for trajectories and side-by-side poses
  std::size_t max_frames = kMaxWalkthroughFrames;  // a longer path or trajectory is an error
  PathInterpolation interpolation = PathInterpolation::kSmooth;
  EglOptions egl;
  LoadModelOptions model;  // how a glTF is read: its URIs, the limits on input
  RenderOptions render;
  FrameOutputOptions output;             // its fps and real_images are filled in from the cameras
  std::function<void(double)> progress;  // fraction of frames done
};

struct WalkthroughReport {
  std::string device;            // EGL platform and GL renderer
  std::size_t frames = 0;        // frames rendered
  std::size_t total_frames = 0;  // frames of the whole walkthrough
  double seconds = 0.0;          // rendering and writing, without loading
};

// Loads the input: glTF as it is, a scene script compiled in memory first.
std::optional<Model> load_input(const std::filesystem::path& input, DiagnosticList& diagnostics,
                                const LoadModelOptions& options = {});

bool render_walkthrough(const WalkthroughRequest& request, WalkthroughReport* report,
                        DiagnosticList& diagnostics);

}  // namespace storey::renderer
