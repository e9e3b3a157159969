// The element library: each element kind turned into triangle meshes in its own frame, and the
// materials they use resolved into definitions with their texture images.
#include <assimp/material.h>
#include <assimp/postprocess.h>
#include <assimp/scene.h>
#include <fmt/format.h>
#include <stb/stb_image.h>
#include <assimp/Importer.hpp>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <unordered_map>
#include <unordered_set>

#include "build.hpp"
#include "params.hpp"
#include "regular_file_system.hpp"
#include "storey/core/file_io.hpp"

#include "storey/core/angles.hpp"

namespace storey::script::detail {
namespace {

using Eigen::Vector2d;
using Eigen::Vector3d;

double srgb_to_linear(double c) {
  return c <= 0.04045 ? c / 12.92 : std::pow((c + 0.055) / 1.055, 2.4);
}

Eigen::Quaterniond yaw_rotation(double yaw) {
  return Eigen::Quaterniond(Eigen::AngleAxisd(yaw, Vector3d::UnitZ()));
}

void flip(Primitive& p) {
  for (std::size_t i = 0; i + 2 < p.indices.size(); i += 3)
    std::swap(p.indices[i + 1], p.indices[i + 2]);
  for (float& n : p.normals) n = -n;
}

struct Opening {
  double u0, u1, v0, v1;  // along the wall from `from`; height above the wall's bottom
};

// A wall: a box along x with rectangular openings cut through it (reveals included).
void wall_mesh(MeshBuilder& mb, const std::string& m, double length, double thickness,
               double height, std::vector<Opening> openings) {
  const double y0 = -thickness / 2, y1 = thickness / 2;
  std::vector<double> xs = {0.0, length};
  for (Opening& o : openings) {
    o.v0 = std::clamp(o.v0, 0.0, height);
    o.v1 = std::clamp(o.v1, 0.0, height);
    xs.push_back(o.u0);
    xs.push_back(o.u1);
  }
  std::sort(xs.begin(), xs.end());
  xs.erase(
      std::unique(xs.begin(), xs.end(), [](double a, double b) { return std::fabs(a - b) < 1e-9; }),
      xs.end());
  // Solid vertical intervals of each slab between consecutive breakpoints.
  auto solid = [&](double xa, double xb) {
    std::vector<std::pair<double, double>> cuts;
    for (const Opening& o : openings) {
      if (o.u0 <= xa + 1e-9 && o.u1 >= xb - 1e-9) cuts.emplace_back(o.v0, o.v1);
    }
    std::sort(cuts.begin(), cuts.end());
    std::vector<std::pair<double, double>> out;
    double z = 0.0;
    for (const auto& [c0, c1] : cuts) {
      if (c0 > z + 1e-9) out.emplace_back(z, c0);
      z = std::max(z, c1);
    }
    if (z < height - 1e-9) out.emplace_back(z, height);
    return out;
  };
  for (std::size_t i = 0; i + 1 < xs.size(); ++i) {
    const double xa = xs[i], xb = xs[i + 1];
    const auto parts = solid(xa, xb);
    for (const auto& [za, zb] : parts) {
      mb.quad(m, {xa, y0, za}, {xb, y0, za}, {xb, y0, zb}, {xa, y0, zb}, -Vector3d::UnitY());
      mb.quad(m, {xa, y1, za}, {xb, y1, za}, {xb, y1, zb}, {xa, y1, zb}, Vector3d::UnitY());
    }
    if (!parts.empty() && parts.back().second >= height - 1e-9) {
      mb.quad(m, {xa, y0, height}, {xb, y0, height}, {xb, y1, height}, {xa, y1, height},
              Vector3d::UnitZ());
    }
    if (!parts.empty() && parts.front().first <= 1e-9) {
      mb.quad(m, {xa, y0, 0}, {xb, y0, 0}, {xb, y1, 0}, {xa, y1, 0}, -Vector3d::UnitZ());
    }
    if (i == 0) {
      for (const auto& [za, zb] : parts) {
        mb.quad(m, {0, y0, za}, {0, y1, za}, {0, y1, zb}, {0, y0, zb}, -Vector3d::UnitX());
      }
    }
    if (i + 2 == xs.size()) {
      for (const auto& [za, zb] : parts) {
        mb.quad(m, {length, y0, za}, {length, y1, za}, {length, y1, zb}, {length, y0, zb},
                Vector3d::UnitX());
      }
    }
  }
  for (const Opening& o : openings) {
    if (o.u0 > 1e-9) {
      mb.quad(m, {o.u0, y0, o.v0}, {o.u0, y1, o.v0}, {o.u0, y1, o.v1}, {o.u0, y0, o.v1},
              Vector3d::UnitX());
    }
    if (o.u1 < length - 1e-9) {
      mb.quad(m, {o.u1, y0, o.v0}, {o.u1, y1, o.v0}, {o.u1, y1, o.v1}, {o.u1, y0, o.v1},
              -Vector3d::UnitX());
    }
    if (o.v1 < height - 1e-9) {
      mb.quad(m, {o.u0, y0, o.v1}, {o.u1, y0, o.v1}, {o.u1, y1, o.v1}, {o.u0, y1, o.v1},
              -Vector3d::UnitZ());
    }
    if (o.v0 > 1e-9) {
      mb.quad(m, {o.u0, y0, o.v0}, {o.u1, y0, o.v0}, {o.u1, y1, o.v0}, {o.u0, y1, o.v0},
              Vector3d::UnitZ());
    }
  }
}

struct LoadedModel {
  bool ok = false;
  std::vector<Primitive> primitives;  // z up, metres as in the file
  std::vector<MaterialDefinition> materials;
};

class SceneBuilder {
 public:
  SceneBuilder(const Scene& scene, BuiltScene* out, DiagnosticList& diagnostics,
               const std::function<void(double)>& progress)
      : scene_(scene), out_(*out), diagnostics_(diagnostics), progress_(progress) {}

