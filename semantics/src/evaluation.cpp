#include "storey/semantics/evaluation.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <functional>
#include <map>
#include <opencv2/imgproc.hpp>
#include <optional>

#include "storey/core/angles.hpp"

namespace storey::semantics {
namespace {

struct Line {
  Eigen::Vector2d from, to;
  double thickness = 0.0;
  double bottom = 0.0, top = 0.0;  // m, absolute
  std::string id;
  std::string level;  // the element's level; empty for a slab's edge (a wall to any level)
  // And the levels whose floors it bounds (a wall between split levels is both's).
  std::vector<std::string> bounds;
  bool face = false;  // a slab's edge: a face, not a centre line
  double length() const { return (to - from).norm(); }
  Eigen::Vector2d direction() const { return (to - from).normalized(); }
};

double number_of(const script::Element& e, const char* name, double fallback) {
  const script::Value* v = e.value(name);
  return v && v->is_number() ? v->number : fallback;
}

std::optional<Eigen::Vector2d> point_of(const script::Element& e, const char* name) {
  const script::Value* v = e.value(name);
  if (!v || !v->is_tuple() || v->items.size() < 2) return std::nullopt;
  return Eigen::Vector2d(v->items[0].number, v->items[1].number);
}

double level_z(const script::Scene& scene, const script::Element& e) {
  const script::Element* level = script::level_element(scene, e);
  return level ? number_of(*level, "z", 0.0) : 0.0;
}

// The walls of a scene with their vertical extent; `level` (if not empty) keeps those on it.
std::vector<Line> walls_of(const script::Scene& scene, const std::string& level = {}) {
  std::vector<Line> out;
  for (const script::Element& e : scene.elements()) {
    if (e.kind() != "wall") continue;
    if (!level.empty() && script::level_of(scene, e) != level) continue;
    const auto from = point_of(e, "from"), to = point_of(e, "to");
    if (!from || !to || (*to - *from).norm() < 1e-6) continue;
    Line l;
    l.from = *from;
    l.to = *to;
    l.thickness = number_of(e, "thickness", 0.15);
    l.bottom = level_z(scene, e) + number_of(e, "base", 0.0);
    l.top = l.bottom + number_of(e, "height", 3.0);
    l.id = e.id();
    l.level = script::level_of(scene, e);
    out.push_back(l);
  }
  return out;
}

// The edges of the floor slabs: a slab as thick as a storey is a wall to the level below it
// (the test site's corridor stands on a retaining wall seen from the street).
std::vector<Line> slab_edges_of(const script::Scene& scene) {
  std::vector<Line> out;
  for (const script::Element& e : scene.elements()) {
    if (e.kind() != "floor") continue;
    const script::Value* points = e.value("points");
    if (!points || points->items.size() < 3) continue;
    const double top = level_z(scene, e) + number_of(e, "elevation", 0.0);
    const double bottom = top - number_of(e, "thickness", 0.1);
    for (std::size_t i = 0; i < points->items.size(); ++i) {
      const script::Value& a = points->items[i];
      const script::Value& b = points->items[(i + 1) % points->items.size()];
      if (a.items.size() < 2 || b.items.size() < 2) continue;
      Line l;
      l.from = Eigen::Vector2d(a.items[0].number, a.items[1].number);
      l.to = Eigen::Vector2d(b.items[0].number, b.items[1].number);
      if (l.length() < 1e-6) continue;
      l.bottom = bottom;
      l.top = top;
      l.id = e.id();
      l.face = true;
      out.push_back(l);
    }
  }
  return out;
}

// The floors of a level as polygons.
std::vector<std::vector<Eigen::Vector2d>> floors_of(const script::Scene& scene,
                                                    const std::string& level) {
  std::vector<std::vector<Eigen::Vector2d>> out;
  for (const script::Element& e : scene.elements()) {
    if (e.kind() != "floor" || script::level_of(scene, e) != level) continue;
    const script::Value* points = e.value("points");
    if (!points || points->items.size() < 3) continue;
    std::vector<Eigen::Vector2d> polygon;
    for (const script::Value& p : points->items)
      if (p.items.size() >= 2) polygon.emplace_back(p.items[0].number, p.items[1].number);
    if (polygon.size() >= 3) out.push_back(std::move(polygon));
  }
  return out;
}

struct FloorOverlap {
  double iou = 0.0, area = 0.0, truth_area = 0.0;  // m^2
};

// The union of `found` against the union of `truth`, rasterised at 5 cm (coarser where the
// floors span more than 200 m).
FloorOverlap floor_overlap(const std::vector<std::vector<Eigen::Vector2d>>& found,
                           const std::vector<std::vector<Eigen::Vector2d>>& truth) {
  FloorOverlap out;
  if (found.empty() && truth.empty()) return out;
  Eigen::Vector2d lo(1e300, 1e300), hi(-1e300, -1e300);
  for (const auto* set : {&found, &truth})
    for (const auto& polygon : *set)
      for (const Eigen::Vector2d& p : polygon) {
        lo = lo.cwiseMin(p);
        hi = hi.cwiseMax(p);
      }
  const double cell = std::max(0.05, (hi - lo).maxCoeff() / 4000.0);
  const int w = static_cast<int>(std::ceil((hi.x() - lo.x()) / cell)) + 2;
  const int h = static_cast<int>(std::ceil((hi.y() - lo.y()) / cell)) + 2;
  const auto paint = [&](const std::vector<std::vector<Eigen::Vector2d>>& polygons) {
    cv::Mat mask = cv::Mat::zeros(h, w, CV_8U);
    for (const auto& polygon : polygons) {
      std::vector<cv::Point> pts;
      for (const Eigen::Vector2d& p : polygon)
        pts.emplace_back(static_cast<int>(std::lround((p.x() - lo.x()) / cell)) + 1,
                         static_cast<int>(std::lround((p.y() - lo.y()) / cell)) + 1);
      cv::fillPoly(mask, std::vector<std::vector<cv::Point>>{pts}, cv::Scalar(255));
    }
    return mask;
  };
  const cv::Mat a = paint(found), b = paint(truth);
  const double both = cv::countNonZero(a & b), either = cv::countNonZero(a | b);
  out.iou = either > 0 ? both / either : 0.0;
  out.area = cv::countNonZero(a) * cell * cell;
  out.truth_area = cv::countNonZero(b) * cell * cell;
  return out;
}

struct Door {
  std::string id;
  Eigen::Vector2d centre;
  std::string wall, level;  // the wall's id and its level's
  double width = 0.0;
  bool closed = false;  // its leaf in the opening (`open` 0): the laser sees a wall
};

std::vector<Door> doors_of(const script::Scene& scene) {
  std::vector<Door> out;
  for (const script::Element& e : scene.elements()) {
    if (e.kind() != "door") continue;
    const script::Value* wall = e.value("wall");
    if (!wall) continue;
    const script::Element* w = scene.find(wall->text);
    if (!w) continue;
    const auto from = point_of(*w, "from"), to = point_of(*w, "to");
    if (!from || !to || (*to - *from).norm() < 1e-6) continue;
    out.push_back({e.id(), *from + number_of(e, "offset", 0.0) * (*to - *from).normalized(),
                   w->id(), script::level_of(scene, *w), number_of(e, "width", 0.9),
                   number_of(e, "open", 0.0) == 0.0});
  }
  return out;
}

// The sample matches a line within the distance and angle, inside its length: at `offset` from
// it (half a wall's thickness where one is a face and the other a centre line).
bool matches(const Eigen::Vector2d& p, const Eigen::Vector2d& direction, const Line& l,
             double offset, const SemanticEvaluationOptions& o) {
  const Eigen::Vector2d d = l.direction(), n(-d.y(), d.x());
  if (std::abs(d.dot(direction)) < std::cos(o.angle_deg * kPi / 180.0)) return false;
  const double along = d.dot(p - l.from);
  return std::abs(std::abs(n.dot(p - l.from)) - offset) <= o.distance && along >= -o.distance &&
         along <= l.length() + o.distance;
}

// Points every `step` along a line, at the middle of each piece.
std::vector<Eigen::Vector2d> samples(const Line& l, double step) {
  const int n = std::max(1, static_cast<int>(std::ceil(l.length() / step)));
  std::vector<Eigen::Vector2d> out;
  for (int i = 0; i < n; ++i) out.push_back(l.from + (i + 0.5) / n * (l.to - l.from));
  return out;
}

// A rigid motion in the plane from the maps' building frame to the world's.
struct PlanarFit {
  Eigen::Rotation2Dd turn{0.0};
  Eigen::Vector2d from_centre = Eigen::Vector2d::Zero(), to_centre = Eigen::Vector2d::Zero();
  double rmse = 0.0;
  Eigen::Vector2d to_world(const Eigen::Vector2d& p) const {
    return turn * (p - from_centre) + to_centre;
  }
  Eigen::Vector2d to_building(const Eigen::Vector2d& p) const {
    return turn.inverse() * (p - to_centre) + from_centre;
  }
};

// The best fit of pairs (building, world) (Umeyama's without scale, in the plane).
PlanarFit fit_plane(const std::vector<std::pair<Eigen::Vector2d, Eigen::Vector2d>>& pairs) {
  PlanarFit f;
  if (pairs.empty()) return f;
  for (const auto& [a, b] : pairs) {
    f.from_centre += a;
    f.to_centre += b;
  }
  f.from_centre /= static_cast<double>(pairs.size());
  f.to_centre /= static_cast<double>(pairs.size());
  double dot = 0.0, cross = 0.0;
  for (const auto& [a, b] : pairs) {
    const Eigen::Vector2d p = a - f.from_centre, q = b - f.to_centre;
    dot += p.dot(q);
    cross += p.x() * q.y() - p.y() * q.x();
  }
  f.turn = Eigen::Rotation2Dd(std::atan2(cross, dot));
  double sum = 0.0;
  for (const auto& [a, b] : pairs) sum += (f.to_world(a) - b).squaredNorm();
  f.rmse = std::sqrt(sum / static_cast<double>(pairs.size()));
  return f;
}

// A script's stairs or ramp read from its lower level up: the foot's middle, the direction up.
struct FlightShape {
  std::string kind, id, level;
  Eigen::Vector2d foot = Eigen::Vector2d::Zero();
  double bottom = 0.0;  // m, the height of its foot (its level's z, less a descent's rise)
  double yaw = 0.0, width = 0.0, rise = 0.0, tread = 0.0, slope = 0.0, length = 0.0;
  int count = 0;
  Eigen::Vector2d middle() const {
    return foot + 0.5 * length * Eigen::Vector2d(std::cos(yaw), std::sin(yaw));
  }
};

std::vector<FlightShape> flights_of(const script::Scene& scene) {
  std::vector<FlightShape> out;
  for (const script::Element& e : scene.elements()) {
    const std::optional<script::FlightFootprint> fp = script::flight_footprint(e);
    if (!fp) continue;
    FlightShape f;
    f.kind = e.kind();
    f.id = e.id();
    f.level = script::level_of(scene, e);
    const script::Element* level = scene.find(f.level);
    f.bottom = (level ? number_of(*level, "z", 0.0) : 0.0) + std::min(0.0, fp->rise);
    f.yaw = fp->yaw;
    f.width = fp->width;
    f.length = fp->length;
    f.rise = std::abs(fp->rise);
    if (f.kind == "stairs") {
      f.count = static_cast<int>(number_of(e, "count", 1.0));
      f.tread = number_of(e, "tread", 0.28);
    } else {
      f.slope = std::atan2(f.rise, std::max(f.length, 1e-9));
    }
    // Going down from `at`: the foot is at the far end, and the flight faces back up.
    f.foot = Eigen::Vector2d(fp->x, fp->y);
    if (fp->rise < 0) {
      f.foot += f.length * Eigen::Vector2d(std::cos(f.yaw), std::sin(f.yaw));
      f.yaw += kPi;
    }
    out.push_back(f);
  }
  return out;
}

// The maps' trajectory paired with the true positions at the same times (within 50 ms), level
// by level in the maps' building frame, and each map level's votes for the truth level it is.
struct TrajectoryPairs {
  std::vector<std::vector<std::pair<Eigen::Vector2d, Eigen::Vector2d>>> per_level;
  std::map<std::size_t, std::map<std::string, int>> truth_levels;
};

TrajectoryPairs pair_trajectory(const MultiLevelMap& maps,
                                const std::vector<TruthSample>& truth_poses) {
  TrajectoryPairs out;
  out.per_level.resize(maps.levels.size());
  auto& level_pairs = out.per_level;
  auto& truth_levels = out.truth_levels;
  std::vector<double> times;
  for (const TruthSample& t : truth_poses) times.push_back(t.timestamp);
  for (std::size_t k = 0; k < maps.trajectory.size() && k < maps.level_of.size(); ++k) {
    if (maps.level_of[k] >= maps.levels.size()) continue;
    const LevelMap& level = maps.levels[maps.level_of[k]];
    const TimedPose& p = maps.trajectory[k];
    const auto it = std::lower_bound(times.begin(), times.end(), p.timestamp - 0.05);
    if (it == times.end() || std::abs(*it - p.timestamp) > 0.05) continue;
    const TruthSample& t = truth_poses[static_cast<std::size_t>(it - times.begin())];
    const Eigen::Vector2d b =
        Eigen::Rotation2Dd(level.transform.dtheta) * Eigen::Vector2d(p.pose.x, p.pose.y) +
        Eigen::Vector2d(level.transform.dx, level.transform.dy);
    level_pairs[maps.level_of[k]].emplace_back(b, Eigen::Vector2d(t.pose.x, t.pose.y));
    ++truth_levels[maps.level_of[k]][t.level];
  }
  return out;
}

// One level of the evaluation: the truth walls its laser plane cuts, its extracted walls in the
// world's frame, what its map saw, and its image.
struct LevelView {
  LevelSemanticErrors e;
  std::vector<bool> cuts;  // per truth wall
  std::vector<Line> found;
  std::function<bool(const Eigen::Vector2d&, double)> seen;
  std::function<void(const Eigen::Vector2d&, double, const cv::Scalar&)> mark;
  cv::Mat image;
};

constexpr int kScale = 3;  // image pixels per map cell

void make_level_view(std::size_t i, const MultiLevelMap& maps, const script::Scene& extracted,
                     const script::Scene& truth, const std::vector<Line>& truth_walls,
                     const std::map<std::string, int>& votes_of, const PlanarFit& fit,
                     const SemanticEvaluationOptions& o, bool draw, LevelView* view) {
  const LevelMap& level = maps.levels[i];
  LevelView& v = *view;
  v.e.level = level.id;
  int votes = 0;
  for (const auto& [name, count] : votes_of)
    if (count > votes) {
      votes = count;
      v.e.truth_level = name;
    }
  double floor = 0.0;
  if (const script::Element* t = truth.find(v.e.truth_level)) floor = number_of(*t, "z", 0.0);
  const double plane = floor + o.laser_height;
  for (const Line& l : truth_walls) v.cuts.push_back(l.bottom <= plane && l.top >= plane);
  std::string extracted_level;
  for (const script::Element& el : extracted.elements())
    if (el.kind() == "level") {
      const script::Value* name = el.value("name");
      if (name && name->text == level.id) extracted_level = el.id();
    }
  v.e.alignment_rmse = fit.rmse;
  v.found = walls_of(extracted, extracted_level.empty() ? "-" : extracted_level);
  for (Line& l : v.found) {
    l.from = fit.to_world(l.from);
    l.to = fit.to_world(l.to);
  }
  std::vector<std::vector<Eigen::Vector2d>> floors =
      floors_of(extracted, extracted_level.empty() ? "-" : extracted_level);
  for (auto& polygon : floors)
    for (Eigen::Vector2d& p : polygon) p = fit.to_world(p);
  const FloorOverlap overlap = floor_overlap(floors, floors_of(truth, v.e.truth_level));
  v.e.floor_iou = overlap.iou;
  v.e.floor_area = overlap.area;
  v.e.truth_floor_area = overlap.truth_area;
  const OccupancyGrid* grid = &level.grid;
  const Eigen::Rotation2Dd level_turn(level.transform.dtheta);
  const Eigen::Vector2d level_shift(level.transform.dx, level.transform.dy);
  const auto in_map = [=](const Eigen::Vector2d& world) -> Eigen::Vector2d {
    return level_turn.inverse() * (fit.to_building(world) - level_shift);
  };
  // Seen: an occupied cell of the level's map near the truth wall's faces.
  v.seen = [=](const Eigen::Vector2d& world, double reach) {
    const Eigen::Vector2d p = in_map(world);
    const Eigen::Vector2i c = grid->cell(p);
    const int r = static_cast<int>(std::ceil(reach / grid->resolution()));
    for (int dy = -r; dy <= r; ++dy)
      for (int dx = -r; dx <= r; ++dx) {
        const int x = c.x() + dx, y = c.y() + dy;
        if (!grid->contains(x, y) || grid->log_odds(x, y) <= 0.0f) continue;
        if ((grid->centre(x, y) - p).norm() <= reach && grid->probability(x, y) >= 0.65)
          return true;
      }
    return false;
  };
  if (draw) {
    v.image = cv::Mat(grid->height(), grid->width(), CV_8UC3);
    for (int r = 0; r < grid->height(); ++r)
      for (int c = 0; c < grid->width(); ++c) {
        const bool known = grid->log_odds(c, r) != 0.0f;
        const double p = grid->probability(c, r);
        const unsigned char g = !known ? 225 : p >= 0.65 ? 120 : p <= 0.196 ? 255 : 225;
        v.image.at<cv::Vec3b>(grid->height() - 1 - r, c) = cv::Vec3b(g, g, g);
      }
    cv::resize(v.image, v.image, {}, kScale, kScale, cv::INTER_NEAREST);
  }
  cv::Mat* image = &v.image;
  v.mark = [=](const Eigen::Vector2d& world, double piece, const cv::Scalar& colour) {
    if (image->empty()) return;
    const Eigen::Vector2d q = (in_map(world) - grid->origin()) / grid->resolution() * kScale;
    const int r =
        std::max(1, static_cast<int>(std::lround(0.5 * piece / grid->resolution() * kScale)));
    cv::circle(*image,
               cv::Point(static_cast<int>(std::lround(q.x())),
                         static_cast<int>(std::lround(grid->height() * kScale - q.y()))),
               r, colour, cv::FILLED);
  };
}

// Whether a truth wall belongs to a level of the maps: a wall element to its own level and to
// those whose floors it bounds, a slab's edge to any level whose plane cuts it.
bool on_level(const Line& t, const LevelView& v) {
  return t.level.empty() || t.level == v.e.truth_level ||
         std::find(t.bounds.begin(), t.bounds.end(), v.e.truth_level) != t.bounds.end();
}

// The levels whose floors come within half the wall's thickness and 10 cm of it, at any of its
// samples: the wall bounds those levels' floors.
void find_bounded_levels(const script::Scene& truth, const SemanticEvaluationOptions& o,
                         std::vector<Line>* walls) {
  std::map<std::string, std::vector<std::vector<cv::Point2f>>> floors;
  for (const script::Element& e : truth.elements())
    if (e.kind() == "level")
      for (const auto& polygon : floors_of(truth, e.id())) {
        std::vector<cv::Point2f> pts;
        for (const Eigen::Vector2d& p : polygon)
          pts.emplace_back(static_cast<float>(p.x()), static_cast<float>(p.y()));
        floors[e.id()].push_back(std::move(pts));
      }
  for (Line& l : *walls) {
    if (l.face) continue;
    const double margin = 0.5 * l.thickness + 0.1;
    for (const auto& [level, polygons] : floors) {
      if (level == l.level) continue;
      bool near = false;
      for (const Eigen::Vector2d& s : samples(l, std::max(o.step, 0.25))) {
        for (const auto& polygon : polygons)
          near = near ||
                 cv::pointPolygonTest(
                     polygon, cv::Point2f(static_cast<float>(s.x()), static_cast<float>(s.y())),
                     true) >= -margin;
        if (near) break;
      }
      if (near) l.bounds.push_back(level);
    }
  }
}

// Recall over the building: a piece of truth wall any level saw counts once, and is recalled
// when a wall extracted on its own level matches it (a wall seen through a door from the level
// below is the upper level's, and recalled only there).
void measure_recall(const std::vector<Line>& truth_walls, const SemanticEvaluationOptions& o,
                    std::vector<LevelView>* level_views, SemanticErrors* result) {
  std::vector<LevelView>& views = *level_views;
  SemanticErrors& out = *result;
  for (std::size_t w = 0; w < truth_walls.size(); ++w) {
    const Line& t = truth_walls[w];
    const double piece = t.length() / static_cast<double>(samples(t, o.step).size());
    for (const Eigen::Vector2d& s : samples(t, o.step)) {
      std::vector<std::size_t> seen_by;
      for (std::size_t i = 0; i < views.size(); ++i)
        if (views[i].cuts[w] && views[i].seen(s, 0.5 * t.thickness + o.seen_margin))
          seen_by.push_back(i);
      if (seen_by.empty()) continue;
      bool hit = false;
      for (std::size_t k = 0; k < views.size() && !hit; ++k) {
        if (!views[k].cuts[w] || !on_level(t, views[k])) continue;
        for (const Line& f : views[k].found)
          if (matches(s, t.direction(), f, t.face ? 0.5 * f.thickness : 0.0, o)) {
            hit = true;
            break;
          }
      }
      out.truth_seen_length += piece;
      if (hit) out.recalled_length += piece;
      for (std::size_t i : seen_by) {
        views[i].e.truth_seen_length += piece;
        if (hit) views[i].e.recalled_length += piece;
        views[i].mark(s, piece, hit ? cv::Scalar(60, 180, 60) : cv::Scalar(40, 40, 230));
      }
    }
  }
}

// Precision and ends, level by level, against the truth walls its plane cuts. Returns the sum of
// the ends' distances.
double measure_precision(const std::vector<Line>& truth_walls,
                         const std::vector<Door>& extracted_doors,
                         const SemanticEvaluationOptions& o, std::vector<LevelView>* level_views,
                         SemanticErrors* result) {
  std::vector<LevelView>& views = *level_views;
  SemanticErrors& out = *result;
  double endpoint_sum = 0.0;
  // Per truth wall, per sample piece: the extracted wall that matched it first (-1: none).
  std::vector<std::vector<int>> claim_table;
  for (const Line& t : truth_walls) claim_table.emplace_back(samples(t, o.step).size(), -1);
  int next_wall = 0;
  for (LevelView& v : views) {
    for (const Line& f : v.found) {
      const int wall_id = next_wall++;
      const double piece = f.length() / static_cast<double>(samples(f, o.step).size());
      for (const Eigen::Vector2d& s : samples(f, o.step)) {
        // A door's opening is no wall (as the truth's openings are not seen).
        if (std::any_of(extracted_doors.begin(), extracted_doors.end(), [&](const Door& d) {
              return d.wall == f.id && (s - d.centre).norm() < 0.5 * d.width;
            }))
          continue;
        v.e.extracted_length += piece;
        // The first extracted wall to match a piece of truth wall of its level takes it; another
        // that matches only taken pieces writes it twice.
        bool hit = false, taken = false, elsewhere = false;
        for (std::size_t w = 0; w < truth_walls.size() && !hit; ++w) {
          const Line& t = truth_walls[w];
          if (!v.cuts[w] || !matches(s, f.direction(), t, t.face ? 0.5 * f.thickness : 0.0, o))
            continue;
          if (!on_level(t, v)) {
            elsewhere = true;
            continue;
          }
          std::vector<int>& owners = claim_table[w];
          const double along = t.direction().dot(s - t.from) / t.length();
          const auto k = static_cast<std::size_t>(
              std::clamp(static_cast<long>(std::floor(along * static_cast<double>(owners.size()))),
                         0L, static_cast<long>(owners.size()) - 1));
          if (owners[k] < 0 || owners[k] == wall_id) {
            owners[k] = wall_id;
            hit = true;
          } else {
            taken = true;
          }
        }
        if (hit)
          v.e.precise_length += piece;
        else if (taken)
          v.e.duplicate_length += piece;
        else if (elsewhere)
          v.e.wrong_level_length += piece;
        const Eigen::Vector2d n(-f.direction().y(), f.direction().x());
        v.mark(s + n * 0.1, piece, hit ? cv::Scalar(200, 100, 30) : cv::Scalar(0, 140, 255));
      }
      for (const Eigen::Vector2d& end : {f.from, f.to}) {
        double best = 0.5;
        for (std::size_t w = 0; w < truth_walls.size(); ++w)
          if (v.cuts[w])
            best = std::min(
                {best, (end - truth_walls[w].from).norm(), (end - truth_walls[w].to).norm()});
        if (best < 0.5) {
          endpoint_sum += best;
          ++out.endpoints;
        }
      }
    }
    out.extracted_length += v.e.extracted_length;
    out.precise_length += v.e.precise_length;
    out.duplicate_length += v.e.duplicate_length;
    out.wrong_level_length += v.e.wrong_level_length;
  }
  return endpoint_sum;
}

// Doorways: a truth door that is open, in a wall some level's plane cuts, seen near its
// opening, is found by an extracted door of any level near its centre. Returns the sum of the found
// ones' distances.
double measure_doorways(const std::vector<Line>& truth_walls, const std::vector<Door>& truth_doors,
                        const std::vector<Door>& extracted_doors,
                        const SemanticEvaluationOptions& o, const std::vector<LevelView>& views,
                        SemanticErrors* result) {
  SemanticErrors& out = *result;
  double door_sum = 0.0;
  for (const Door& d : truth_doors) {
    if (d.closed) continue;  // no doorway to see
    bool seen = false;
    for (const LevelView& v : views)
      for (std::size_t w = 0; w < truth_walls.size() && !seen; ++w)
        seen = v.cuts[w] && truth_walls[w].id == d.wall && v.seen(d.centre, 1.0);
    if (!seen) continue;
    ++out.truth_doors_seen;
    double best = o.door_distance;
    for (const Door& x : extracted_doors) best = std::min(best, (x.centre - d.centre).norm());
    if (best < o.door_distance) {
      ++out.doors_found;
      door_sum += best;
    } else {
      out.missed_doors.emplace_back(d.id, d.centre);
    }
  }
  // Extracted doors with no truth door (open or closed) near: false.
  for (const Door& x : extracted_doors) {
    double best = o.door_distance;
    for (const Door& d : truth_doors) best = std::min(best, (x.centre - d.centre).norm());
    if (best >= o.door_distance) out.false_doors.push_back(x.id);
  }
  return door_sum;
}

// Stairs and ramps: each truth flight against the nearest extracted one of its kind, in the
// world's frame by its level's fit.
void match_flights(const script::Scene& extracted, const script::Scene& truth,
                   const std::map<std::string, std::size_t>& map_level_of,
                   const std::vector<PlanarFit>& fits, const PlanarFit& global,
                   SemanticErrors* result) {
  SemanticErrors& out = *result;
  std::vector<FlightShape> found = flights_of(extracted);
  out.extracted_flights = found.size();
  for (FlightShape& f : found) {
    const auto it = map_level_of.find(f.level);
    const PlanarFit& fit = it == map_level_of.end() ? global : fits[it->second];
    f.foot = fit.to_world(f.foot);
    f.yaw += fit.turn.angle();
  }
  for (const FlightShape& t : flights_of(truth)) {
    FlightMatch m;
    m.kind = t.kind;
    m.truth_id = t.id;
    const FlightShape* best = nullptr;
    // Within 1.5 m in the plane, and from about the same height (stairs stacked in one hall
    // climb from storeys a few metres apart).
    for (const FlightShape& f : found)
      if (f.kind == t.kind && (f.middle() - t.middle()).norm() < 1.5 &&
          std::abs(f.bottom - t.bottom) < 1.0 &&
          (!best || (f.middle() - t.middle()).norm() < (best->middle() - t.middle()).norm()))
        best = &f;
    if (best) {
      m.found_id = best->id;
      m.position_error = (best->foot - t.foot).norm();
      m.yaw_error_deg = std::abs(wrap_angle(best->yaw - t.yaw)) * 180.0 / kPi;
      m.width_error = (best->width - t.width) / t.width;
      if (t.kind == "stairs") {
        m.rise_error = (best->rise - t.rise) / t.rise;
        m.tread_error = (best->tread - t.tread) / t.tread;
        m.count_error = best->count - t.count;
      } else {
        m.slope_error_deg = (best->slope - t.slope) * 180.0 / kPi;
      }
    }
    out.flights.push_back(m);
  }
  for (const FlightShape& f : found)
    if (std::none_of(out.flights.begin(), out.flights.end(),
                     [&](const FlightMatch& m) { return m.found_id == f.id; }))
      ++out.false_flights;
}

}  // namespace

SemanticErrors evaluate_semantics(const script::Scene& extracted, const script::Scene& truth,
                                  const MultiLevelMap& maps,
                                  const std::vector<TruthSample>& truth_poses,
                                  const SemanticEvaluationOptions& o,
                                  std::vector<SemanticEvaluationImage>* images) {
  SemanticErrors out;
  if (images) images->clear();
  // The maps' building frame to the world's: the rigid motion that fits the trajectory to the
  // true positions at the same times, over all levels (which measures the levels' alignment
  // too) and level by level (which the walls are measured with: this stage, not SLAM's 4-DOF
  // alignment of the levels).
  TrajectoryPairs pairs = pair_trajectory(maps, truth_poses);
  std::vector<std::pair<Eigen::Vector2d, Eigen::Vector2d>> all_pairs;
  for (const auto& l : pairs.per_level) all_pairs.insert(all_pairs.end(), l.begin(), l.end());
  const PlanarFit global = fit_plane(all_pairs);
  out.alignment_rmse = global.rmse;
  std::vector<PlanarFit> fits;
  for (const auto& l : pairs.per_level) fits.push_back(l.size() >= 3 ? fit_plane(l) : global);

  std::vector<Line> truth_walls = walls_of(truth);
  for (const Line& l : slab_edges_of(truth)) truth_walls.push_back(l);
  find_bounded_levels(truth, o, &truth_walls);
  const std::vector<Door> truth_doors = doors_of(truth);
  // The extracted script's level ids by the maps' ("level_0" is map level "0").
  std::map<std::string, std::size_t> map_level_of;
  for (const script::Element& el : extracted.elements())
    if (el.kind() == "level")
      if (const script::Value* name = el.value("name"))
        for (std::size_t i = 0; i < maps.levels.size(); ++i)
          if (maps.levels[i].id == name->text) map_level_of[el.id()] = i;
  std::vector<Door> extracted_doors = doors_of(extracted);
  for (Door& d : extracted_doors) {
    const auto it = map_level_of.find(d.level);
    d.centre = (it == map_level_of.end() ? global : fits[it->second]).to_world(d.centre);
  }
  std::vector<LevelView> views(maps.levels.size());
  for (std::size_t i = 0; i < maps.levels.size(); ++i)
    make_level_view(i, maps, extracted, truth, truth_walls, pairs.truth_levels[i], fits[i], o,
                    images != nullptr, &views[i]);
  measure_recall(truth_walls, o, &views, &out);
  const double endpoint_sum = measure_precision(truth_walls, extracted_doors, o, &views, &out);
  const double door_sum =
      measure_doorways(truth_walls, truth_doors, extracted_doors, o, views, &out);
  for (LevelView& v : views) {
    out.per_level.push_back(v.e);
    if (images) images->push_back({v.e.level, v.image});
  }
  out.endpoint_error_mean = out.endpoints ? endpoint_sum / static_cast<double>(out.endpoints) : 0;
  out.door_centre_error_mean =
      out.doors_found ? door_sum / static_cast<double>(out.doors_found) : 0.0;
  match_flights(extracted, truth, map_level_of, fits, global, &out);
  for (const auto& [level, votes] : pairs.truth_levels)
    for (const auto& [truth_level, count] : votes)
      out.level_assignment[truth_level][maps.levels[level].id] += static_cast<std::size_t>(count);
  for (const auto* scene : {&extracted, &truth})
    for (const script::Element& e : scene->elements()) {
      if (e.kind() == "level" || e.kind() == "view" || e.kind() == "path" || e.kind() == "material")
        continue;
      auto& counts = out.element_counts[e.kind()];
      ++(scene == &extracted ? counts.first : counts.second);
    }
  return out;
}

}  // namespace storey::semantics
