// A glTF's animations: their channels loaded and checked, and sampled (STEP, LINEAR with slerp,
// CUBICSPLINE) to pose the node hierarchy at a time.
#include <fmt/format.h>

#include <algorithm>

#include "model_internal.hpp"

namespace storey::renderer {
namespace {

using Eigen::Matrix4d;
using Eigen::Quaterniond;

// Samples one channel at time t into a vector of 3 or 4 values.
Eigen::Vector4d sample(const AnimationChannel& ch, double t) {
  const std::size_t comps = ch.path == AnimatedPath::kRotation ? 4 : 3;
  const bool cubic = ch.interpolation == Interpolation::kCubicSpline;
  const std::size_t stride = comps * (cubic ? 3 : 1);
  auto value = [&](std::size_t key, std::size_t part) {
    Eigen::Vector4d v = Eigen::Vector4d::Zero();
    for (std::size_t c = 0; c < comps; ++c)
      v[static_cast<Eigen::Index>(c)] = ch.values[key * stride + part * comps + c];
    return v;
  };
  const std::size_t mid = cubic ? 1 : 0;
  const std::size_t n = ch.times.size();
  if (t <= ch.times.front() || n == 1) return value(0, mid);
  if (t >= ch.times.back()) return value(n - 1, mid);
  const auto upper = std::upper_bound(ch.times.begin(), ch.times.end(), t);
  const auto k = static_cast<std::size_t>(upper - ch.times.begin()) - 1;
  const double t0 = ch.times[k], t1 = ch.times[k + 1], dt = t1 - t0;
  const double u = (t - t0) / dt;
  Eigen::Vector4d result;
  if (ch.interpolation == Interpolation::kStep) return value(k, 0);
  if (cubic) {
    const double u2 = u * u, u3 = u2 * u;
    result = (2 * u3 - 3 * u2 + 1) * value(k, 1) + (u3 - 2 * u2 + u) * dt * value(k, 2) +
             (-2 * u3 + 3 * u2) * value(k + 1, 1) + (u3 - u2) * dt * value(k + 1, 0);
    if (comps == 4) result.normalize();
    return result;
  }
  if (comps == 4) {
    const Eigen::Vector4d a = value(k, 0), b = value(k + 1, 0);
    const Quaterniond qa(a[3], a[0], a[1], a[2]), qb(b[3], b[0], b[1], b[2]);
    const Quaterniond q = qa.slerp(u, qb);
    return {q.x(), q.y(), q.z(), q.w()};
  }
  return (1 - u) * value(k, 0) + u * value(k + 1, 0);
}

}  // namespace

namespace detail {

void Loader::load_animations() {
  for (const tinygltf::Animation& a : gltf_.animations) {
    Animation out;
    out.name = a.name;
    for (const tinygltf::AnimationChannel& c : a.channels) {
      if (!valid_index(c.sampler, a.samplers) || !valid_index(c.target_node, gltf_.nodes)) continue;
      AnimationChannel ch;
      ch.node = c.target_node;
      int comps = 3;
      if (c.target_path == "translation")
        ch.path = AnimatedPath::kTranslation;
      else if (c.target_path == "rotation") {
        ch.path = AnimatedPath::kRotation;
        comps = 4;
      } else if (c.target_path == "scale")
        ch.path = AnimatedPath::kScale;
      else
        continue;  // morph weights: not drawn
      const tinygltf::AnimationSampler& s = a.samplers[static_cast<std::size_t>(c.sampler)];
      ch.interpolation = s.interpolation == "STEP"          ? Interpolation::kStep
                         : s.interpolation == "CUBICSPLINE" ? Interpolation::kCubicSpline
                                                            : Interpolation::kLinear;
      const std::string what = fmt::format("animation '{}'", a.name);
      if (!read_floats(s.input, 1, &ch.times, what.c_str()) ||
          !read_floats(s.output, comps, &ch.values, what.c_str()))
        return;
      const std::size_t per_key = static_cast<std::size_t>(comps) *
                                  (ch.interpolation == Interpolation::kCubicSpline ? 3 : 1);
      if (ch.times.empty() || ch.values.size() != ch.times.size() * per_key) {
        error(fmt::format("{}: key times and values do not match", what));
        return;
      }
      for (std::size_t i = 1; i < ch.times.size(); ++i)
        if (!(ch.times[i] > ch.times[i - 1])) {
          error(fmt::format("{}: key times do not increase", what));
          return;
        }
      out.duration = std::max(out.duration, static_cast<double>(ch.times.back()));
      out.channels.push_back(std::move(ch));
    }
    model_.animations.push_back(std::move(out));
  }
}

}  // namespace detail

Eigen::Matrix4d node_world(const Model& model, int node, const Animation* animation, double t) {
  Matrix4d world = Matrix4d::Identity();
  for (int at = node; at >= 0; at = model.nodes[static_cast<std::size_t>(at)].parent) {
    Node n = model.nodes[static_cast<std::size_t>(at)];
    if (animation != nullptr) {
      for (const AnimationChannel& ch : animation->channels) {
        if (ch.node != at) continue;
        const Eigen::Vector4d v = sample(ch, t);
        if (ch.path == AnimatedPath::kTranslation) n.translation = v.head<3>();
        if (ch.path == AnimatedPath::kScale) n.scale = v.head<3>();
        if (ch.path == AnimatedPath::kRotation)
          n.rotation = Quaterniond(v[3], v[0], v[1], v[2]).normalized();
      }
    }
    Eigen::Affine3d a = Eigen::Affine3d::Identity();
    a.translate(n.translation);
    a.rotate(n.rotation);
    a.scale(n.scale);
    world = a.matrix() * world;
  }
  return world;
}

}  // namespace storey::renderer