  bool run() {
    // Openings by wall, for cutting them in wall meshes.
    for (const Element& e : scene_.elements()) {
      if (e.kind() == "door" || e.kind() == "window") openings_[text(e, "wall")].push_back(&e);
    }
    const std::size_t total = scene_.elements().size();
    std::size_t done = 0;
    for (const Element& e : scene_.elements()) {
      if (progress_ && ++done % 1024 == 0)
        progress_(static_cast<double>(done) / static_cast<double>(total));
      ElementGeometry g;
      g.element = &e;
      g.level = level_of(scene_, e);
      // Elements placed by at/yaw/base whose other parameters are all alike have the same mesh
      // in their own frame: it is built once (a scene of 100k desks builds one desk).
      const std::string key = shape_key(e);
      if (auto cached = shapes_.find(key); !key.empty() && cached != shapes_.end()) {
        place(e, g);
        g.mesh = cached->second;
      } else {
        MeshBuilder mb;
        if (!build(e, g, mb)) continue;
        // An element whose geometry is all cut away (a wall filled by its door) keeps its node.
        std::vector<Primitive> primitives = mb.take();
        if (!primitives.empty()) g.mesh = share(std::move(primitives));
        if (!key.empty()) shapes_[key] = g.mesh;
      }
      for (const Primitive& p : g.primitives()) {
        if (!resolve_material(p.material, e)) return false;
        triangles_ += p.indices.size() / 3;
      }
      if (triangles_ > Limits{}.max_triangles) {
        diagnostics_.error(e.location(), fmt::format("the scene has more than {} triangles",
                                                     Limits{}.max_triangles));
        return false;
      }
      out_.geometries.push_back(std::move(g));
    }
    return !diagnostics_.has_errors();
  }

 private:
  std::string material(const Element& e, const char* name = "material") { return text(e, name); }

  // The pose of an element placed by at, yaw and base.
  static void place(const Element& e, ElementGeometry& g) {
    if (e.spec().find("at") == nullptr) return;
    const Vector2d at = point2(e, "at");
    g.translation = {at.x(), at.y(), e.spec().find("base") != nullptr ? number(e, "base") : 0.0};
    g.rotation = yaw_rotation(number(e, "yaw"));
  }

  // What an element's mesh depends on, for kinds whose pose is all in at, yaw and base; empty
  // for the others (walls with their openings, slabs, doors, windows, models).
  static std::string shape_key(const Element& e) {
    static const std::unordered_set<std::string> kPlaced = {
        "box", "column", "desk", "table", "chair", "cabinet", "shelf", "stairs", "ramp", "step"};
    if (!kPlaced.contains(e.kind())) return "";
    std::string key = e.kind();
    for (const ParamSpec& p : e.spec().params) {
      if (p.name == "at" || p.name == "yaw" || p.name == "base" || p.name == "level" ||
          p.name == "to")
        continue;
      if (const Value* v = e.value(p.name)) key += "|" + v->to_source();
    }
    return key;
  }

