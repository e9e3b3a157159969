// The simulated world for the sensors that are not cameras: the triangles of a compiled scene
// in storey's frame (z up), in an Embree scene, for laser rays, the ground under the robot's
// tracks and collisions. Glass (BLEND materials) is left out (the laser does not see it) unless
// `with_glass` (a survey plan, for which glass is as solid as any wall).
#pragma once

#include <Eigen/Core>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "storey/renderer/model.hpp"

namespace storey::sim {

class World {
 public:
  static std::unique_ptr<World> create(const renderer::Model& model, std::string* error,
                                       bool with_glass = false);
  ~World();
  World(const World&) = delete;
  World& operator=(const World&) = delete;

  struct Hit {
    double distance = 0.0;
    Eigen::Vector3d normal = Eigen::Vector3d::Zero();  // unit, facing the ray
    Eigen::Vector3d face = Eigen::Vector3d::Zero();    // unit, the triangle's outward side
    int triangle = -1;
  };
  // The nearest hit along origin + t dir, 0 < t <= max_distance (dir is normalised).
  std::optional<Hit> cast(const Eigen::Vector3d& origin, const Eigen::Vector3d& dir,
                          double max_distance) const;
  // The element (node name) and kind a triangle belongs to.
  const std::string& element_of(int triangle) const;
  const std::string& kind_of(int triangle) const;
  std::size_t triangle_count() const { return triangle_element_.size(); }

 private:
  World() = default;
  void* device_ = nullptr;
  void* scene_ = nullptr;
  std::vector<int> triangle_element_;  // index into elements_
  std::vector<std::string> elements_, element_kinds_;
};

}  // namespace storey::sim
