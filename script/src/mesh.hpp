// Triangle meshes as the element library makes them: one primitive per material, in the
// element's own frame, with flat normals and UVs in metres (divided by the material's texture
// size when written).
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstdint>
#include <string>
#include <vector>

namespace storey::script::detail {

struct Primitive {
  std::string material;
  std::vector<float> positions;  // x y z
  std::vector<float> normals;    // x y z, unit length
  std::vector<float> uvs;        // u v in metres
  std::vector<std::uint32_t> indices;

  std::size_t vertex_count() const { return positions.size() / 3; }
  std::uint32_t add_vertex(const Eigen::Vector3d& p, const Eigen::Vector3d& n,
                           const Eigen::Vector2d& uv);
};

class MeshBuilder {
 public:
  // The primitive of a material, created on first use.
  Primitive& primitive(const std::string& material);
  std::vector<Primitive> take();

  // A planar quad p0 p1 p2 p3 facing `normal` (winding is fixed to match it); UVs are the planar
  // projection along the normal, in metres.
  void quad(const std::string& material, const Eigen::Vector3d& p0, const Eigen::Vector3d& p1,
            const Eigen::Vector3d& p2, const Eigen::Vector3d& p3, const Eigen::Vector3d& normal);
  void triangle(const std::string& material, const Eigen::Vector3d& p0, const Eigen::Vector3d& p1,
                const Eigen::Vector3d& p2, const Eigen::Vector3d& normal);
  // An axis-aligned box in this frame, optionally rotated about z by yaw around its centre.
  void box(const std::string& material, const Eigen::Vector3d& min, const Eigen::Vector3d& max,
           double yaw = 0.0);
  // A prism: a triangulated polygon with holes between z0 and z1 (top, bottom and sides).
  // Returns false when the polygon cannot be triangulated.
  bool prism(const std::string& material, const std::vector<std::vector<Eigen::Vector2d>>& rings,
             double z0, double z1);
  // A vertical cylinder of radius r between z0 and z1, centred at the origin.
  void cylinder(const std::string& material, double r, double z0, double z1, int segments);
  // A solid with a convex side profile (x, z) extruded along y from y0 to y1.
  void extrude_profile(const std::string& material, const std::vector<Eigen::Vector2d>& profile,
                       double y0, double y1);

 private:
  std::vector<Primitive> primitives_;
};

// The signed area of a polygon (positive when counter-clockwise).
double signed_area(const std::vector<Eigen::Vector2d>& ring);

// Planar UV of point p on a face with normal n, in metres.
Eigen::Vector2d planar_uv(const Eigen::Vector3d& p, const Eigen::Vector3d& n);

// Triangulates polygons (the first the outline, the rest holes; any orientation) with the GLU
// tessellator. Out: triangles as point triples. False on failure.
// The tessellator's work for these rings: their points times the most edges that one of 64
// vertical lines across them meets (its sweep keeps that many edges in a list).
std::uint64_t triangulation_work(const std::vector<std::vector<Eigen::Vector2d>>& rings);

bool triangulate(const std::vector<std::vector<Eigen::Vector2d>>& rings,
                 std::vector<Eigen::Vector2d>* triangles);

}  // namespace storey::script::detail