  // The shared copy of a mesh identical to this one, or this one made shareable.
  std::shared_ptr<const std::vector<Primitive>> share(std::vector<Primitive> primitives) {
    std::uint64_t h = 1469598103934665603ULL;  // FNV-1a over materials and vertex data
    auto mix = [&](const void* data, std::size_t size) {
      const auto* b = static_cast<const unsigned char*>(data);
      for (std::size_t i = 0; i < size; ++i) h = (h ^ b[i]) * 1099511628211ULL;
    };
    for (const Primitive& p : primitives) {
      mix(p.material.data(), p.material.size());
      mix(p.positions.data(), p.positions.size() * sizeof(float));
      mix(p.normals.data(), p.normals.size() * sizeof(float));
      mix(p.uvs.data(), p.uvs.size() * sizeof(float));
      mix(p.indices.data(), p.indices.size() * sizeof(std::uint32_t));
    }
    auto& candidates = meshes_[h];
    for (const auto& candidate : candidates) {
      if (same(*candidate, primitives)) return candidate;
    }
    candidates.push_back(std::make_shared<const std::vector<Primitive>>(std::move(primitives)));
    return candidates.back();
  }

  static bool same(const std::vector<Primitive>& a, const std::vector<Primitive>& b) {
    if (a.size() != b.size()) return false;
    for (std::size_t i = 0; i < a.size(); ++i) {
      if (a[i].material != b[i].material || a[i].positions != b[i].positions ||
          a[i].normals != b[i].normals || a[i].uvs != b[i].uvs || a[i].indices != b[i].indices) {
        return false;
      }
    }
    return true;
  }

  bool build(const Element& e, ElementGeometry& g, MeshBuilder& mb) {
    const std::string& k = e.kind();
    if (k == "level" || k == "material" || k == "view" || k == "path") return false;
    if (k == "wall") return build_wall(e, g, mb);
    if (k == "floor" || k == "ceiling") return build_slab(e, mb);
    if (k == "door") return build_door(e, g, mb);
    if (k == "window") return build_window(e, g, mb);
    if (k == "model") return build_model(e, g, mb);
    place(e, g);
    const std::string m = material(e);
    if (k == "stairs") {
      const int n = static_cast<int>(number(e, "count"));
      const double r = number(e, "rise"), t = number(e, "tread"), w = number(e, "width");
      const double dz = r * n;
      for (int i = 1; i <= n; ++i) {
        // Up: step i stands from the level to i risers. Down: from the lower level to i risers
        // below the start; the last riser drops onto the lower level itself.
        if (r < 0 && i == n) break;
        mb.box(m, {(i - 1) * t, -w / 2, r > 0 ? 0.0 : dz}, {i * t, w / 2, i * r});
      }
      return true;
    }
    if (k == "ramp") {
      const double dz = number(e, "rise"), len = number(e, "length"), w = number(e, "width");
      if (dz > 0) {
        mb.extrude_profile(m, {{0, 0}, {len, 0}, {len, dz}}, -w / 2, w / 2);
      } else {
        mb.extrude_profile(m, {{0, 0}, {0, dz}, {len, dz}}, -w / 2, w / 2);
      }
      return true;
    }
    if (k == "step") {
      const double r = number(e, "rise"), w = number(e, "width"), d = number(e, "depth");
      if (r < 0) {
        mb.box(m, {-d, -w / 2, r}, {0, w / 2, 0});
      } else {
        mb.box(m, {0, -w / 2, 0}, {d, w / 2, r});
      }
      return true;
    }
    if (k == "column") {
      const double h = number(e, "height");
      const double radius = number(e, "radius");
      if (radius > 0) {
        mb.cylinder(m, radius, 0.0, h, 24);
      } else {
        const Vector2d s = point2(e, "size");
        mb.box(m, {-s.x() / 2, -s.y() / 2, 0}, {s.x() / 2, s.y() / 2, h});
      }
      return true;
    }
    if (k == "box") {
      const Vector3d s = point3(e, "size");
      mb.box(m, {-s.x() / 2, -s.y() / 2, 0}, {s.x() / 2, s.y() / 2, s.z()});
      return true;
    }
    return build_furniture(e, mb, m);
  }

  bool build_wall(const Element& e, ElementGeometry& g, MeshBuilder& mb) {
    const Vector2d from = point2(e, "from"), to = point2(e, "to");
    const Vector2d d = to - from;
    const double length = d.norm();
    const double base = number(e, "base");
    g.translation = {from.x(), from.y(), base};
    g.rotation = yaw_rotation(std::atan2(d.y(), d.x()));
    std::vector<Opening> openings;
    for (const Element* o : openings_[e.id()]) {
      const double offset = number(*o, "offset"), width = number(*o, "width");
      const auto [v0, v1] = opening_heights(*o, e);
      openings.push_back({offset - width / 2, offset + width / 2, v0 - base, v1 - base});
    }
    wall_mesh(mb, material(e), length, number(e, "thickness"), number(e, "height"), openings);
    return true;
  }

