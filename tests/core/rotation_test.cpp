#include "storey/core/rotation.hpp"

#include <gtest/gtest.h>

#include "storey/core/angles.hpp"

namespace storey {
namespace {

TEST(Rotation, YawTurnsXTowardsYAndPitchTurnsItDown) {
  const Eigen::Vector3d x = Eigen::Vector3d::UnitX();
  EXPECT_TRUE((rotation_rpy(0, 0, kPi / 2) * x).isApprox(Eigen::Vector3d::UnitY(), 1e-12));
  // REP-103: a positive pitch turns x down (towards -z).
  EXPECT_TRUE((rotation_rpy(0, kPi / 2, 0) * x).isApprox(-Eigen::Vector3d::UnitZ(), 1e-12));
  // z-y-x: the roll first, about the robot's own x.
  const Eigen::Matrix3d r = rotation_rpy(0.1, 0.2, 0.3);
  const Eigen::Matrix3d expected = (Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitZ()) *
                                    Eigen::AngleAxisd(0.2, Eigen::Vector3d::UnitY()) *
                                    Eigen::AngleAxisd(0.1, Eigen::Vector3d::UnitX()))
                                       .toRotationMatrix();
  EXPECT_TRUE(r.isApprox(expected, 1e-12));
  EXPECT_NEAR(kDegreesPerRadian * kRadiansPerDegree, 1.0, 1e-15);
}

TEST(Rotation, TheCameraLooksAlongTheRobotsXFromItsMount) {
  CameraCalibration camera;
  camera.camera_to_robot = {0.2, 0.0, 0.5, 0.0, 0.0, 0.0};
  const Eigen::Isometry3d t = camera_in_robot(camera);
  EXPECT_TRUE(t.translation().isApprox(Eigen::Vector3d(0.2, 0.0, 0.5)));
  // Optical z (forward) is the robot's x, optical x (right) its -y, optical y (down) its -z.
  EXPECT_TRUE((t.linear() * Eigen::Vector3d::UnitZ()).isApprox(Eigen::Vector3d::UnitX()));
  EXPECT_TRUE((t.linear() * Eigen::Vector3d::UnitX()).isApprox(-Eigen::Vector3d::UnitY()));
  EXPECT_TRUE((t.linear() * Eigen::Vector3d::UnitY()).isApprox(-Eigen::Vector3d::UnitZ()));
}

}  // namespace
}  // namespace storey
