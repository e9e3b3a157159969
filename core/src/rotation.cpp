// Rotations and the camera mount (rotation.hpp).
#include "storey/core/rotation.hpp"

namespace storey {

Eigen::Matrix3d rotation_rpy(double roll, double pitch, double yaw) {
  return (Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()) *
          Eigen::AngleAxisd(pitch, Eigen::Vector3d::UnitY()) *
          Eigen::AngleAxisd(roll, Eigen::Vector3d::UnitX()))
      .toRotationMatrix();
}

Eigen::Isometry3d camera_in_robot(const CameraCalibration& camera) {
  const Pose3& m = camera.camera_to_robot;
  // The camera body frame (x forward, y left, z up) in the robot frame, then the optical axes:
  // optical x = -body y, optical y = -body z, optical z = body x.
  Eigen::Matrix3d optical;
  optical << 0, 0, 1, -1, 0, 0, 0, -1, 0;
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.linear() = rotation_rpy(m.roll, m.pitch, m.yaw) * optical;
  t.translation() = Eigen::Vector3d(m.x, m.y, m.z);
  return t;
}

}  // namespace storey
