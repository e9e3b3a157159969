// Whole-scene checks after the script has run: references, derived parameters, openings inside
// their walls, stairs that fit their levels. Each error points at the parameter to fix.
#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <numbers>

#include "interpreter.hpp"
#include "mesh.hpp"
#include "params.hpp"
#include "storey/core/file_io.hpp"

#include "storey/core/angles.hpp"

namespace storey::script::detail {
namespace {

constexpr double kTypicalRise = 0.175;  // m; a comfortable riser (0.15..0.19 in building codes)
constexpr double kMaxRise = 0.3;        // m; higher steps are an error, not a staircase
constexpr double kMaxTrajectorySeconds = 1e6;  // about 11 days of recording

std::string fmt_m(double v) {
  return fmt::format("{:.3g} m", v);
}

class Validator {
 public:
  Validator(Scene& scene, const InterpretInfo& info, const Limits& limits,
            DiagnosticList& diagnostics)
      : scene_(scene), info_(info), limits_(limits), diagnostics_(diagnostics) {}

  void run() {
    has_levels_ = scene_.first_level() != nullptr;
    if (!has_levels_) {
      // Without levels, "ground" names the implicit level; an element may not take that id.
      if (const Element* ground = scene_.find(kImplicitLevelId)) {
        diagnostics_.error(ground->location(),
                           fmt::format("'{}' names the implicit level of a script without levels; "
                                       "choose another id",
                                       kImplicitLevelId));
      }
    }
    for (Element& e : scene_.mutable_elements()) {
      if (info_.poisoned.contains(e.id())) continue;
      check_references(e);
    }
    for (Element& e : scene_.mutable_elements()) {
      if (info_.poisoned.contains(e.id())) continue;
      const std::string& k = e.kind();
      if (k == "wall") check_wall(e);
      if (k == "floor" || k == "ceiling") check_slab(e);
      if (k == "column" || k == "ceiling") derive_height(e);
      if (k == "stairs") check_stairs(e);
      if (k == "ramp") check_ramp(e);
      if (k == "step") check_step(e);
      if (k == "view") check_view(e);
      if (k == "material" && !text(e, "texture").empty() && text(e, "pattern") != "none") {
        error(
            e, "pattern",
            fmt::format("material '{}' gives both a texture file and a pattern; give one", e.id()));
      }
      if (k == "path") check_path(e);
    }
    check_openings();
    if (!scene_.start().empty()) {
      const Element* s = scene_.find(scene_.start());
      if (s == nullptr || (s->kind() != "view" && s->kind() != "path")) {
        diagnostics_.error(info_.start_location,
                           fmt::format("navigate start: no view or path '{}'", scene_.start()));
      }
    }
  }

 private:
  void error(const Element& e, std::string_view param, std::string message) {
    diagnostics_.error(e.location_of(param), std::move(message));
  }

  void check_references(Element& e) {
    for (const ParamSpec& spec : e.spec().params) {
      if (spec.type != ParamType::kReference) continue;
      const Value* v = e.value(spec.name);
      if (v == nullptr) {
        if (spec.name == "level" && e.kind() != "view") {
          if (!has_levels_) scene_.set_uses_implicit_level(true);
        }
        continue;
      }
      const std::string& id = v->text;
      const bool wants_material = spec.reference_kinds.front() == "material";
      if (wants_material) {
        const auto& builtins = builtin_material_names();
        if (std::find(builtins.begin(), builtins.end(), id) != builtins.end()) continue;
      }
      if (spec.name == "level" && id == kImplicitLevelId && !has_levels_) {
        scene_.set_uses_implicit_level(true);
        continue;
      }
      const Element* target = scene_.find(id);
      if (target == nullptr) {
        if (info_.poisoned.contains(id)) continue;
        std::vector<std::string> candidates;
        const bool suggest = diagnostics_.error_count() < 50;  // suggestions cost a scan
        if (suggest) {
          for (const Element& c : scene_.elements()) {
            if (std::find(spec.reference_kinds.begin(), spec.reference_kinds.end(), c.kind()) !=
                spec.reference_kinds.end()) {
              candidates.push_back(c.id());
            }
          }
        }
        if (wants_material) {
          const auto& builtins = builtin_material_names();
          candidates.insert(candidates.end(), builtins.begin(), builtins.end());
        }
        const std::string m = candidates.size() <= 20000 && diagnostics_.error_count() < 50
                                  ? closest_match(id, candidates)
                                  : "";
        error(e, spec.name,
              fmt::format("{} '{}': no {} '{}'{}", e.kind(), e.id(), spec.reference_kinds.front(),
                          id, m.empty() ? "" : fmt::format(" (did you mean '{}'?)", m)));
      } else if (std::find(spec.reference_kinds.begin(), spec.reference_kinds.end(),
                           target->kind()) == spec.reference_kinds.end()) {
        error(e, spec.name,
              fmt::format("{} '{}': '{}' is a {}, not a {}", e.kind(), e.id(), id, target->kind(),
                          spec.reference_kinds.front()));
      }
    }
  }

