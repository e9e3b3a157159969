// Camera keyframes of views and paths (and of a trajectory's robot poses), in storey's world frame
// (z up); the glTF writer turns them into cameras and camera animations.
#include <cmath>
#include <vector>

#include "params.hpp"
#include "storey/script/compile.hpp"

namespace storey::script {
namespace {

using Eigen::Vector3d;

// Camera orientation (glTF: looks along -z, y up) from a forward direction in a z-up world.
Eigen::Quaterniond look_rotation(const Vector3d& forward_in, double roll = 0.0) {
  const Vector3d forward = forward_in.normalized();
  Vector3d right = forward.cross(Vector3d::UnitZ());
  if (right.norm() < 1e-9) right = Vector3d::UnitX();  // looking straight up or down
  right.normalize();
  const Vector3d up = right.cross(forward);
  Eigen::Matrix3d m;
  m.col(0) = right;
  m.col(1) = up;
  m.col(2) = -forward;
  Eigen::Quaterniond q(m);
  if (roll != 0.0) q = Eigen::AngleAxisd(roll, forward) * q;
  return q.normalized();
}

Vector3d direction(double yaw, double pitch) {
  return {std::cos(pitch) * std::cos(yaw), std::cos(pitch) * std::sin(yaw), std::sin(pitch)};
}

// Neighbouring keys on the same side of the quaternion double cover, so that interpolation
// between them takes the short way round.
void make_continuous(std::vector<CameraKey>& keys) {
  for (std::size_t i = 1; i < keys.size(); ++i) {
    if (keys[i].orientation.dot(keys[i - 1].orientation) < 0) keys[i].orientation.coeffs() *= -1.0;
  }
}

}  // namespace

std::vector<CameraKey> camera_keys(const Scene& scene, const Element& e) {
  std::vector<CameraKey> keys;
  if (e.kind() == "view") {
    CameraKey k;
    const double z0 =
        detail::has(e, "level") ? detail::level_z(scene, detail::text(e, "level")) : 0.0;
    k.position = detail::point3(e, "at") + Vector3d(0, 0, z0);
    const Vector3d forward =
        detail::has(e, "look_at")
            ? Vector3d(detail::point3(e, "look_at") + Vector3d(0, 0, z0) - k.position)
            : direction(detail::number(e, "yaw"), detail::number(e, "pitch"));
    k.orientation = look_rotation(forward);
    keys.push_back(k);
    return keys;
  }
  if (const Value* trajectory = e.derived("trajectory")) {
    // Robot poses (REP-103: pitch positive nose down); the camera looks along the robot's x.
    const double t0 = trajectory->items.front().items[0].number;
    for (const Value& pose : trajectory->items) {
      CameraKey k;
      k.time = pose.items[0].number - t0;
      k.position = {pose.items[1].number, pose.items[2].number, pose.items[3].number};
      k.orientation = robot_camera_orientation(pose.items[4].number, pose.items[5].number,
                                               pose.items[6].number);
      keys.push_back(k);
    }
    make_continuous(keys);
    return keys;
  }
  const double z0 = detail::level_z(scene, level_of(scene, e));
  const double eye = detail::number(e, "eye"), speed = detail::number(e, "speed");
  const double pitch = detail::number(e, "pitch");
  std::vector<Vector3d> points;
  for (const Value& p : e.value("points")->items) {
    Vector3d v = detail::point3(p);
    v.z() = z0 + (p.items.size() == 3 ? v.z() : eye);
    points.push_back(v);
  }
  double t = 0.0;
  for (std::size_t i = 0; i < points.size(); ++i) {
    if (i > 0) t += (points[i] - points[i - 1]).norm() / speed;
    const Vector3d ahead = i + 1 < points.size() ? Vector3d(points[i + 1] - points[i])
                                                 : Vector3d(points[i] - points[i - 1]);
    const double yaw = std::atan2(ahead.y(), ahead.x());
    CameraKey k;
    k.time = t;
    k.position = points[i];
    k.orientation = look_rotation(direction(yaw, pitch));
    keys.push_back(k);
  }
  make_continuous(keys);
  return keys;
}

Eigen::Quaterniond robot_camera_orientation(double yaw, double pitch, double roll) {
  return look_rotation(direction(yaw, -pitch), roll);
}

}  // namespace storey::script
