// From a checked Scene to geometry: each element's meshes in its own frame and its pose in its
// level, and the materials they use (with their texture images).
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <functional>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "mesh.hpp"
#include "storey/core/diagnostic.hpp"
#include "storey/script/scene.hpp"

namespace storey::script::detail {

struct ElementGeometry {
  const Element* element = nullptr;
  std::string level;                                      // parent level id
  Eigen::Vector3d translation = Eigen::Vector3d::Zero();  // in the level's frame (z up)
  Eigen::Quaterniond rotation = Eigen::Quaterniond::Identity();
  Eigen::Vector3d scale = Eigen::Vector3d::Ones();
  // The meshes in the element's frame. Elements with identical meshes (a row of the same desk)
  // share one, so that the glTF writes it once.
  std::shared_ptr<const std::vector<Primitive>> mesh;  // null: no geometry (the node stays)
  const std::vector<Primitive>& primitives() const {
    static const std::vector<Primitive> kNone;
    return mesh ? *mesh : kNone;
  }
};

struct MaterialDefinition {
  std::string id;
  Eigen::Vector4d color = {0.8, 0.8, 0.8, 1.0};  // linear factor applied to the texture
  double roughness = 0.8;
  double metallic = 0.0;
  bool blend = false;
  bool double_sided = false;
  Eigen::Vector2d size = {1.0, 1.0};  // metres one texture copy covers
  std::string image;                  // PNG or JPEG bytes; empty: no texture
  std::string image_mime;             // image/png, image/jpeg
  std::string pattern;                // the synthetic texture's pattern, when it has one
  std::uint32_t seed = 0;             // and its seed (kept in the glTF extras)
};

struct BuiltScene {
  std::vector<ElementGeometry> geometries;              // elements with meshes, in scene order
  std::map<std::string, MaterialDefinition> materials;  // every material a primitive names
};

// Builds the meshes; diagnostics get what only building can find (an unreadable mesh file or
// texture, a polygon the tessellator rejects).
bool build_scene(const Scene& scene, BuiltScene* out, DiagnosticList& diagnostics,
                 const std::function<void(double)>& progress = {});

// The synthetic texture of a pattern, as a 256 x 256 PNG; deterministic for a given seed.
std::string synthesize_texture(const std::string& pattern, const Eigen::Vector3d& color,
                               std::uint32_t seed);

}  // namespace storey::script::detail