  bool build_slab(const Element& e, MeshBuilder& mb) {
    std::vector<std::vector<Vector2d>> rings = {polygon(*e.value("points"))};
    for (const Value& hole : e.value("holes")->items) rings.push_back(polygon(hole));
    const double thickness = number(e, "thickness");
    double z0 = 0, z1 = 0;
    if (e.kind() == "floor") {
      z1 = number(e, "elevation");
      z0 = z1 - thickness;
    } else {
      z0 = number(e, "height");
      z1 = z0 + thickness;
    }
    const std::string m = material(e);
    const std::uint64_t work = triangulation_work(rings);
    if (work > Limits{}.max_triangulation_work) {
      std::size_t points = 0;
      for (const auto& ring : rings) points += ring.size();
      diagnostics_.error(
          e.location_of("points"),
          fmt::format("{} '{}': its outline is too jagged to triangulate: {} points, and one line "
                      "across it meets {} edges (their product may be at most {}); simplify it",
                      e.kind(), e.id(), points, work / points, Limits{}.max_triangulation_work));
      return false;
    }
    if (!mb.prism(m, rings, z0, z1)) {
      diagnostics_.error(
          e.location_of("points"),
          fmt::format("{} '{}': its outline and holes cannot be triangulated", e.kind(), e.id()));
      return false;
    }
    if (e.kind() == "ceiling" && thickness <= 0) flip(mb.primitive(m));  // a plane facing down
    return true;
  }

  bool build_door(const Element& e, ElementGeometry& g, MeshBuilder& mb) {
    const Element& wall = *scene_.find(text(e, "wall"));
    const Vector2d from = point2(wall, "from"), d = (point2(wall, "to") - from).normalized();
    const double wall_yaw = std::atan2(d.y(), d.x());
    const double offset = number(e, "offset"), width = number(e, "width");
    const bool at_end = text(e, "hinge") == "end";
    const double u = at_end ? offset + width / 2 : offset - width / 2;
    const double bottom = std::max(0.0, number(wall, "base"));
    const Vector2d hinge = from + u * d;
    g.translation = {hinge.x(), hinge.y(), bottom};
    // Hinged at the end jamb the leaf points back along the wall; `open` swings it to the
    // wall's left (+y of the wall) in both cases.
    const double open = number(e, "open");
    g.rotation = yaw_rotation(at_end ? wall_yaw + kPi - open : wall_yaw + open);
    const double t = number(e, "leaf_thickness");
    const double clearance = 0.005;  // m; the leaf is a little smaller than its opening
    mb.box(material(e), {clearance, -t / 2, clearance},
           {width - clearance, t / 2, number(e, "height") - bottom - clearance});
    // A handle on both faces, at the usual height.
    const double hy = 1.0 - bottom;
    if (hy > 0.1 && hy < number(e, "height") - bottom) {
      mb.box("metal", {width - 0.1, -t / 2 - 0.05, hy - 0.01},
             {width - 0.06, t / 2 + 0.05, hy + 0.01});
    }
    return true;
  }

  bool build_window(const Element& e, ElementGeometry& g, MeshBuilder& mb) {
    const Element& wall = *scene_.find(text(e, "wall"));
    const Vector2d from = point2(wall, "from"), d = (point2(wall, "to") - from).normalized();
    const Vector2d centre = from + number(e, "offset") * d;
    g.translation = {centre.x(), centre.y(), number(e, "sill")};
    g.rotation = yaw_rotation(std::atan2(d.y(), d.x()));
    const double w = number(e, "width"), h = number(e, "height"), f = number(e, "frame");
    const double depth = std::min(number(wall, "thickness"), 0.08);
    const std::string fm = material(e, "frame_material");
    if (f > 0 && 2 * f < std::min(w, h)) {
      mb.box(fm, {-w / 2, -depth / 2, 0}, {w / 2, depth / 2, f});
      mb.box(fm, {-w / 2, -depth / 2, h - f}, {w / 2, depth / 2, h});
      mb.box(fm, {-w / 2, -depth / 2, f}, {-w / 2 + f, depth / 2, h - f});
      mb.box(fm, {w / 2 - f, -depth / 2, f}, {w / 2, depth / 2, h - f});
    }
    const double inset = 2 * f < std::min(w, h) ? f : 0.0;
    mb.box(material(e), {-w / 2 + inset, -0.004, inset}, {w / 2 - inset, 0.004, h - inset});
    return true;
  }