  void derive_height(Element& e) {
    if (e.find_given("height") == nullptr) {
      e.set_derived("height", level_height(scene_, e));
    }
  }

  void check_wall(Element& e) {
    derive_height(e);
    const double length = (point2(e, "to") - point2(e, "from")).norm();
    if (length < 0.001)
      error(e, "to",
            fmt::format("wall '{}' has no length: from and to are the same point", e.id()));
    if (length > limits_.max_size) {
      error(e, "to",
            fmt::format("wall '{}' is {} long; at most {} is allowed", e.id(), fmt_m(length),
                        fmt_m(limits_.max_size)));
    }
  }

  // Outline and holes: simple polygons with area, holes inside the outline and apart from one
  // another. Edge pairs are tested all against all up to kMaxCheckedEdges edges.
  void check_slab(const Element& e) {
    std::vector<std::vector<Eigen::Vector2d>> rings = {polygon(*e.value("points"))};
    for (const Value& hole : e.value("holes")->items) rings.push_back(polygon(hole));
    std::size_t edges = 0;
    for (const auto& ring : rings) edges += ring.size();
    if (edges <= kMaxCheckedEdges) {
      for (std::size_t a = 0; a < rings.size(); ++a) {
        for (std::size_t b = a; b < rings.size(); ++b) {
          if (rings_cross(rings[a], rings[b], a == b)) {
            const bool self = a == b;
            error(e, a == 0 && self ? "points" : "holes",
                  self ? fmt::format("{} '{}': {} crosses itself", e.kind(), e.id(),
                                     a == 0 ? "the outline" : fmt::format("hole {}", a))
                       : fmt::format("{} '{}': {} crosses {}", e.kind(), e.id(),
                                     a == 0 ? "the outline" : fmt::format("hole {}", a),
                                     fmt::format("hole {}", b)));
            return;
          }
        }
      }
    }
    if (std::fabs(signed_area(rings[0])) < 1e-6) {
      error(e, "points",
            fmt::format("{} '{}' has no area: its points are on one line", e.kind(), e.id()));
      return;
    }
    for (std::size_t h = 1; h < rings.size(); ++h) {
      if (std::fabs(signed_area(rings[h])) < 1e-6) {
        error(e, "holes", fmt::format("{} '{}': hole {} has no area", e.kind(), e.id(), h));
        return;
      }
      // No edges cross, so one vertex tells whether a hole is inside the outline or in another
      // hole.
      if (!inside(rings[h][0], rings[0])) {
        error(e, "holes",
              fmt::format("{} '{}': hole {} is outside the outline", e.kind(), e.id(), h));
        return;
      }
      for (std::size_t o = 1; o < rings.size(); ++o) {
        if (o != h && inside(rings[h][0], rings[o])) {
          error(e, "holes",
                fmt::format("{} '{}': hole {} lies in hole {}", e.kind(), e.id(), h, o));
          return;
        }
      }
    }
  }

