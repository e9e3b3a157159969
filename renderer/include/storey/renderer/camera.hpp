// Cameras and navigation: the views and paths of a glTF (storey's navigate statements become
// glTF cameras and camera animations), trajectory files, and a camera that frames any model.
#pragma once

#include <Eigen/Geometry>
#include <optional>
#include <string>
#include <vector>

#include "storey/core/diagnostic.hpp"
#include "storey/renderer/model.hpp"
#include "storey/script/compile.hpp"

namespace storey::renderer {

// A camera in the glTF frame (y up): it looks along its local -z with y up, as in glTF.
struct Camera {
  Eigen::Matrix4d world = Eigen::Matrix4d::Identity();  // camera to world; scale is ignored
  bool perspective = true;
  double yfov = 1.0471975511965976;  // vertical field of view, radians
  double ymag = 1.0;                 // orthographic half height, m
  double znear = 0.05, zfar = 1000.0;

  Eigen::Vector3d position() const { return world.block<3, 1>(0, 3); }
  Eigen::Matrix4d view() const;                     // world to camera
  Eigen::Matrix4d projection(double aspect) const;  // OpenGL clip space
};

// The fixed turn from storey's world (z up, the robot's frame) to glTF's (y up): the rotation
// that storey's root node applies, used for trajectories given in world coordinates.
Eigen::Matrix4d z_up_to_gltf();

// How a path is sampled between its keys.
enum class PathInterpolation {
  kAsAuthored,  // glTF semantics: LINEAR lerp/slerp, STEP, CUBICSPLINE
  kSmooth,      // LINEAR keys through a C1 curve: cardinal spline positions, squad rotations
};

struct Walkthrough {
  std::string name;
  double fps = 30.0;
  std::vector<Camera> frames;  // frame i is at time i / fps
};

// The camera of a node or a glTF camera called name (storey's `navigate view` ids).
std::optional<Camera> view_camera(const Model& model, const std::string& name,
                                  DiagnosticList& diagnostics);
// The most frames a walkthrough may have by default (more than 9 hours at 30 frames/s): a path
// or trajectory with more is an error before any frame is planned.
inline constexpr std::size_t kMaxWalkthroughFrames = 1'000'000;

// The number of frames from 0 to `duration` s at `fps`, floor(duration * fps) + 1, or nullopt
// with an error at `where` when that is more than `max_frames`.
std::optional<std::size_t> planned_frames(double duration, double fps, std::size_t max_frames,
                                          const SourceLocation& where, DiagnosticList& diagnostics);

// The frames of the animation called name, which must move a camera node. fps <= 0: the path's
// own (storey's extras), else 30. frames = floor(duration * fps) + 1, at most max_frames.
std::optional<Walkthrough> path_walkthrough(const Model& model, const std::string& name, double fps,
                                            PathInterpolation interpolation,
                                            DiagnosticList& diagnostics,
                                            std::size_t max_frames = kMaxWalkthroughFrames);
// Frames along camera keys given in storey's world frame (script::camera_keys, a trajectory).
Walkthrough keys_walkthrough(const std::vector<script::CameraKey>& keys, double fps, double yfov,
                             PathInterpolation interpolation);
// The keys of a trajectory file ('timestamp x y z yaw pitch roll' in s, m, deg), read with the
// scene language's trajectory reader; nullopt with file:line errors.
std::optional<std::vector<script::CameraKey>> read_trajectory(const std::string& path,
                                                              DiagnosticList& diagnostics);
// The view or path marked `navigate start`, else the first camera node, else fit_camera().
Camera default_camera(const Model& model);
// Looks at the model's bounding box from above one corner, far enough to see all of it:
// yfov 45 deg, along the glTF direction (1, 0.8, 1.3) from the box centre, at distance
// radius / sin(yfov / 2); znear and zfar bracket the box.
Camera fit_camera(const Model& model);

}  // namespace storey::renderer