  bool build_furniture(const Element& e, MeshBuilder& mb, const std::string& m) {
    const double W = number(e, "width"), D = number(e, "depth"), H = number(e, "height");
    const double x0 = -W / 2, x1 = W / 2, y0 = -D / 2, y1 = D / 2;
    const std::string& k = e.kind();
    if (k == "desk") {
      const double top = std::min(0.03, H / 4), side = std::min(0.025, W / 8);
      mb.box(m, {x0, y0, H - top}, {x1, y1, H});
      mb.box(m, {x0, y0 + 0.02, 0}, {x0 + side, y1 - 0.02, H - top});
      mb.box(m, {x1 - side, y0 + 0.02, 0}, {x1, y1 - 0.02, H - top});
      mb.box(m, {x0 + side, y1 - 0.04, H * 0.35}, {x1 - side, y1 - 0.02, H - top});
    } else if (k == "table") {
      const double top = std::min(0.04, H / 4), leg = std::min(0.05, std::min(W, D) / 5);
      const double inset = std::min(0.05, std::min(W, D) / 10);
      mb.box(m, {x0, y0, H - top}, {x1, y1, H});
      for (int i = 0; i < 4; ++i) {
        const double lx = i % 2 == 0 ? x0 + inset : x1 - inset - leg;
        const double ly = i / 2 == 0 ? y0 + inset : y1 - inset - leg;
        mb.box(m, {lx, ly, 0}, {lx + leg, ly + leg, H - top});
      }
    } else if (k == "chair") {
      const double seat = std::min(0.45, H * 0.5), board = std::min(0.04, seat / 4);
      const double leg = std::min(0.035, std::min(W, D) / 5), back = std::min(0.04, D / 5);
      mb.box(m, {x0, y0, seat - board}, {x1, y1, seat});
      for (int i = 0; i < 4; ++i) {
        const double lx = i % 2 == 0 ? x0 : x1 - leg;
        const double ly = i / 2 == 0 ? y0 : y1 - leg;
        mb.box(m, {lx, ly, 0}, {lx + leg, ly + leg, seat - board});
      }
      if (H > seat + 0.01) mb.box(m, {x0, y1 - back, seat}, {x1, y1, H});
    } else if (k == "cabinet") {
      const double plinth = std::min(0.08, H / 6), gap = 0.004, door = 0.015;
      mb.box(m, {x0 + 0.03, y0 + 0.03, 0}, {x1 - 0.03, y1, plinth});
      mb.box(m, {x0, y0 + door, plinth}, {x1, y1, H});
      for (int i = 0; i < 2; ++i) {
        const double a = i == 0 ? x0 : gap / 2, b = i == 0 ? -gap / 2 : x1;
        mb.box(m, {a, y0, plinth + gap}, {b, y0 + door, H - gap});
        const double hx = i == 0 ? -0.05 : 0.03;
        mb.box("metal", {hx, y0 - 0.02, H * 0.55}, {hx + 0.02, y0, H * 0.55 + 0.12});
      }
    } else if (k == "shelf") {
      const double t = std::min(0.02, W / 10);
      const int boards = static_cast<int>(number(e, "boards"));
      mb.box(m, {x0, y0, 0}, {x0 + t, y1, H});
      mb.box(m, {x1 - t, y0, 0}, {x1, y1, H});
      mb.box(m, {x0 + t, y1 - 0.01, 0}, {x1 - t, y1, H});
      for (int i = 0; i < boards; ++i) {
        const double z = boards == 1 ? 0.0 : i * (H - t) / (boards - 1);
        mb.box(m, {x0 + t, y0, z}, {x1 - t, y1 - 0.01, z + t});
      }
    }
    return true;
  }

