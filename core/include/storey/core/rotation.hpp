// Rotations and mounts shared by the stages that read a robot's sensors: roll, pitch and yaw as
// a rotation matrix, and the stereo camera's optical frame in the robot frame.
#pragma once

#include <Eigen/Geometry>

#include "storey/core/dataset.hpp"

namespace storey {

// R = Rz(yaw) Ry(pitch) Rx(roll) (z-y-x, REP-103): the robot's attitude, z up.
Eigen::Matrix3d rotation_rpy(double roll, double pitch, double yaw);

// The left camera's optical frame (x right, y down, z forward) in the robot frame, from the
// calibration's mount of the camera body (x forward, y left, z up).
Eigen::Isometry3d camera_in_robot(const CameraCalibration& camera);

}  // namespace storey
