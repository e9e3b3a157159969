// A rigid motion in the plane (a rotation then a translation), the pose type of 2D SLAM.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cmath>

#include "storey/core/angles.hpp"
#include "storey/core/dataset.hpp"

namespace storey::slam {

inline double normalize_angle(double a) {
  a = std::fmod(a + kPi, 2.0 * kPi);
  if (a < 0.0) a += 2.0 * kPi;
  return a - kPi;
}

class Rigid2 {
 public:
  Rigid2() = default;
  Rigid2(double x, double y, double theta) : Rigid2(Eigen::Vector2d(x, y), theta) {}
  Rigid2(const Eigen::Vector2d& translation, double theta)
      : translation_(translation),
        theta_(normalize_angle(theta)),
        cos_(std::cos(theta_)),
        sin_(std::sin(theta_)) {}
  static Rigid2 from_pose(const Pose2& p) { return {p.x, p.y, p.theta}; }
  Pose2 to_pose() const { return {translation_.x(), translation_.y(), theta_}; }

  const Eigen::Vector2d& translation() const { return translation_; }
  double x() const { return translation_.x(); }
  double y() const { return translation_.y(); }
  double theta() const { return theta_; }
  Eigen::Matrix2d rotation() const {
    Eigen::Matrix2d r;
    r << cos_, -sin_, sin_, cos_;
    return r;
  }

  Rigid2 inverse() const {
    return {Eigen::Vector2d(-cos_ * translation_.x() - sin_ * translation_.y(),
                            sin_ * translation_.x() - cos_ * translation_.y()),
            -theta_};
  }
  Eigen::Vector2d operator*(const Eigen::Vector2d& p) const {
    return {cos_ * p.x() - sin_ * p.y() + translation_.x(),
            sin_ * p.x() + cos_ * p.y() + translation_.y()};
  }
  Rigid2 operator*(const Rigid2& b) const { return {*this * b.translation_, theta_ + b.theta_}; }

 private:
  Eigen::Vector2d translation_ = Eigen::Vector2d::Zero();
  double theta_ = 0.0;
  double cos_ = 1.0, sin_ = 0.0;  // of theta
};

}  // namespace storey::slam