  static constexpr std::size_t kMaxCheckedEdges = 4000;

  static double cross(const Eigen::Vector2d& o, const Eigen::Vector2d& a,
                      const Eigen::Vector2d& b) {
    return (a - o).x() * (b - o).y() - (a - o).y() * (b - o).x();
  }
  // Whether segments pq and rs intersect (touching counts, collinear overlap too).
  static bool segments_meet(const Eigen::Vector2d& p, const Eigen::Vector2d& q,
                            const Eigen::Vector2d& r, const Eigen::Vector2d& s) {
    const double d1 = cross(r, s, p), d2 = cross(r, s, q), d3 = cross(p, q, r), d4 = cross(p, q, s);
    constexpr double kEps = 1e-12;
    if (((d1 > kEps && d2 < -kEps) || (d1 < -kEps && d2 > kEps)) &&
        ((d3 > kEps && d4 < -kEps) || (d3 < -kEps && d4 > kEps))) {
      return true;
    }
    auto on = [](const Eigen::Vector2d& a, const Eigen::Vector2d& b, const Eigen::Vector2d& c,
                 double d) {
      return std::fabs(d) <= kEps && std::min(a.x(), b.x()) - 1e-12 <= c.x() &&
             c.x() <= std::max(a.x(), b.x()) + 1e-12 && std::min(a.y(), b.y()) - 1e-12 <= c.y() &&
             c.y() <= std::max(a.y(), b.y()) + 1e-12;
    };
    return on(r, s, p, d1) || on(r, s, q, d2) || on(p, q, r, d3) || on(p, q, s, d4);
  }
  // Whether two rings (or one ring with itself) have edges that meet, other than neighbours
  // sharing their common vertex.
  static bool rings_cross(const std::vector<Eigen::Vector2d>& a,
                          const std::vector<Eigen::Vector2d>& b, bool same) {
    const std::size_t na = a.size(), nb = b.size();
    for (std::size_t i = 0; i < na; ++i) {
      for (std::size_t j = same ? i + 1 : 0; j < nb; ++j) {
        if (same && (j == i + 1 || (i == 0 && j == na - 1))) continue;  // adjacent edges
        if (segments_meet(a[i], a[(i + 1) % na], b[j], b[(j + 1) % nb])) return true;
      }
    }
    return false;
  }
  static bool inside(const Eigen::Vector2d& p, const std::vector<Eigen::Vector2d>& ring) {
    bool in = false;
    for (std::size_t i = 0, j = ring.size() - 1; i < ring.size(); j = i++) {
      const Eigen::Vector2d& a = ring[i];
      const Eigen::Vector2d& b = ring[j];
      if ((a.y() > p.y()) != (b.y() > p.y()) &&
          p.x() < (b.x() - a.x()) * (p.y() - a.y()) / (b.y() - a.y()) + a.x()) {
        in = !in;
      }
    }
    return in;
  }

  // The height difference to `to` (a level), or the given rise; false if neither is given.
  bool height_difference(const Element& e, double* dz) {
    const bool has_to = has(e, "to");
    const bool has_rise = e.find_given("rise") != nullptr;
    if (has_to && has_rise) {
      error(e, "rise",
            fmt::format("{} '{}' gives both 'to' and 'rise'; give one (the rise follows "
                        "from the levels)",
                        e.kind(), e.id()));
      return false;
    }
    if (has_to) {
      *dz = level_z(scene_, text(e, "to")) - level_z(scene_, level_of(scene_, e));
      return true;
    }
    if (has_rise) {
      *dz = number(e, "rise");
      return true;
    }
    error(e, "at",
          fmt::format("{} '{}' needs 'to' (the level it leads to) or 'rise'", e.kind(), e.id()));
    return false;
  }

