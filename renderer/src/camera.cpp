#include <fmt/format.h>

#include <algorithm>
#include <cmath>

#include "storey/core/angles.hpp"
#include "storey/renderer/camera.hpp"
#include "storey/script/scene.hpp"

namespace storey::renderer {
namespace {

using Eigen::Matrix4d;
using Eigen::Quaterniond;
using Eigen::Vector3d;

Camera camera_from_node(const Model& model, int node, const Matrix4d& world) {
  Camera c;
  c.world = world;
  const int index = model.nodes[static_cast<std::size_t>(node)].camera;
  if (index >= 0) {
    const CameraSpec& spec = model.cameras[static_cast<std::size_t>(index)];
    c.perspective = spec.perspective;
    c.yfov = spec.yfov;
    c.ymag = spec.ymag;
    c.znear = spec.znear;
    c.zfar = spec.zfar;
  }
  return c;
}

// Quaternion logarithm and exponential of pure quaternions (as vectors), for squad.
Vector3d log_unit(const Quaterniond& q) {
  const double s = q.vec().norm();
  if (s < 1e-12) return Vector3d::Zero();
  return q.vec() * (std::atan2(s, q.w()) / s);
}
Quaterniond exp_pure(const Vector3d& v) {
  const double a = v.norm();
  if (a < 1e-12) return Quaterniond::Identity();
  const Vector3d axis = v * (std::sin(a) / a);
  return Quaterniond(std::cos(a), axis.x(), axis.y(), axis.z());
}

// Key poses sampled at times: as authored (lerp/slerp) or smooth (cardinal spline through the
// positions with finite-difference tangents, squad through the orientations).
struct KeyTrack {
  std::vector<double> times;
  std::vector<Vector3d> positions;
  std::vector<Quaterniond> rotations;

