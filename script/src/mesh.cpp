// Mesh primitives of the element library: quads, boxes, prisms (GLU tessellation), cylinders.
#include "mesh.hpp"

#include <GL/glu.h>

#include <cmath>
#include <deque>
#include <limits>
#include <numbers>

namespace storey::script::detail {

std::uint32_t Primitive::add_vertex(const Eigen::Vector3d& p, const Eigen::Vector3d& n,
                                    const Eigen::Vector2d& uv) {
  const auto index = static_cast<std::uint32_t>(vertex_count());
  positions.insert(positions.end(), {static_cast<float>(p.x()), static_cast<float>(p.y()),
                                     static_cast<float>(p.z())});
  normals.insert(normals.end(),
                 {static_cast<float>(n.x()), static_cast<float>(n.y()), static_cast<float>(n.z())});
  uvs.insert(uvs.end(), {static_cast<float>(uv.x()), static_cast<float>(uv.y())});
  return index;
}

Primitive& MeshBuilder::primitive(const std::string& material) {
  for (Primitive& p : primitives_) {
    if (p.material == material) return p;
  }
  primitives_.push_back({});
  primitives_.back().material = material;
  return primitives_.back();
}

std::vector<Primitive> MeshBuilder::take() {
  std::vector<Primitive> out;
  for (Primitive& p : primitives_) {
    if (!p.indices.empty()) out.push_back(std::move(p));
  }
  primitives_.clear();
  return out;
}

Eigen::Vector2d planar_uv(const Eigen::Vector3d& p, const Eigen::Vector3d& n) {
  if (std::fabs(n.z()) > 0.7) return {p.x(), -p.y()};  // floors, ceilings, tops
  // Vertical faces: u runs along the face, v downwards so that images stand upright.
  Eigen::Vector2d t(-n.y(), n.x());
  if (t.norm() < 1e-9) t = {1.0, 0.0};
  t.normalize();
  return {p.x() * t.x() + p.y() * t.y(), -p.z()};
}

void MeshBuilder::triangle(const std::string& material, const Eigen::Vector3d& p0,
                           const Eigen::Vector3d& p1, const Eigen::Vector3d& p2,
                           const Eigen::Vector3d& normal) {
  const Eigen::Vector3d face = (p1 - p0).cross(p2 - p0);
  if (face.norm() < 1e-12) return;  // degenerate
  Primitive& prim = primitive(material);
  const Eigen::Vector3d n = normal.normalized();
  const std::uint32_t a = prim.add_vertex(p0, n, planar_uv(p0, n));
  const std::uint32_t b = prim.add_vertex(p1, n, planar_uv(p1, n));
  const std::uint32_t c = prim.add_vertex(p2, n, planar_uv(p2, n));
  if (face.dot(n) >= 0) {
    prim.indices.insert(prim.indices.end(), {a, b, c});
  } else {
    prim.indices.insert(prim.indices.end(), {a, c, b});
  }
}

void MeshBuilder::quad(const std::string& material, const Eigen::Vector3d& p0,
                       const Eigen::Vector3d& p1, const Eigen::Vector3d& p2,
                       const Eigen::Vector3d& p3, const Eigen::Vector3d& normal) {
  const Eigen::Vector3d face = (p1 - p0).cross(p2 - p0) + (p2 - p0).cross(p3 - p0);
  if (face.norm() < 1e-12) return;
  Primitive& prim = primitive(material);
  const Eigen::Vector3d n = normal.normalized();
  const std::uint32_t a = prim.add_vertex(p0, n, planar_uv(p0, n));
  const std::uint32_t b = prim.add_vertex(p1, n, planar_uv(p1, n));
  const std::uint32_t c = prim.add_vertex(p2, n, planar_uv(p2, n));
  const std::uint32_t d = prim.add_vertex(p3, n, planar_uv(p3, n));
  if (face.dot(n) >= 0) {
    prim.indices.insert(prim.indices.end(), {a, b, c, a, c, d});
  } else {
    prim.indices.insert(prim.indices.end(), {a, c, b, a, d, c});
  }
}

void MeshBuilder::box(const std::string& material, const Eigen::Vector3d& min,
                      const Eigen::Vector3d& max, double yaw) {
  const Eigen::Vector3d centre = 0.5 * (min + max);
  const Eigen::Matrix3d r = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  auto p = [&](double x, double y, double z) {
    return Eigen::Vector3d(centre + r * (Eigen::Vector3d(x, y, z) - centre));
  };
  const double x0 = min.x(), y0 = min.y(), z0 = min.z(), x1 = max.x(), y1 = max.y(), z1 = max.z();
  quad(material, p(x0, y0, z1), p(x1, y0, z1), p(x1, y1, z1), p(x0, y1, z1),
       r * Eigen::Vector3d::UnitZ());
  quad(material, p(x0, y0, z0), p(x1, y0, z0), p(x1, y1, z0), p(x0, y1, z0),
       -(r * Eigen::Vector3d::UnitZ()));
  quad(material, p(x0, y0, z0), p(x1, y0, z0), p(x1, y0, z1), p(x0, y0, z1),
       -(r * Eigen::Vector3d::UnitY()));
  quad(material, p(x0, y1, z0), p(x1, y1, z0), p(x1, y1, z1), p(x0, y1, z1),
       r * Eigen::Vector3d::UnitY());
  quad(material, p(x0, y0, z0), p(x0, y1, z0), p(x0, y1, z1), p(x0, y0, z1),
       -(r * Eigen::Vector3d::UnitX()));
  quad(material, p(x1, y0, z0), p(x1, y1, z0), p(x1, y1, z1), p(x1, y0, z1),
       r * Eigen::Vector3d::UnitX());
}

namespace {

struct TessState {
  std::vector<Eigen::Vector2d>* triangles;
  std::deque<std::array<GLdouble, 3>> combined;  // stable addresses for combine callbacks
  bool failed = false;
};

void GLAPIENTRY on_vertex(void* vertex, void* data) {
  auto* state = static_cast<TessState*>(data);
  const auto* v = static_cast<const GLdouble*>(vertex);
  state->triangles->emplace_back(v[0], v[1]);
}
void GLAPIENTRY on_combine(GLdouble coords[3], void* /*vertex_data*/[4], GLfloat /*weight*/[4],
                           void** out, void* data) {
  auto* state = static_cast<TessState*>(data);
  state->combined.push_back({coords[0], coords[1], coords[2]});
  *out = state->combined.back().data();
}
void GLAPIENTRY on_error(GLenum /*error*/, void* data) {
  static_cast<TessState*>(data)->failed = true;
}
void GLAPIENTRY on_edge_flag(GLboolean /*flag*/) {}  // forces plain GL_TRIANGLES output

}  // namespace

double signed_area(const std::vector<Eigen::Vector2d>& ring) {
  double a = 0.0;
  for (std::size_t i = 0; i < ring.size(); ++i) {
    const Eigen::Vector2d& p = ring[i];
    const Eigen::Vector2d& q = ring[(i + 1) % ring.size()];
    a += p.x() * q.y() - q.x() * p.y();
  }
  return 0.5 * a;
}

std::uint64_t triangulation_work(const std::vector<std::vector<Eigen::Vector2d>>& rings) {
  double lo = std::numeric_limits<double>::infinity(), hi = -lo;
  std::uint64_t points = 0;
  for (const auto& ring : rings) {
    points += ring.size();
    for (const Eigen::Vector2d& p : ring) lo = std::min(lo, p.x()), hi = std::max(hi, p.x());
  }
  constexpr int kLines = 64;
  std::uint64_t most = 0;
  for (int i = 0; i < kLines && hi > lo; ++i) {
    const double x = lo + (hi - lo) * (i + 0.5) / kLines;
    std::uint64_t crossings = 0;
    for (const auto& ring : rings) {
      for (std::size_t k = 0; k < ring.size(); ++k)
        crossings += (ring[k].x() < x) != (ring[(k + 1) % ring.size()].x() < x) ? 1 : 0;
    }
    most = std::max(most, crossings);
  }
  return points * std::max<std::uint64_t>(most, 2);
}

bool triangulate(const std::vector<std::vector<Eigen::Vector2d>>& rings,
                 std::vector<Eigen::Vector2d>* triangles) {
  GLUtesselator* tess = gluNewTess();
  if (tess == nullptr) return false;
  TessState state{triangles, {}, false};
  gluTessCallback(tess, GLU_TESS_VERTEX_DATA, reinterpret_cast<void(GLAPIENTRY*)()>(&on_vertex));
  gluTessCallback(tess, GLU_TESS_COMBINE_DATA, reinterpret_cast<void(GLAPIENTRY*)()>(&on_combine));
  gluTessCallback(tess, GLU_TESS_ERROR_DATA, reinterpret_cast<void(GLAPIENTRY*)()>(&on_error));
  gluTessCallback(tess, GLU_TESS_EDGE_FLAG, reinterpret_cast<void(GLAPIENTRY*)()>(&on_edge_flag));
  gluTessProperty(tess, GLU_TESS_WINDING_RULE, GLU_TESS_WINDING_ODD);
  gluTessNormal(tess, 0.0, 0.0, 1.0);
  std::vector<std::vector<std::array<GLdouble, 3>>> coords(rings.size());
  gluTessBeginPolygon(tess, &state);
  for (std::size_t r = 0; r < rings.size(); ++r) {
    gluTessBeginContour(tess);
    coords[r].reserve(rings[r].size());
    for (const Eigen::Vector2d& p : rings[r]) {
      coords[r].push_back({p.x(), p.y(), 0.0});
      gluTessVertex(tess, coords[r].back().data(), coords[r].back().data());
    }
    gluTessEndContour(tess);
  }
  gluTessEndPolygon(tess);
  gluDeleteTess(tess);
  return !state.failed && triangles->size() % 3 == 0;
}

bool MeshBuilder::prism(const std::string& material,
                        const std::vector<std::vector<Eigen::Vector2d>>& rings, double z0,
                        double z1) {
  std::vector<Eigen::Vector2d> tris;
  if (!triangulate(rings, &tris) || tris.empty()) return false;
  for (std::size_t i = 0; i + 2 < tris.size(); i += 3) {
    auto at = [&](std::size_t k, double z) { return Eigen::Vector3d(tris[k].x(), tris[k].y(), z); };
    triangle(material, at(i, z1), at(i + 1, z1), at(i + 2, z1), Eigen::Vector3d::UnitZ());
    if (z1 - z0 > 1e-9)
      triangle(material, at(i, z0), at(i + 1, z0), at(i + 2, z0), -Eigen::Vector3d::UnitZ());
  }
  if (z1 - z0 <= 1e-9) return true;
  for (std::size_t r = 0; r < rings.size(); ++r) {
    // Outward normals: the outline counter-clockwise, holes clockwise.
    const bool ccw = signed_area(rings[r]) > 0;
    const bool want_ccw = r == 0;
    const auto& ring = rings[r];
    for (std::size_t i = 0; i < ring.size(); ++i) {
      Eigen::Vector2d a = ring[i];
      Eigen::Vector2d b = ring[(i + 1) % ring.size()];
      if (ccw != want_ccw) std::swap(a, b);
      const Eigen::Vector2d d = b - a;
      if (d.norm() < 1e-9) continue;
      const Eigen::Vector3d n(d.y(), -d.x(), 0.0);
      quad(material, {a.x(), a.y(), z0}, {b.x(), b.y(), z0}, {b.x(), b.y(), z1}, {a.x(), a.y(), z1},
           n);
    }
  }
  return true;
}

void MeshBuilder::cylinder(const std::string& material, double r, double z0, double z1,
                           int segments) {
  Primitive& prim = primitive(material);
  const double step = 2.0 * std::numbers::pi / segments;
  const double circumference = 2.0 * std::numbers::pi * r;
  // Side: smooth normals, u around the circumference in metres.
  const auto side_start = static_cast<std::uint32_t>(prim.vertex_count());
  for (int i = 0; i <= segments; ++i) {
    const double a = i * step;
    const Eigen::Vector3d n(std::cos(a), std::sin(a), 0.0);
    const double u = circumference * i / segments;
    prim.add_vertex({r * n.x(), r * n.y(), z0}, n, {u, -z0});
    prim.add_vertex({r * n.x(), r * n.y(), z1}, n, {u, -z1});
  }
  for (int i = 0; i < segments; ++i) {
    const std::uint32_t b0 = side_start + 2 * i, t0 = b0 + 1, b1 = b0 + 2, t1 = b0 + 3;
    prim.indices.insert(prim.indices.end(), {b0, b1, t1, b0, t1, t0});
  }
  // Caps.
  for (int cap = 0; cap < 2; ++cap) {
    const double z = cap == 0 ? z1 : z0;
    const Eigen::Vector3d n(0, 0, cap == 0 ? 1.0 : -1.0);
    const std::uint32_t centre = prim.add_vertex({0, 0, z}, n, {0, 0});
    const auto ring = static_cast<std::uint32_t>(prim.vertex_count());
    for (int i = 0; i < segments; ++i) {
      const Eigen::Vector3d p(r * std::cos(i * step), r * std::sin(i * step), z);
      prim.add_vertex(p, n, planar_uv(p, n));
    }
    for (int i = 0; i < segments; ++i) {
      const std::uint32_t a = ring + i, b = ring + (i + 1) % segments;
      if (cap == 0) {
        prim.indices.insert(prim.indices.end(), {centre, a, b});
      } else {
        prim.indices.insert(prim.indices.end(), {centre, b, a});
      }
    }
  }
}

void MeshBuilder::extrude_profile(const std::string& material,
                                  const std::vector<Eigen::Vector2d>& profile, double y0,
                                  double y1) {
  // Profile (x, z), any orientation; made counter-clockwise seen from -y.
  std::vector<Eigen::Vector2d> ring = profile;
  if (signed_area(ring) < 0) std::reverse(ring.begin(), ring.end());
  for (std::size_t i = 1; i + 1 < ring.size(); ++i) {
    auto p = [&](std::size_t k, double y) { return Eigen::Vector3d(ring[k].x(), y, ring[k].y()); };
    triangle(material, p(0, y0), p(i, y0), p(i + 1, y0), -Eigen::Vector3d::UnitY());
    triangle(material, p(0, y1), p(i, y1), p(i + 1, y1), Eigen::Vector3d::UnitY());
  }
  for (std::size_t i = 0; i < ring.size(); ++i) {
    const Eigen::Vector2d a = ring[i];
    const Eigen::Vector2d b = ring[(i + 1) % ring.size()];
    const Eigen::Vector2d d = b - a;
    if (d.norm() < 1e-9) continue;
    // Counter-clockwise in (x, z): outward is (dz, -dx).
    const Eigen::Vector3d n(d.y(), 0.0, -d.x());
    quad(material, {a.x(), y0, a.y()}, {b.x(), y0, b.y()}, {b.x(), y1, b.y()}, {a.x(), y1, a.y()},
         n);
  }
}

}  // namespace storey::script::detail