  void check_stairs(Element& e) {
    const bool has_to = has(e, "to");
    const bool has_count = has(e, "count");
    const bool has_rise = e.find_given("rise") != nullptr;
    double dz = 0.0;
    int count = 0;
    if (has_to) {
      if (has_rise) {
        error(e, "rise",
              fmt::format("stairs '{}' give both 'to' and 'rise'; the rise follows from "
                          "the levels and 'count'",
                          e.id()));
        return;
      }
      dz = level_z(scene_, text(e, "to")) - level_z(scene_, level_of(scene_, e));
      if (std::fabs(dz) < 0.01) {
        error(e, "to", fmt::format("stairs '{}' join two levels at the same height", e.id()));
        return;
      }
      count = has_count ? static_cast<int>(number(e, "count"))
                        : std::max(1, static_cast<int>(std::lround(std::fabs(dz) / kTypicalRise)));
    } else {
      if (!has_rise || !has_count) {
        error(e, "at",
              fmt::format("stairs '{}' need 'to' (a level), or both 'rise' and 'count'", e.id()));
        return;
      }
      count = static_cast<int>(number(e, "count"));
      dz = number(e, "rise") * count;
    }
    const double rise = dz / count;
    if (std::fabs(rise) < 0.001) {
      error(e, "rise",
            fmt::format("stairs '{}' do not rise: give a rise of at least 1 mm", e.id()));
      return;
    }
    if (rise < 0 && count == 1) {
      error(e, has_count ? "count" : "to",
            fmt::format(
                "stairs '{}' would go down by a single riser, which makes no step: use a step "
                "element, or more risers",
                e.id()));
      return;
    }
    if (count > 500) {
      error(e, has_count ? "count" : "to",
            fmt::format("stairs '{}' would have {} steps; at most 500 are allowed", e.id(), count));
      return;
    }
    if (std::fabs(rise) > kMaxRise) {
      if (has_rise) {
        error(e, "rise",
              fmt::format("stairs '{}' have risers of {}; at most {}", e.id(),
                          fmt_m(std::fabs(rise)), fmt_m(kMaxRise)));
      } else {
        error(e, has_count ? "count" : "to",
              fmt::format("stairs '{}' would have risers of {}; at most {} (give more steps)",
                          e.id(), fmt_m(std::fabs(rise)), fmt_m(kMaxRise)));
      }
      return;
    }
    e.set_derived("count", Value::make_number(count));
    e.set_derived("rise", Value::make_number(rise, Dimension::kLength));
  }

  void check_ramp(Element& e) {
    double dz = 0.0;
    if (!height_difference(e, &dz)) return;
    if (std::fabs(dz) < 0.001) {
      error(e, has(e, "to") ? "to" : "rise",
            fmt::format("ramp '{}' has no height difference", e.id()));
      return;
    }
    double length = 0.0;
    if (e.find_given("length") != nullptr) {
      length = number(e, "length");
      if (e.find_given("slope") != nullptr) {
        error(e, "slope",
              fmt::format("ramp '{}' gives both 'length' and 'slope'; give one", e.id()));
        return;
      }
      const ParamSpec& slope = *e.spec().find("slope");
      const double angle = std::atan2(std::fabs(dz), length);
      if (angle < slope.min || angle > slope.max) {
        error(e, "length",
              fmt::format("ramp '{}' would slope {:.3g} deg; a ramp slopes {:g} to {:g} deg",
                          e.id(), angle / kRadiansPerDegree, slope.min / kRadiansPerDegree,
                          slope.max / kRadiansPerDegree));
        return;
      }
      e.set_derived("slope", Value::make_number(angle, Dimension::kAngle));
    } else {
      length = std::fabs(dz) / std::tan(number(e, "slope"));
    }
    if (length > limits_.max_size) {
      error(e, "slope", fmt::format("ramp '{}' would be {} long", e.id(), fmt_m(length)));
      return;
    }
    e.set_derived("rise", Value::make_number(dz, Dimension::kLength));
    e.set_derived("length", Value::make_number(length, Dimension::kLength));
  }