  void pose(double t, PathInterpolation mode, Vector3d* p, Quaterniond* q) const {
    const std::size_t n = times.size();
    if (n == 1 || t <= times.front()) {
      *p = positions.front();
      *q = rotations.front();
      return;
    }
    if (t >= times.back()) {
      *p = positions.back();
      *q = rotations.back();
      return;
    }
    const auto k = static_cast<std::size_t>(std::upper_bound(times.begin(), times.end(), t) -
                                            times.begin() - 1);
    const double dt = times[k + 1] - times[k], u = (t - times[k]) / dt;
    if (mode == PathInterpolation::kAsAuthored) {
      *p = (1 - u) * positions[k] + u * positions[k + 1];
      *q = rotations[k].slerp(u, rotations[k + 1]);
      return;
    }
    auto tangent = [&](std::size_t i) -> Vector3d {
      const std::size_t a = i == 0 ? 0 : i - 1, b = std::min(i + 1, n - 1);
      return (positions[b] - positions[a]) / (times[b] - times[a]);
    };
    const double u2 = u * u, u3 = u2 * u;
    *p = (2 * u3 - 3 * u2 + 1) * positions[k] + (u3 - 2 * u2 + u) * dt * tangent(k) +
         (-2 * u3 + 3 * u2) * positions[k + 1] + (u3 - u2) * dt * tangent(k + 1);
    auto inner = [&](std::size_t i) {
      if (i == 0 || i + 1 >= n) return rotations[i];
      const Quaterniond inv = rotations[i].conjugate();
      const Vector3d a = log_unit(inv * rotations[i + 1]), b = log_unit(inv * rotations[i - 1]);
      return Quaterniond(rotations[i] * exp_pure(-(a + b) / 4.0));
    };
    const Quaterniond s0 = inner(k), s1 = inner(k + 1);
    const Quaterniond a = rotations[k].slerp(u, rotations[k + 1]), b = s0.slerp(u, s1);
    *q = a.slerp(2 * u * (1 - u), b).normalized();
  }
};

// An animation's LINEAR translation and rotation channels on one node as a key track (with
// the node's rest values for a missing channel); nullopt when a channel is not LINEAR or
// the two channels have different key times.
std::optional<KeyTrack> linear_track(const Model& model, const Animation& a, int node) {
  const AnimationChannel *t = nullptr, *r = nullptr;
  for (const AnimationChannel& ch : a.channels) {
    if (ch.node != node) continue;
    if (ch.path == AnimatedPath::kTranslation)
      t = &ch;
    else if (ch.path == AnimatedPath::kRotation)
      r = &ch;
    else
      return std::nullopt;
  }
  for (const AnimationChannel* ch : {t, r})
    if (ch != nullptr && ch->interpolation != Interpolation::kLinear) return std::nullopt;
  if (t != nullptr && r != nullptr && t->times != r->times) return std::nullopt;
  const AnimationChannel* base = t != nullptr ? t : r;
  if (base == nullptr) return std::nullopt;
  KeyTrack track;
  const Node& rest = model.nodes[static_cast<std::size_t>(node)];
  for (std::size_t i = 0; i < base->times.size(); ++i) {
    track.times.push_back(base->times[i]);
    track.positions.push_back(
        t ? Vector3d(t->values[i * 3], t->values[i * 3 + 1], t->values[i * 3 + 2])
          : rest.translation);
    Quaterniond q = r ? Quaterniond(r->values[i * 4 + 3], r->values[i * 4], r->values[i * 4 + 1],
                                    r->values[i * 4 + 2])
                            .normalized()
                      : rest.rotation;
    if (!track.rotations.empty() && track.rotations.back().dot(q) < 0) q.coeffs() *= -1.0;
    track.rotations.push_back(q);
  }
  return track;
}

}  // namespace

Matrix4d Camera::view() const {
  Matrix4d m = world;
  for (int c = 0; c < 3; ++c) {
    const double len = m.block<3, 1>(0, c).norm();
    if (len > 0) m.block<3, 1>(0, c) /= len;
  }
  Matrix4d v = Matrix4d::Identity();
  v.block<3, 3>(0, 0) = m.block<3, 3>(0, 0).transpose();
  v.block<3, 1>(0, 3) = -v.block<3, 3>(0, 0) * m.block<3, 1>(0, 3);
  return v;
}

Matrix4d Camera::projection(double aspect) const {
  Matrix4d p = Matrix4d::Zero();
  const double n = znear, f = zfar;
  if (perspective) {
    const double t = 1.0 / std::tan(yfov / 2.0);
    p(0, 0) = t / aspect;
    p(1, 1) = t;
    p(2, 2) = (f + n) / (n - f);
    p(2, 3) = 2 * f * n / (n - f);
    p(3, 2) = -1.0;
  } else {
    p(0, 0) = 1.0 / (ymag * aspect);
    p(1, 1) = 1.0 / ymag;
    p(2, 2) = 2.0 / (n - f);
    p(2, 3) = (f + n) / (n - f);
    p(3, 3) = 1.0;
  }
  return p;
}

Matrix4d z_up_to_gltf() {
  Matrix4d m = Matrix4d::Identity();
  m.block<3, 3>(0, 0) = Quaterniond(std::sqrt(0.5), -std::sqrt(0.5), 0.0, 0.0).toRotationMatrix();
  return m;
}

std::optional<Camera> view_camera(const Model& model, const std::string& name,
                                  DiagnosticList& diagnostics) {
  for (std::size_t i = 0; i < model.nodes.size(); ++i) {
    const Node& n = model.nodes[i];
    const bool named =
        n.name == name ||
        (n.camera >= 0 && model.cameras[static_cast<std::size_t>(n.camera)].name == name);
    if (named && n.camera >= 0)
      return camera_from_node(model, static_cast<int>(i), node_world(model, static_cast<int>(i)));
  }
  std::string known;
  for (const Node& n : model.nodes)
    if (n.camera >= 0) known += (known.empty() ? "" : ", ") + n.name;
  diagnostics.error({model.source, 0, 0}, fmt::format("no view '{}' (the cameras are: {})", name,
                                                      known.empty() ? "none" : known));
  return std::nullopt;
}

std::optional<std::size_t> planned_frames(double duration, double fps, std::size_t max_frames,
                                          const SourceLocation& where,
                                          DiagnosticList& diagnostics) {
  const double count = std::floor(duration * fps + 1e-9) + 1;
  if (!(count <= static_cast<double>(max_frames))) {
    diagnostics.error(where, fmt::format("the walkthrough would have {:.0f} frames ({} s at {} "
                                         "frames/s); at most {} are allowed",
                                         count, duration, fps, max_frames));
    return std::nullopt;
  }
  return static_cast<std::size_t>(count);
}

std::optional<Walkthrough> path_walkthrough(const Model& model, const std::string& name, double fps,
                                            PathInterpolation interpolation,
                                            DiagnosticList& diagnostics, std::size_t max_frames) {
  const Animation* animation = nullptr;
  for (const Animation& a : model.animations)
    if (a.name == name) animation = &a;
  if (animation == nullptr) {
    std::string known;
    for (const Animation& a : model.animations) known += (known.empty() ? "" : ", ") + a.name;
    diagnostics.error({model.source, 0, 0}, fmt::format("no path '{}' (the animations are: {})",
                                                        name, known.empty() ? "none" : known));
    return std::nullopt;
  }
  int node = -1;
  for (const AnimationChannel& ch : animation->channels)
    if (model.nodes[static_cast<std::size_t>(ch.node)].camera >= 0) node = ch.node;
  if (node < 0) {
    diagnostics.error({model.source, 0, 0},
                      fmt::format("animation '{}' moves no camera node", name));
    return std::nullopt;
  }
  Walkthrough w;
  w.name = name;
  const double own = model.nodes[static_cast<std::size_t>(node)].fps;
  w.fps = fps > 0 ? fps : own > 0 ? own : 30.0;
  const std::optional<std::size_t> planned =
      planned_frames(animation->duration, w.fps, max_frames, {model.source, 0, 0}, diagnostics);
  if (!planned) return std::nullopt;
  const std::size_t count = *planned;
  const std::optional<KeyTrack> track = linear_track(model, *animation, node);
  const int parent = model.nodes[static_cast<std::size_t>(node)].parent;
  const Matrix4d parent_world = parent >= 0 ? node_world(model, parent) : Matrix4d::Identity();
  const Vector3d scale = model.nodes[static_cast<std::size_t>(node)].scale;
  for (std::size_t i = 0; i < count; ++i) {
    const double t = static_cast<double>(i) / w.fps;
    Matrix4d world;
    if (track && interpolation == PathInterpolation::kSmooth) {
      Vector3d p;
      Quaterniond q;
      track->pose(t, interpolation, &p, &q);
      Eigen::Affine3d local = Eigen::Affine3d::Identity();
      local.translate(p);
      local.rotate(q);
      local.scale(scale);
      world = parent_world * local.matrix();
    } else {
      world = node_world(model, node, animation, t);
    }
    w.frames.push_back(camera_from_node(model, node, world));
  }
  return w;
}

Walkthrough keys_walkthrough(const std::vector<script::CameraKey>& keys, double fps, double yfov,
                             PathInterpolation interpolation) {
  Walkthrough w;
  w.fps = fps;
  if (keys.empty()) return w;
  KeyTrack track;
  for (const script::CameraKey& k : keys) {
    track.times.push_back(k.time);
    track.positions.push_back(k.position);
    Quaterniond q = k.orientation;
    if (!track.rotations.empty() && track.rotations.back().dot(q) < 0) q.coeffs() *= -1.0;
    track.rotations.push_back(q);
  }
  const double duration = keys.back().time - keys.front().time;
  const auto count = static_cast<std::size_t>(std::floor(duration * fps + 1e-9)) + 1;
  const Matrix4d to_gltf = z_up_to_gltf();
  for (std::size_t i = 0; i < count; ++i) {
    Vector3d p;
    Quaterniond q;
    track.pose(keys.front().time + static_cast<double>(i) / fps, interpolation, &p, &q);
    Eigen::Affine3d local = Eigen::Affine3d::Identity();
    local.translate(p);
    local.rotate(q);
    Camera c;
    c.world = to_gltf * local.matrix();
    c.yfov = yfov;
    w.frames.push_back(c);
  }
  return w;
}

std::optional<std::vector<script::CameraKey>> read_trajectory(const std::string& path,
                                                              DiagnosticList& diagnostics) {
  if (path.find_first_of("\"\\\n") != std::string::npos) {
    diagnostics.error({path, 0, 0},
                      "a trajectory path may not contain quotes, backslashes or "
                      "line breaks");
    return std::nullopt;
  }
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec)) {
    diagnostics.error({path, 0, 0}, std::filesystem::exists(path, ec)
                                        ? "cannot open: not a regular file"
                                        : "cannot open: No such file or directory");
    return std::nullopt;
  }
  const std::string absolute = std::filesystem::absolute(path).lexically_normal().string();
  const std::string source = fmt::format("navigate path trajectory file=\"{}\"\n", absolute);
  std::optional<script::Scene> scene =
      script::load_scene_from_string(source, path, script::LoadOptions{}, diagnostics);
  if (!scene) return std::nullopt;
  const script::Element* e = scene->find("trajectory");
  if (e == nullptr) return std::nullopt;
  return script::camera_keys(*scene, *e);
}