  bool build_model(const Element& e, ElementGeometry& g, MeshBuilder& mb) {
    const std::string file = resolve_file(e, "file");
    const std::string up = text(e, "up");
    const std::string key = file + "|" + up;
    auto found = models_.find(key);
    if (found == models_.end()) found = models_.emplace(key, load_model(e, file, up == "y")).first;
    const LoadedModel& model = found->second;
    if (!model.ok) return false;
    const Vector2d at = point2(e, "at");
    g.translation = {at.x(), at.y(), number(e, "base")};
    g.rotation = Eigen::AngleAxisd(number(e, "yaw"), Vector3d::UnitZ()) *
                 Eigen::AngleAxisd(number(e, "pitch"), Vector3d::UnitY()) *
                 Eigen::AngleAxisd(number(e, "roll"), Vector3d::UnitX());
    g.scale = point3(e, "scale");
    const Value* override_material = e.value("material");
    for (const Primitive& p : model.primitives) {
      Primitive& target =
          mb.primitive(override_material != nullptr ? override_material->text : p.material);
      const auto base = static_cast<std::uint32_t>(target.vertex_count());
      target.positions.insert(target.positions.end(), p.positions.begin(), p.positions.end());
      target.normals.insert(target.normals.end(), p.normals.begin(), p.normals.end());
      target.uvs.insert(target.uvs.end(), p.uvs.begin(), p.uvs.end());
      for (std::uint32_t i : p.indices) target.indices.push_back(base + i);
    }
    return true;
  }

  LoadedModel load_model(const Element& e, const std::string& file, bool y_up) {
    LoadedModel model;
    Assimp::Importer importer;
    auto* files = new RegularFileSystem;  // a FIFO or a device is refused, never read forever
    importer.SetIOHandler(files);         // the importer owns it
    const aiScene* ai = importer.ReadFile(
        file, aiProcess_Triangulate | aiProcess_GenSmoothNormals | aiProcess_PreTransformVertices |
                  aiProcess_SortByPType | aiProcess_ValidateDataStructure);
    if (ai == nullptr || ai->mRootNode == nullptr) {
      diagnostics_.error(
          e.location_of("file"),
          fmt::format("model '{}': cannot read '{}': {}", e.id(), file,
                      files->refused().empty() ? importer.GetErrorString() : files->refused()));
      return model;
    }
    for (unsigned mi = 0; mi < ai->mNumMaterials; ++mi) {
      MaterialDefinition def;
      // Named by the file as the script wrote it, so that the output does not depend on the
      // directory storey ran in; the resolved path tells two same-named files apart.
      const std::string& written = text(e, "file");
      auto [known, inserted] = model_names_.emplace(written, file);
      def.id = fmt::format("{}#{}", inserted || known->second == file ? written : file, mi);
      aiColor4D c(0.8f, 0.8f, 0.8f, 1.0f);
      if (ai->mMaterials[mi]->Get(AI_MATKEY_BASE_COLOR, c) != AI_SUCCESS) {
        ai->mMaterials[mi]->Get(AI_MATKEY_COLOR_DIFFUSE, c);
      }
      def.color = {std::clamp<double>(c.r, 0, 1), std::clamp<double>(c.g, 0, 1),
                   std::clamp<double>(c.b, 0, 1), std::clamp<double>(c.a, 0, 1)};
      def.blend = def.color.w() < 1.0;
      model.materials.push_back(def);
    }
    std::vector<Primitive> by_material(ai->mNumMaterials);
    for (unsigned mi = 0; mi < ai->mNumMaterials; ++mi)
      by_material[mi].material = model.materials[mi].id;
    for (unsigned i = 0; i < ai->mNumMeshes; ++i) {
      const aiMesh* mesh = ai->mMeshes[i];
      if (!(mesh->mPrimitiveTypes & aiPrimitiveType_TRIANGLE) ||
          mesh->mMaterialIndex >= by_material.size())
        continue;
      Primitive& p = by_material[mesh->mMaterialIndex];
      const auto base = static_cast<std::uint32_t>(p.vertex_count());
      for (unsigned v = 0; v < mesh->mNumVertices; ++v) {
        const aiVector3D& a = mesh->mVertices[v];
        const aiVector3D n = mesh->mNormals != nullptr ? mesh->mNormals[v] : aiVector3D(0, 0, 1);
        // y-up files: (x, y, z) becomes (x, -z, y) so that their up is our z.
        const Vector3d pos = y_up ? Vector3d(a.x, -a.z, a.y) : Vector3d(a.x, a.y, a.z);
        Vector3d nrm = y_up ? Vector3d(n.x, -n.z, n.y) : Vector3d(n.x, n.y, n.z);
        if (nrm.norm() < 1e-9) nrm = Vector3d::UnitZ();
        Vector2d uv = Vector2d::Zero();
        if (mesh->HasTextureCoords(0))
          uv = {mesh->mTextureCoords[0][v].x, 1.0 - mesh->mTextureCoords[0][v].y};
        p.add_vertex(pos, nrm.normalized(), uv);
      }
      for (unsigned f = 0; f < mesh->mNumFaces; ++f) {
        const aiFace& face = mesh->mFaces[f];
        if (face.mNumIndices != 3) continue;
        for (unsigned k = 0; k < 3; ++k) p.indices.push_back(base + face.mIndices[k]);
      }
    }
    for (Primitive& p : by_material) {
      if (!p.indices.empty()) model.primitives.push_back(std::move(p));
    }
    if (model.primitives.empty()) {
      diagnostics_.error(e.location_of("file"),
                         fmt::format("model '{}': '{}' has no triangles", e.id(), file));
      return model;
    }
    for (const MaterialDefinition& def : model.materials) model_materials_[def.id] = def;
    model.ok = true;
    return model;
  }