  void check_step(Element& e) {
    double dz = 0.0;
    if (!height_difference(e, &dz)) return;
    if (std::fabs(dz) < 0.001 || std::fabs(dz) > 2.0) {
      error(
          e, has(e, "to") ? "to" : "rise",
          fmt::format("step '{}' must change the level by 1 mm to 2 m, not {}", e.id(), fmt_m(dz)));
      return;
    }
    e.set_derived("rise", Value::make_number(dz, Dimension::kLength));
  }

  void check_view(const Element& e) {
    if (has(e, "look_at") && (point3(e, "look_at") - point3(e, "at")).norm() < 1e-6) {
      error(e, "look_at", fmt::format("view '{}' looks at its own position", e.id()));
    }
  }

  void check_path(Element& e) {
    const bool has_points = has(e, "points");
    const bool has_file = has(e, "file");
    if (has_points == has_file) {
      error(e, has_points ? "file" : "speed",
            fmt::format("path '{}' needs either 'points' or 'file' (a trajectory), not {}", e.id(),
                        has_points ? "both" : "neither"));
      return;
    }
    if (has_points) {
      const auto& points = e.value("points")->items;
      if (points.size() < 2) {
        error(e, "points", fmt::format("path '{}' needs at least 2 points", e.id()));
        return;
      }
      for (std::size_t i = 1; i < points.size(); ++i) {
        const Eigen::Vector3d a = point3(points[i - 1]);
        const Eigen::Vector3d b = point3(points[i]);
        if ((b - a).norm() < 1e-6) {
          error(e, "points",
                fmt::format("path '{}' repeats point {} at point {}", e.id(), i, i + 1));
          return;
        }
      }
      return;
    }
    // Trajectory file: "timestamp x y z yaw pitch roll" per line, '#' comments.
    const std::string file = resolve_file(e, "file");
    std::string why;
    std::optional<std::string> bytes = read_file(file, &why);
    if (!bytes) {
      error(e, "file",
            fmt::format("path '{}': cannot read trajectory '{}': {}", e.id(), file, why));
      return;
    }
    std::vector<Value> poses;
    std::size_t line_no = 0;
    std::size_t start = 0;
    double last_t = -1e300;
    while (start < bytes->size()) {
      std::size_t end = bytes->find('\n', start);
      if (end == std::string::npos) end = bytes->size();
      std::string line = bytes->substr(start, end - start);
      start = end + 1;
      ++line_no;
      const std::size_t hash = line.find('#');
      if (hash != std::string::npos) line.resize(hash);
      if (line.find_first_not_of(" \t\r") == std::string::npos) continue;
      double v[7];
      char extra = 0;
      const int n = std::sscanf(line.c_str(), "%lf %lf %lf %lf %lf %lf %lf %c", &v[0], &v[1], &v[2],
                                &v[3], &v[4], &v[5], &v[6], &extra);
      if (n != 7 ||
          !std::all_of(std::begin(v), std::end(v), [](double x) { return std::isfinite(x); })) {
        diagnostics_.error({file, static_cast<std::uint32_t>(line_no), 1},
                           "expected 'timestamp x y z yaw pitch roll' (7 numbers)");
        return;
      }
      if (v[0] <= last_t) {
        diagnostics_.error({file, static_cast<std::uint32_t>(line_no), 1},
                           "timestamps must increase from line to line");
        return;
      }
      const double t = poses.empty() ? 0.0 : v[0] - poses.front().items[0].number;
      if (t > kMaxTrajectorySeconds ||
          (!poses.empty() &&
           static_cast<float>(t) <= static_cast<float>(last_t - poses.front().items[0].number))) {
        // glTF keeps times as 32-bit floats: they must stay apart there too.
        diagnostics_.error(
            {file, static_cast<std::uint32_t>(line_no), 1},
            t > kMaxTrajectorySeconds
                ? fmt::format("the trajectory lasts more than {} s", kMaxTrajectorySeconds)
                : "timestamps too close to keep apart as 32-bit floats (glTF animation times)");
        return;
      }
      if (std::fabs(v[1]) > limits_.max_coordinate || std::fabs(v[2]) > limits_.max_coordinate ||
          std::fabs(v[3]) > limits_.max_coordinate) {
        diagnostics_.error(
            {file, static_cast<std::uint32_t>(line_no), 1},
            fmt::format("position out of range [-{0}, {0}] m", limits_.max_coordinate));
        return;
      }
      last_t = v[0];
      std::vector<Value> pose;
      for (int i = 0; i < 7; ++i)
        pose.push_back(Value::make_number(i >= 4 ? v[i] * kRadiansPerDegree : v[i]));
      poses.push_back(Value::make_tuple(std::move(pose)));
      if (poses.size() > limits_.max_path_points) {
        diagnostics_.error({file, static_cast<std::uint32_t>(line_no), 1}, "trajectory too long");
        return;
      }
    }
    if (poses.size() < 2) {
      error(e, "file",
            fmt::format("path '{}': trajectory '{}' has fewer than 2 poses", e.id(), file));
      return;
    }
    e.set_derived("trajectory", Value::make_list(std::move(poses)));
  }