Camera fit_camera(const Model& model) {
  Camera c;
  c.yfov = 45.0 * kPi / 180.0;
  Eigen::AlignedBox3d box = model.bounds.cast<double>();
  if (box.isEmpty()) box = Eigen::AlignedBox3d(Vector3d(-1, -1, -1), Vector3d(1, 1, 1));
  const Vector3d centre = box.center();
  const double radius = std::max(box.diagonal().norm() / 2.0, 1e-3);
  const double distance = radius / std::sin(c.yfov / 2.0);
  const Vector3d back = Vector3d(1.0, 0.8, 1.3).normalized();  // from the centre to the eye
  const Vector3d eye = centre + back * distance;
  const Vector3d z = back;  // the camera looks along -z
  const Vector3d x = Vector3d::UnitY().cross(z).normalized();
  const Vector3d y = z.cross(x);
  c.world.setIdentity();
  c.world.block<3, 1>(0, 0) = x;
  c.world.block<3, 1>(0, 1) = y;
  c.world.block<3, 1>(0, 2) = z;
  c.world.block<3, 1>(0, 3) = eye;
  c.znear = std::max(distance - radius, distance * 1e-3) * 0.5;
  c.zfar = (distance + radius) * 1.5;
  return c;
}

Camera default_camera(const Model& model) {
  int first = -1;
  for (std::size_t i = 0; i < model.nodes.size(); ++i) {
    const Node& n = model.nodes[i];
    if (n.camera < 0) continue;
    if (n.start)
      return camera_from_node(model, static_cast<int>(i), node_world(model, static_cast<int>(i)));
    if (first < 0) first = static_cast<int>(i);
  }
  if (first >= 0) return camera_from_node(model, first, node_world(model, first));
  return fit_camera(model);
}

}  // namespace storey::renderer