  // ---- materials ----------------------------------------------------------------------------
  static Eigen::Vector3d rgb(const Value& v) {
    return {v.items[0].number, v.items[1].number, v.items[2].number};
  }

  static MaterialDefinition builtin(const std::string& id, std::string* pattern,
                                    Eigen::Vector3d* srgb) {
    MaterialDefinition def;
    def.id = id;
    struct Builtin {
      const char* id;
      const char* pattern;
      Eigen::Vector3d color;  // sRGB 0..1
      double size, roughness, metallic, opacity;
    };
    static const Builtin kBuiltins[] = {
        {"default", "none", {0.69, 0.69, 0.69}, 1.0, 0.8, 0.0, 1.0},
        {"plaster", "plaster", {0.91, 0.89, 0.85}, 2.0, 0.9, 0.0, 1.0},
        {"brick", "brick", {0.63, 0.32, 0.22}, 0.6, 0.85, 0.0, 1.0},
        {"wood", "wood", {0.62, 0.44, 0.27}, 1.2, 0.6, 0.0, 1.0},
        {"tiles", "tiles", {0.85, 0.84, 0.8}, 0.6, 0.4, 0.0, 1.0},
        {"carpet", "carpet", {0.33, 0.38, 0.48}, 0.5, 1.0, 0.0, 1.0},
        {"concrete", "concrete", {0.6, 0.6, 0.58}, 2.0, 0.9, 0.0, 1.0},
        {"glass", "none", {0.66, 0.78, 0.85}, 1.0, 0.05, 0.0, 0.3},
        {"metal", "none", {0.56, 0.6, 0.63}, 1.0, 0.35, 1.0, 1.0},
    };
    for (const Builtin& b : kBuiltins) {
      if (id != b.id) continue;
      *pattern = b.pattern;
      *srgb = b.color;
      def.size = {b.size, b.size};
      def.roughness = b.roughness;
      def.metallic = b.metallic;
      def.color.w() = b.opacity;
      def.blend = b.opacity < 1.0;
      def.double_sided = b.opacity < 1.0;
    }
    return def;
  }