  // Doors and windows must lie inside their wall and must not overlap one another.
  void check_openings() {
    struct Opening {
      const Element* element;
      double u0, u1, v0, v1;
    };
    std::unordered_map<std::string, std::vector<Opening>> by_wall;
    for (const Element& e : scene_.elements()) {
      if ((e.kind() != "door" && e.kind() != "window") || info_.poisoned.contains(e.id())) continue;
      const Element* wall = scene_.find(text(e, "wall"));
      if (wall == nullptr || wall->kind() != "wall" || info_.poisoned.contains(wall->id()))
        continue;
      const double length = (point2(*wall, "to") - point2(*wall, "from")).norm();
      const double offset = number(e, "offset");
      const double width = number(e, "width");
      const double base = number(*wall, "base");
      const double top = base + number(*wall, "height");
      const auto [v0, v1] = opening_heights(e, *wall);
      if (offset - width / 2 < -1e-9 || offset + width / 2 > length + 1e-9) {
        error(
            e, "offset",
            fmt::format("{} '{}' (offset {}, width {}) is outside its wall '{}', "
                        "which is {} long",
                        e.kind(), e.id(), fmt_m(offset), fmt_m(width), wall->id(), fmt_m(length)));
        continue;
      }
      if (v1 > top + 1e-9 || v0 < base - 1e-9) {
        error(e, e.kind() == "door" ? "height" : "sill",
              fmt::format("{} '{}' reaches from {} to {} but its wall '{}' stands from {} to {}",
                          e.kind(), e.id(), fmt_m(v0), fmt_m(v1), wall->id(), fmt_m(base),
                          fmt_m(top)));
        continue;
      }
      if (v1 - v0 < 0.01) {
        error(e, "height", fmt::format("{} '{}' has no height inside its wall", e.kind(), e.id()));
        continue;
      }
      std::vector<Opening>& list = by_wall[wall->id()];
      const Opening o{&e, offset - width / 2, offset + width / 2, v0, v1};
      for (const Opening& other : list) {
        if (o.u0 < other.u1 - 1e-9 && other.u0 < o.u1 - 1e-9 && o.v0 < other.v1 - 1e-9 &&
            other.v0 < o.v1 - 1e-9) {
          error(e, "offset",
                fmt::format("{} '{}' overlaps {} '{}' in wall '{}'", e.kind(), e.id(),
                            other.element->kind(), other.element->id(), wall->id()));
        }
      }
      list.push_back(o);
    }
  }

  Scene& scene_;
  const InterpretInfo& info_;
  const Limits& limits_;
  DiagnosticList& diagnostics_;
  bool has_levels_ = false;
};

}  // namespace

void validate(Scene& scene, const InterpretInfo& info, const Limits& limits,
              DiagnosticList& diagnostics) {
  Validator(scene, info, limits, diagnostics).run();
}

}  // namespace storey::script::detail