  bool resolve_material(const std::string& id, const Element& user) {
    if (out_.materials.contains(id)) return true;
    if (auto m = model_materials_.find(id); m != model_materials_.end()) {
      MaterialDefinition def = m->second;
      def.color = {srgb_to_linear(def.color.x()), srgb_to_linear(def.color.y()),
                   srgb_to_linear(def.color.z()), def.color.w()};
      out_.materials[id] = def;
      return true;
    }
    std::string pattern = "none";
    Eigen::Vector3d srgb(0.8, 0.8, 0.8);
    std::uint32_t seed = 1;
    std::string texture;
    bool color_given = true;
    MaterialDefinition def;
    const Element* element = scene_.find(id);
    if (element != nullptr && element->kind() == "material") {
      def.id = id;
      pattern = text(*element, "pattern");
      srgb = rgb(*element->value("color"));
      color_given = element->find_given("color") != nullptr;
      const Value& c = *element->value("color");
      def.color.w() = c.items.size() > 3 ? c.items[3].number : 1.0;
      def.color.w() *= number(*element, "opacity");
      def.blend = def.color.w() < 1.0;
      def.double_sided = def.blend;
      def.roughness = number(*element, "roughness");
      def.metallic = number(*element, "metallic");
      def.size = point2(*element, "size");
      seed = static_cast<std::uint32_t>(number(*element, "seed"));
      if (!text(*element, "texture").empty()) texture = resolve_file(*element, "texture");
      if (pattern != "none") {
        // A pattern without a colour or size of its own looks like the built-in of that name.
        std::string unused;
        Eigen::Vector3d builtin_color;
        const MaterialDefinition b = builtin(pattern, &unused, &builtin_color);
        if (!color_given) srgb = builtin_color;
        if (element->find_given("size") == nullptr) def.size = b.size;
        if (element->find_given("roughness") == nullptr) def.roughness = b.roughness;
      }

    } else {
      def = builtin(id, &pattern, &srgb);
      if (def.id.empty()) {
        diagnostics_.error(user.location(), fmt::format("no material '{}'", id));
        return false;
      }
    }
    if (!texture.empty()) {
      std::string why;
      std::optional<std::string> bytes = read_file(texture, &why);
      int w = 0, h = 0, channels = 0;
      if (!bytes) {
        diagnostics_.error(
            element->location_of("texture"),
            fmt::format("material '{}': cannot read texture '{}': {}", id, texture, why));
        return false;
      }
      const bool png = bytes->size() > 8 && bytes->compare(0, 8, "\x89PNG\r\n\x1a\n") == 0;
      const bool jpeg = bytes->size() > 3 && static_cast<unsigned char>((*bytes)[0]) == 0xFF &&
                        static_cast<unsigned char>((*bytes)[1]) == 0xD8;
      const bool info =
          (png || jpeg) &&
          stbi_info_from_memory(reinterpret_cast<const stbi_uc*>(bytes->data()),
                                static_cast<int>(bytes->size()), &w, &h, &channels) != 0;
      // The size from the header (stb's own check refuses a PNG over 2^30 bytes without saying
      // why, so a PNG's IHDR is read here): a texture that claims 100000 x 100000 pixels would be
      // embedded and then fail in every renderer.
      std::uint64_t width = static_cast<std::uint64_t>(std::max(w, 0));
      std::uint64_t height = static_cast<std::uint64_t>(std::max(h, 0));
      if (png && bytes->size() >= 24 && bytes->compare(12, 4, "IHDR") == 0) {
        width = height = 0;
        for (std::size_t i = 0; i < 4; ++i) {
          width = (width << 8) | static_cast<unsigned char>((*bytes)[16 + i]);
          height = (height << 8) | static_cast<unsigned char>((*bytes)[20 + i]);
        }
      }
      if ((png || jpeg) && width * height > Limits{}.max_texture_pixels) {
        diagnostics_.error(element->location_of("texture"),
                           fmt::format("material '{}': texture '{}' is {} x {} pixels; at most {} "
                                       "pixels are allowed",
                                       id, texture, width, height, Limits{}.max_texture_pixels));
        return false;
      }
      if (!info) {
        diagnostics_.error(
            element->location_of("texture"),
            fmt::format("material '{}': texture '{}' is not a PNG or JPEG image", id, texture));
        return false;
      }
      def.image = std::move(*bytes);
      def.image_mime = png ? "image/png" : "image/jpeg";
      if (!color_given) srgb = {1.0, 1.0, 1.0};
      def.color.head<3>() = Eigen::Vector3d(srgb_to_linear(srgb.x()), srgb_to_linear(srgb.y()),
                                            srgb_to_linear(srgb.z()));
    } else if (pattern != "none") {
      // The pattern carries the colour; the factor stays white.
      def.image = synthesize_texture(pattern, srgb, seed);
      def.image_mime = "image/png";
      def.pattern = pattern;
      def.seed = seed;
      def.color.head<3>() = Eigen::Vector3d::Ones();
    } else {
      def.color.head<3>() = Eigen::Vector3d(srgb_to_linear(srgb.x()), srgb_to_linear(srgb.y()),
                                            srgb_to_linear(srgb.z()));
    }
    out_.materials[id] = std::move(def);
    return true;
  }

  const Scene& scene_;
  BuiltScene& out_;
  DiagnosticList& diagnostics_;
  const std::function<void(double)>& progress_;
  std::unordered_map<std::string, std::vector<const Element*>> openings_;
  std::map<std::string, LoadedModel> models_;
  std::map<std::string, MaterialDefinition> model_materials_;
  std::map<std::string, std::string> model_names_;  // file as written -> resolved path
  std::uint64_t triangles_ = 0;
  std::unordered_map<std::uint64_t, std::vector<std::shared_ptr<const std::vector<Primitive>>>>
      meshes_;
  std::unordered_map<std::string, std::shared_ptr<const std::vector<Primitive>>> shapes_;
};

}  // namespace

bool build_scene(const Scene& scene, BuiltScene* out, DiagnosticList& diagnostics,
                 const std::function<void(double)>& progress) {
  return SceneBuilder(scene, out, diagnostics, progress).run();
}

}  // namespace storey::script::detail
