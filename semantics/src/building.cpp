#include "storey/semantics/building.hpp"

#include <fmt/format.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <cctype>
#include <cmath>
#include <map>
#include <opencv2/imgproc.hpp>
#include <optional>
#include <utility>

#include "storey/core/angles.hpp"

namespace storey::semantics {
namespace {

// Cells of the map above (or below) a probability, as a mask whose rows are the grid's rows.
cv::Mat mask_of(const OccupancyGrid& map, bool occupied, double threshold) {
  cv::Mat out = cv::Mat::zeros(map.height(), map.width(), CV_8U);
  for (int r = 0; r < map.height(); ++r)
    for (int c = 0; c < map.width(); ++c) {
      if (map.log_odds(c, r) == 0.0f) continue;
      const double p = map.probability(c, r);
      if (occupied ? p >= threshold : p <= threshold) out.at<unsigned char>(r, c) = 255;
    }
  return out;
}

cv::Mat square(double size, double resolution) {
  const int k = 2 * static_cast<int>(std::ceil(0.5 * size / resolution)) + 1;
  return cv::getStructuringElement(cv::MORPH_RECT, cv::Size(k, k));
}

// A map-frame point in (fractional) cells of the map, and back.
cv::Point2f to_cells(const OccupancyGrid& map, const Eigen::Vector2d& p) {
  const Eigen::Vector2d q = (p - map.centre(0, 0)) / map.resolution();
  return {static_cast<float>(q.x()), static_cast<float>(q.y())};
}

}  // namespace

namespace {

// Whether two segments meet (touching counts), and whether a ring's edges meet other than
// neighbours at their common vertex: what the script rejects as an outline that crosses itself.
// Tested on millimetres, as the script is written.
bool segments_meet(const Eigen::Vector2d& p, const Eigen::Vector2d& q, const Eigen::Vector2d& r,
                   const Eigen::Vector2d& s) {
  const auto cross = [](const Eigen::Vector2d& a, const Eigen::Vector2d& b,
                        const Eigen::Vector2d& c) {
    return (b.x() - a.x()) * (c.y() - a.y()) - (b.y() - a.y()) * (c.x() - a.x());
  };
  const double d1 = cross(r, s, p), d2 = cross(r, s, q), d3 = cross(p, q, r), d4 = cross(p, q, s);
  constexpr double kEps = 1e-12;
  if (((d1 > kEps && d2 < -kEps) || (d1 < -kEps && d2 > kEps)) &&
      ((d3 > kEps && d4 < -kEps) || (d3 < -kEps && d4 > kEps)))
    return true;
  const auto on = [](const Eigen::Vector2d& a, const Eigen::Vector2d& b, const Eigen::Vector2d& c,
                     double d) {
    return std::abs(d) <= kEps && std::min(a.x(), b.x()) - 1e-9 <= c.x() &&
           c.x() <= std::max(a.x(), b.x()) + 1e-9 && std::min(a.y(), b.y()) - 1e-9 <= c.y() &&
           c.y() <= std::max(a.y(), b.y()) + 1e-9;
  };
  return on(r, s, p, d1) || on(r, s, q, d2) || on(p, q, r, d3) || on(p, q, s, d4);
}

bool crosses_itself(const Polygon& ring) {
  Polygon mm;
  for (const Eigen::Vector2d& p : ring)
    mm.emplace_back(std::round(p.x() * 1000.0), std::round(p.y() * 1000.0));
  const std::size_t n = mm.size();
  for (std::size_t i = 0; i < n; ++i)
    for (std::size_t j = i + 1; j < n; ++j) {
      if (j == i + 1 || (i == 0 && j == n - 1)) continue;
      if (segments_meet(mm[i], mm[(i + 1) % n], mm[j], mm[(j + 1) % n])) return true;
    }
  return false;
}

// Keeps the regions of `mask` (4-connected) that hold one of `positions` (cells, within two
// cells); the others are cleared.
void keep_regions_holding(const std::vector<cv::Point>& positions, cv::Mat* mask) {
  cv::Mat labels;
  const int count = cv::connectedComponents(*mask, labels, 4, CV_32S);
  std::vector<bool> visited(static_cast<std::size_t>(count), false);
  for (const cv::Point& c : positions)
    for (int dy = -2; dy <= 2; ++dy)
      for (int dx = -2; dx <= 2; ++dx)
        if (c.x + dx >= 0 && c.y + dy >= 0 && c.x + dx < mask->cols && c.y + dy < mask->rows)
          visited[static_cast<std::size_t>(labels.at<int>(c.y + dy, c.x + dx))] = true;
  for (int r = 0; r < mask->rows; ++r)
    for (int c = 0; c < mask->cols; ++c)
      if (!visited[static_cast<std::size_t>(labels.at<int>(r, c))])
        mask->at<unsigned char>(r, c) = 0;
}

// The outlines of a mask's regions, counter-clockwise, with their areas, largest first: each
// simplified as far as `simplify` allows without crossing itself (a narrow neck of free space
// can fold it), those under min_area or with no simple outline left out. `centre` gives a
// cell's centre in the map frame.
std::vector<std::pair<double, Polygon>> outlines_of(
    const cv::Mat& mask, const FloorOptions& o, double resolution,
    const std::function<Eigen::Vector2d(int, int)>& centre) {
  std::vector<std::vector<cv::Point>> contours;
  cv::findContours(mask, contours, cv::RETR_EXTERNAL, cv::CHAIN_APPROX_NONE);
  const double cell_area = resolution * resolution;
  std::vector<std::pair<double, Polygon>> found;
  for (const std::vector<cv::Point>& contour : contours) {
    const double area = (cv::contourArea(contour) + 0.5 * contour.size()) * cell_area;
    if (area < o.min_area) continue;
    Polygon outline;
    for (double epsilon = std::max(0.5, o.simplify / resolution);; epsilon /= 2.0) {
      std::vector<cv::Point> simple;
      cv::approxPolyDP(contour, simple, epsilon, true);
      outline.clear();
      for (const cv::Point& p : simple) outline.push_back(centre(p.x, p.y));
      if (outline.size() >= 3 && !crosses_itself(outline)) break;
      outline.clear();
      if (epsilon < 0.3) break;
    }
    if (outline.size() < 3) continue;
    double signed_area = 0.0;
    for (std::size_t i = 0; i < outline.size(); ++i) {
      const Eigen::Vector2d& a = outline[i];
      const Eigen::Vector2d& b = outline[(i + 1) % outline.size()];
      signed_area += a.x() * b.y() - a.y() * b.x();
    }
    if (signed_area < 0.0) std::reverse(outline.begin(), outline.end());
    found.emplace_back(area, std::move(outline));
  }
  std::stable_sort(found.begin(), found.end(),
                   [](const auto& a, const auto& b) { return a.first > b.first; });
  return found;
}

}  // namespace

std::vector<Polygon> free_space_outlines(const OccupancyGrid& map, const FloorOptions& o,
                                         double free_threshold,
                                         const std::vector<WallSegment>& walls,
                                         const std::vector<Eigen::Vector2d>& trajectory,
                                         std::vector<double>* areas) {
  cv::Mat free = mask_of(map, false, free_threshold);
  if (o.close_gap > 0.0)
    cv::morphologyEx(free, free, cv::MORPH_CLOSE, square(o.close_gap, map.resolution()));
  for (const WallSegment& w : walls) {
    const cv::Point2f a = to_cells(map, w.from), b = to_cells(map, w.to);
    const int width = std::max(1, static_cast<int>(std::lround(w.thickness / map.resolution())));
    cv::line(
        free,
        cv::Point(static_cast<int>(std::lround(a.x * 16)), static_cast<int>(std::lround(a.y * 16))),
        cv::Point(static_cast<int>(std::lround(b.x * 16)), static_cast<int>(std::lround(b.y * 16))),
        cv::Scalar(0), width, cv::LINE_8, 4);
  }
  if (!trajectory.empty()) {  // the regions holding a position of the robot
    std::vector<cv::Point> cells;
    for (const Eigen::Vector2d& p : trajectory) {
      const Eigen::Vector2i c = map.cell(p);
      cells.emplace_back(c.x(), c.y());
    }
    keep_regions_holding(cells, &free);
  }
  std::vector<std::pair<double, Polygon>> found =
      outlines_of(free, o, map.resolution(), [&](int x, int y) { return map.centre(x, y); });
  std::vector<Polygon> out;
  if (areas) areas->clear();
  for (auto& [area, outline] : found) {
    out.push_back(std::move(outline));
    if (areas) areas->push_back(area);
  }
  return out;
}

std::vector<Obstacle> find_obstacles(const OccupancyGrid& map, const WallExtraction& walls,
                                     const ObstacleOptions& o, double occupied_threshold,
                                     double free_threshold) {
  const double res = map.resolution();
  const cv::Mat occupied = mask_of(map, true, occupied_threshold);
  const cv::Mat free = mask_of(map, false, free_threshold);
  // What the walls explain: each wall's body widened by the margin on both sides.
  cv::Mat explained = cv::Mat::zeros(occupied.size(), CV_8U);
  for (const WallSegment& w : walls.walls) {
    const cv::Point2f a = to_cells(map, w.from), b = to_cells(map, w.to);
    const int width =
        std::max(1, static_cast<int>(std::lround((w.thickness + 2.0 * o.wall_margin) / res)));
    cv::line(
        explained,
        cv::Point(static_cast<int>(std::lround(a.x * 16)), static_cast<int>(std::lround(a.y * 16))),
        cv::Point(static_cast<int>(std::lround(b.x * 16)), static_cast<int>(std::lround(b.y * 16))),
        cv::Scalar(255), width, cv::LINE_8, 4);
  }
  cv::Mat left;
  cv::bitwise_and(occupied, ~explained, left);
  cv::Mat joined;
  cv::dilate(left, joined, square(o.cluster_gap, res));
  cv::Mat labels;
  const int count = cv::connectedComponents(joined, labels, 8, CV_32S);
  std::vector<std::vector<cv::Point2f>> clusters(static_cast<std::size_t>(std::max(count, 1)));
  for (int r = 0; r < left.rows; ++r)
    for (int c = 0; c < left.cols; ++c)
      if (left.at<unsigned char>(r, c))
        clusters[static_cast<std::size_t>(labels.at<int>(r, c))].emplace_back(
            static_cast<float>(c), static_cast<float>(r));
  std::vector<Obstacle> out;
  for (int label = 1; label < count; ++label) {
    const std::vector<cv::Point2f>& cells = clusters[static_cast<std::size_t>(label)];
    if (static_cast<int>(cells.size()) < o.min_cells) continue;
    // The ring two and three cells around the cluster: mostly free for an obstacle.
    {
      const cv::Rect bounds = cv::boundingRect(cells);
      const cv::Rect roi =
          cv::Rect(bounds.x - 4, bounds.y - 4, bounds.width + 8, bounds.height + 8) &
          cv::Rect(0, 0, occupied.cols, occupied.rows);
      cv::Mat own = cv::Mat::zeros(roi.size(), CV_8U);
      for (const cv::Point2f& p : cells)
        own.at<unsigned char>(static_cast<int>(p.y) - roi.y, static_cast<int>(p.x) - roi.x) = 255;
      cv::Mat inner, outer, ring;
      cv::dilate(own, inner, cv::getStructuringElement(cv::MORPH_RECT, cv::Size(3, 3)));
      cv::dilate(own, outer, cv::getStructuringElement(cv::MORPH_RECT, cv::Size(7, 7)));
      cv::bitwise_and(outer, ~inner, ring);
      cv::Mat ring_free;
      cv::bitwise_and(ring, free(roi), ring_free);
      const int around = cv::countNonZero(ring);
      if (around == 0 || cv::countNonZero(ring_free) < o.min_free_around * around) continue;
    }
    const cv::RotatedRect box = cv::minAreaRect(cells);
    Obstacle ob;
    // Cells are squares: the box of their centres is one cell short each way.
    ob.size = Eigen::Vector2d((box.size.width + 1.0) * res, (box.size.height + 1.0) * res);
    if (std::max(ob.size.x(), ob.size.y()) > o.max_size) continue;
    ob.centre = map.centre(0, 0) + res * Eigen::Vector2d(box.center.x, box.center.y);
    ob.yaw = box.angle * kPi / 180.0;
    // One direction for the same box: the longer side along the yaw, the yaw in (-90, 90] deg.
    if (ob.size.y() > ob.size.x()) {
      std::swap(ob.size.x(), ob.size.y());
      ob.yaw += 0.5 * kPi;
    }
    ob.yaw = std::remainder(ob.yaw, kPi);
    if (ob.yaw <= -0.5 * kPi + 1e-9) ob.yaw += kPi;
    ob.cells = static_cast<int>(cells.size());
    ob.height = o.height;
    out.push_back(ob);
  }
  std::sort(out.begin(), out.end(), [](const Obstacle& a, const Obstacle& b) {
    if (a.centre.x() != b.centre.x()) return a.centre.x() < b.centre.x();
    return a.centre.y() < b.centre.y();
  });
  return out;
}

LevelStructures extract_level(const OccupancyGrid& map, const ExtractionOptions& options,
                              const std::vector<Eigen::Vector2d>& trajectory,
                              WallDebugImages* debug) {
  LevelStructures level;
  level.walls = extract_walls(map, options.walls, trajectory, debug);
  level.floors = free_space_outlines(map, options.floors, options.walls.free_threshold,
                                     level.walls.walls, trajectory, &level.floor_areas);
  level.trajectory = trajectory;
  level.resolution = map.resolution();
  level.obstacles = find_obstacles(map, level.walls, options.obstacles,
                                   options.walls.occupied_threshold, options.walls.free_threshold);
  return level;
}

namespace {

bool inside(const Polygon& polygon, const Eigen::Vector2d& p) {
  bool in = false;
  for (std::size_t i = 0, j = polygon.size() - 1; i < polygon.size(); j = i++) {
    const Eigen::Vector2d &a = polygon[i], &b = polygon[j];
    if ((a.y() > p.y()) != (b.y() > p.y()) &&
        p.x() < (b.x() - a.x()) * (p.y() - a.y()) / (b.y() - a.y()) + a.x())
      in = !in;
  }
  return in;
}

bool on_a_floor(const std::vector<Polygon>& floors, const Eigen::Vector2d& p) {
  return std::any_of(floors.begin(), floors.end(), [&](const Polygon& f) { return inside(f, p); });
}

// Of the points beside a wall, at tenths along it, those inside one of the level's floors: on
// its normal's side ([0]) and on the other ([1]).
std::array<int, 2> floor_hits(const WallSegment& w, const LevelStructures& level) {
  const Eigen::Vector2d d = (w.to - w.from).normalized(), n(-d.y(), d.x());
  // Past the face by a few cells: a floor's outline keeps a cell or two from the wall, and is
  // simplified.
  const double off = 0.5 * w.thickness + std::max(0.25, 5.0 * level.resolution);
  std::array<int, 2> hits{0, 0};
  for (double t = 0.1; t <= 0.9; t += 0.1)
    for (std::size_t s = 0; s < 2; ++s)
      hits[s] += on_a_floor(level.floors, w.from + t * (w.to - w.from) + (s ? -off : off) * n);
  return hits;
}

// Whether a wall bounds one of the level's floors: points beside it, on either side, inside one.
bool bounds_a_floor(const WallSegment& w, const LevelStructures& level) {
  const std::array<int, 2> hits = floor_hits(w, level);
  return hits[0] + hits[1] > 0;
}

Eigen::Vector2d to_building(const LevelAlignment& a, const Eigen::Vector2d& p) {
  return Eigen::Rotation2Dd(a.dtheta) * p + Eigen::Vector2d(a.dx, a.dy);
}

Eigen::Vector2d to_level(const LevelAlignment& a, const Eigen::Vector2d& p) {
  return Eigen::Rotation2Dd(-a.dtheta) * (p - Eigen::Vector2d(a.dx, a.dy));
}

// Where wall c-e lies on wall a-b (parallel within 5 deg, both ends within 10 cm of its line):
// the stretch of a-b it covers, as distances from a within [0, |b - a|]; nullopt when it does
// not lie on it.
std::optional<std::pair<double, double>> overlap_along(const Eigen::Vector2d& a,
                                                       const Eigen::Vector2d& b,
                                                       const Eigen::Vector2d& c,
                                                       const Eigen::Vector2d& e) {
  const double length = (b - a).norm();
  if (length < 1e-6 || (e - c).norm() < 1e-6) return std::nullopt;
  const Eigen::Vector2d d = (b - a) / length, nrm(-d.y(), d.x());
  if (std::abs((e - c).normalized().dot(d)) < std::cos(5.0 * kPi / 180.0)) return std::nullopt;
  if (std::abs(nrm.dot(c - a)) > 0.1 || std::abs(nrm.dot(e - a)) > 0.1) return std::nullopt;
  const double u = std::clamp(d.dot(c - a), 0.0, length);
  const double v = std::clamp(d.dot(e - a), 0.0, length);
  return std::make_pair(std::min(u, v), std::max(u, v));
}

// A wall seen from one level through an opening of another (the laboratory's walls through its
// doors from the corridor below) bounds none of this level's floors, while the other level has
// it bounding one of its own: it is the other level's, and dropped here.
void drop_walls_of_other_levels(Building* building) {
  const std::size_t n = building->levels.size();
  std::vector<std::vector<bool>> own(n);
  for (std::size_t i = 0; i < n; ++i)
    for (const WallSegment& w : building->levels[i].walls.walls)
      own[i].push_back(bounds_a_floor(w, building->levels[i]));
  for (std::size_t i = 0; i < n; ++i) {
    LevelStructures& l = building->levels[i];
    std::vector<bool> drop(l.walls.walls.size(), false);
    for (std::size_t k = 0; k < l.walls.walls.size(); ++k) {
      if (own[i][k]) continue;
      const WallSegment& w = l.walls.walls[k];
      const Eigen::Vector2d a = to_building(l.transform, w.from),
                            b = to_building(l.transform, w.to);
      for (std::size_t j = 0; j < n && !drop[k]; ++j) {
        if (j == i) continue;
        const LevelStructures& m = building->levels[j];
        for (std::size_t q = 0; q < m.walls.walls.size() && !drop[k]; ++q) {
          if (!own[j][q]) continue;
          const std::optional<std::pair<double, double>> along =
              overlap_along(a, b, to_building(m.transform, m.walls.walls[q].from),
                            to_building(m.transform, m.walls.walls[q].to));
          drop[k] = along && along->second - along->first >= 0.5 * (b - a).norm();
        }
      }
    }
    l.walls.other_levels_walls += drop_walls(&l.walls, drop);
  }
}

// Split levels (a step between them) see the walls between them from both sides, and both
// bound a floor of each: the wall is written once, on the first level, and a later level's
// copy goes when walls of the first cover at least 80 % of it (parallel within 5 deg, within
// 10 cm of its line).
void drop_shared_walls(Building* building, double max_gap) {
  if (max_gap <= 0.0) return;
  const std::size_t n = building->levels.size();
  for (std::size_t j = 1; j < n; ++j) {
    LevelStructures& l = building->levels[j];
    std::vector<bool> drop(l.walls.walls.size(), false);
    for (std::size_t k = 0; k < l.walls.walls.size(); ++k) {
      const WallSegment& w = l.walls.walls[k];
      const Eigen::Vector2d a = to_building(l.transform, w.from),
                            b = to_building(l.transform, w.to);
      const double length = (b - a).norm();
      if (length < 1e-6) continue;
      std::vector<std::pair<double, double>> covered;  // along the wall, from a
      for (std::size_t i = 0; i < j; ++i) {
        const LevelStructures& m = building->levels[i];
        if (std::abs(m.z - l.z) > max_gap) continue;
        for (const WallSegment& o : m.walls.walls)
          if (const auto along = overlap_along(a, b, to_building(m.transform, o.from),
                                               to_building(m.transform, o.to));
              along && along->second > along->first)
            covered.push_back(*along);
      }
      std::sort(covered.begin(), covered.end());
      double total = 0.0, reach = 0.0;
      for (const auto& [from, to] : covered) {
        if (to <= reach) continue;
        total += to - std::max(from, reach);
        reach = to;
      }
      drop[k] = total >= 0.8 * length;
    }
    l.walls.shared_walls += drop_walls(&l.walls, drop);
  }
}

// The side of a wall one of the level's floors lies on (+1 its normal's, -1 the other), 0 when
// neither or both.
int floor_side(const WallSegment& w, const LevelStructures& level) {
  const std::array<int, 2> hits = floor_hits(w, level);
  if (hits[0] >= 3 && hits[1] == 0) return 1;
  if (hits[1] >= 3 && hits[0] == 0) return -1;
  return 0;
}

}  // namespace

// A wall seen from one side that a storey below has open floor under, on both sides along most
// of it, and no wall of its own under it, stands over a void (a gallery's edge, a stair's hole):
// a railing. Its centre line goes to railing_thickness / 2 behind the face seen. A flight's
// sides under a stair hole's rails are walls until add_flights drops them: it looks again then.
void find_railings(Building* building, const ExtractionOptions& options) {
  const double thickness = options.railing_thickness;
  if (thickness <= 0.0) return;
  for (LevelStructures& l : building->levels)
    for (WallSegment& w : l.walls.walls) {
      if (w.faces != 1 || w.railing) continue;
      const int side = floor_side(w, l);
      if (side == 0) continue;
      const Eigen::Vector2d d = (w.to - w.from).normalized(), n(-d.y(), d.x());
      const Eigen::Vector2d a = to_building(l.transform, w.from),
                            b = to_building(l.transform, w.to);
      const double across = 0.5 * w.thickness + 0.25;
      const Eigen::Vector2d across_building = Eigen::Rotation2Dd(l.transform.dtheta) * n;
      for (const LevelStructures& m : building->levels) {
        if (l.z - m.z <= options.shared_wall_level_gap) continue;
        const bool wall_under =
            std::any_of(m.walls.walls.begin(), m.walls.walls.end(), [&](const WallSegment& o) {
              const auto along = overlap_along(a, b, to_building(m.transform, o.from),
                                               to_building(m.transform, o.to));
              return along && along->second - along->first >= 0.3 * w.length();
            });
        if (wall_under) continue;
        int under = 0, samples = 0;
        for (double t = 0.1; t <= 0.9; t += 0.1, ++samples) {
          const Eigen::Vector2d c = to_building(l.transform, w.from + t * (w.to - w.from));
          const auto open = [&](double s) {
            return on_a_floor(m.floors, to_level(m.transform, c + s * across * across_building));
          };
          under += open(1.0) && open(-1.0);
        }
        if (2 * under < samples) continue;
        const Eigen::Vector2d shift = side * 0.5 * (w.thickness - thickness) * n;
        w.from += shift;
        w.to += shift;
        w.thickness = thickness;
        w.railing = true;
        break;
      }
    }
}

Building extract_building(
    const MultiLevelMap& map, const ExtractionOptions& options,
    const std::function<void(const std::string&, const WallDebugImages&)>& debug) {
  Building building;
  for (std::size_t i = 0; i < map.levels.size(); ++i) {
    const LevelMap& l = map.levels[i];
    std::vector<Eigen::Vector2d> trajectory;
    for (std::size_t k = 0; k < map.trajectory.size() && k < map.level_of.size(); ++k)
      if (map.level_of[k] == i)
        trajectory.emplace_back(map.trajectory[k].pose.x, map.trajectory[k].pose.y);
    WallDebugImages images;
    LevelStructures level = extract_level(l.grid, options, trajectory, debug ? &images : nullptr);
    level.map_id = l.id;
    level.source = fmt::format("level_{}.yaml", l.id);
    level.z = l.z;
    level.transform = l.transform;
    if (debug) debug(l.id, images);
    building.levels.push_back(std::move(level));
  }
  drop_walls_of_other_levels(&building);
  drop_shared_walls(&building, options.shared_wall_level_gap);
  find_railings(&building, options);
  return building;
}

namespace {

// A name made of letters, digits and underscores.
std::string identifier(const std::string& text) {
  std::string out;
  for (char c : text) out += std::isalnum(static_cast<unsigned char>(c)) ? c : '_';
  return out.empty() ? "x" : out;
}

// A coordinate to half a metre, in decimetres: 3.02 -> "30", -1.8 -> "m20".
std::string place(double v) {
  const long d = 5 * std::lround(v / 0.5);
  return d < 0 ? fmt::format("m{}", -d) : fmt::format("{}", d);
}

// A length as the script writes it: centimetres at most, no trailing zeros.
std::string number(double v) {
  std::string s = fmt::format("{:.3f}", v);
  while (s.back() == '0') s.pop_back();
  if (s.back() == '.') s.pop_back();
  return s == "-0" ? "0" : s;
}

std::string point(const Eigen::Vector2d& p) {
  return fmt::format("({}, {})", number(p.x()), number(p.y()));
}

// Ids from places, unique within the script: a second element at the same place gets "_2".
class Ids {
 public:
  std::string make(const std::string& stem, const Eigen::Vector2d& at) {
    const std::string base = fmt::format("{}_{}_{}", stem, place(at.x()), place(at.y()));
    const int n = ++count_[base];
    return n == 1 ? base : fmt::format("{}_{}", base, n);
  }

 private:
  std::map<std::string, int> count_;
};

}  // namespace

void snap_flights_to_walls(Building* building, double max_deg) {
  for (Flight& f : building->flights) {
    if (f.level >= building->levels.size()) continue;
    double best = max_deg * kPi / 180.0, turn = 0.0;
    for (double d : building->levels[f.level].walls.dominant_directions)
      for (int k = 0; k < 4; ++k) {
        const double delta = wrap_angle(d + k * kPi / 2.0 - f.yaw);
        if (std::abs(delta) < best) best = std::abs(delta), turn = delta;
      }
    f.yaw += turn;
  }
}

namespace {

// Stairs that join two levels: SLAM's height difference holds their risers within a third of
// one.
bool joins_levels(const Flight& f, std::size_t levels) {
  return f.kind == "stairs" && f.to_level && *f.to_level < levels && f.count > 0 && f.rise > 0.0 &&
         std::abs(f.level_difference - f.count * f.rise) <= f.rise / 3.0;
}

// A flight's frame in the building's: x along its axis from `at`, y across it (to the left).
struct FlightFrame {
  Eigen::Vector2d at, axis, side;
  Eigen::Vector2d local(const Eigen::Vector2d& p) const {
    return {(p - at).dot(axis), (p - at).dot(side)};
  }
};

// The frame of a flight that starts or ends on `level` (and has a length); nullopt otherwise.
std::optional<FlightFrame> flight_frame(const Building& building, const Flight& f,
                                        std::size_t level) {
  if (f.level >= building.levels.size() || (f.level != level && f.to_level != level) ||
      f.length <= 0.0)
    return std::nullopt;
  const LevelAlignment& t = building.levels[f.level].transform;
  const double yaw = f.yaw + t.dtheta;
  const Eigen::Vector2d axis(std::cos(yaw), std::sin(yaw));
  return FlightFrame{to_building(t, f.at), axis, {-axis.y(), axis.x()}};
}

// A doorway on a flight's axis, from `margin` + 15 cm before its foot to as far beyond its head,
// is the opening the flight passes through (a gap in a parapet at the head of a stair), not a
// door: its wall is cut there, into the pieces either side of the opening (those over 5 cm), the
// other doorways on it moved onto theirs.
void open_flights_doorways(const Building& building, std::size_t level, double margin,
                           LevelStructures* structures) {
  WallExtraction& e = structures->walls;
  const auto on_a_flight = [&](const Doorway& d) {
    const WallSegment& w = e.walls[d.wall];
    const Eigen::Vector2d along = (w.to - w.from).normalized();
    const Eigen::Vector2d centre = to_building(structures->transform, w.from + d.offset * along);
    for (const Flight& f : building.flights) {
      const std::optional<FlightFrame> frame = flight_frame(building, f, level);
      if (!frame) continue;
      const Eigen::Vector2d p = frame->local(centre);
      if (p.x() >= -margin - 0.15 && p.x() <= f.length + margin + 0.15 &&
          std::abs(p.y()) <= 0.25 * f.width)
        return true;
    }
    return false;
  };
  for (std::size_t k = 0; k < e.doorways.size();) {
    if (!on_a_flight(e.doorways[k])) {
      ++k;
      continue;
    }
    const Doorway opening = e.doorways[k];
    e.doorways.erase(e.doorways.begin() + static_cast<std::ptrdiff_t>(k));
    const WallSegment w = e.walls[opening.wall];
    const Eigen::Vector2d along = (w.to - w.from).normalized();
    const double a = opening.offset - 0.5 * opening.width, b = opening.offset + 0.5 * opening.width;
    WallSegment before = w, after = w;
    before.to = w.from + std::max(0.0, a) * along;
    after.from = w.from + std::min(w.length(), b) * along;
    const bool keep_before = before.length() > 0.05, keep_after = after.length() > 0.05;
    // The wall's index holds the piece before (or the one after when only it is kept); the piece
    // after, when both are kept, goes at the end.
    const std::size_t after_index = keep_before ? e.walls.size() : opening.wall;
    if (keep_before) e.walls[opening.wall] = before;
    if (keep_after) {
      if (keep_before)
        e.walls.push_back(after);
      else
        e.walls[opening.wall] = after;
    }
    for (Doorway& d : e.doorways) {
      if (d.wall != opening.wall || d.offset < opening.offset) continue;
      d.wall = after_index;
      d.offset -= std::min(w.length(), b);
    }
    if (!keep_before && !keep_after) {
      std::vector<bool> drop(e.walls.size(), false);
      drop[opening.wall] = true;
      drop_walls(&e, drop);
    }
  }
}

}  // namespace

std::size_t drop_walls_in_flights(Building* building, double margin) {
  std::size_t dropped = 0;
  const std::size_t n = building->levels.size();
  for (std::size_t i = 0; i < n; ++i) {
    LevelStructures& l = building->levels[i];
    std::vector<bool> drop(l.walls.walls.size(), false);
    for (const Flight& f : building->flights) {
      // On its lower level only: from the upper one the flight is below the laser's plane, and
      // what lies along it there are the rails round its hole.
      const std::optional<FlightFrame> frame =
          f.level == i ? flight_frame(*building, f, i) : std::nullopt;
      if (!frame) continue;
      for (std::size_t k = 0; k < l.walls.walls.size(); ++k) {
        const Eigen::Vector2d a = to_building(l.transform, l.walls.walls[k].from),
                              b = to_building(l.transform, l.walls.walls[k].to);
        constexpr int kSamples = 20;
        int inside = 0;
        for (int s = 0; s <= kSamples; ++s) {
          const Eigen::Vector2d p = frame->local(a + (b - a) * (static_cast<double>(s) / kSamples));
          if (p.x() >= -margin && p.x() <= f.length + margin &&
              std::abs(p.y()) <= f.width / 2.0 + margin)
            ++inside;
        }
        drop[k] = drop[k] || inside >= 0.8 * (kSamples + 1);
      }
    }
    const std::size_t went = drop_walls(&l.walls, drop);
    l.walls.flight_walls += went;
    dropped += went;
    open_flights_doorways(*building, i, margin, &l);
  }
  return dropped;
}

void level_heights_from_stairs(Building* building) {
  const std::size_t n = building->levels.size();
  if (n == 0) return;
  // The mean climb of each pair of levels by its stairs, lower to upper.
  std::map<std::pair<std::size_t, std::size_t>, std::pair<double, int>> climbs;
  for (const Flight& f : building->flights)
    if (f.level < n && joins_levels(f, n)) {
      auto& [sum, count] = climbs[{f.level, *f.to_level}];
      sum += f.count * f.rise;
      ++count;
    }
  // Each group of levels that stairs join keeps the height of its first level.
  std::vector<bool> placed(n, false);
  for (std::size_t anchor = 0; anchor < n; ++anchor) {
    if (placed[anchor]) continue;
    placed[anchor] = true;
    for (bool moved = true; moved;) {
      moved = false;
      for (const auto& [pair, climb] : climbs) {
        const auto [lower, upper] = pair;
        const double dz = climb.first / climb.second;
        if (placed[lower] && !placed[upper]) {
          building->levels[upper].z = building->levels[lower].z + dz;
          placed[upper] = moved = true;
        } else if (placed[upper] && !placed[lower]) {
          building->levels[lower].z = building->levels[upper].z - dz;
          placed[lower] = moved = true;
        }
      }
    }
  }
  for (Flight& f : building->flights) {
    if (f.level >= n || !f.to_level || *f.to_level >= n) continue;
    const double dz = std::abs(building->levels[*f.to_level].z - building->levels[f.level].z);
    if (joins_levels(f, n)) {
      f.level_difference = dz;
    } else if (f.kind == "ramp") {
      f.rise = dz;
      if (f.slope > 0.0) f.length = dz / std::tan(f.slope);
    }
  }
}

std::size_t cut_floors_over_flights(Building* building, const FloorOptions& options, double margin,
                                    double beyond_foot) {
  std::size_t changed = 0;
  for (std::size_t i = 0; i < building->levels.size(); ++i) {
    LevelStructures& l = building->levels[i];
    // Each flight's footprint: its corners in the level's frame, and whether a place of the
    // building's is where the robot may stand on either level (the footprint and beyond_foot
    // past its foot, a metre wider).
    struct Footprint {
      FlightFrame frame;
      double length, half_width;
      Polygon corners;
      bool holds(const Eigen::Vector2d& building_point, double before, double wider) const {
        const Eigen::Vector2d p = frame.local(building_point);
        return p.x() >= -before && p.x() <= length && std::abs(p.y()) <= half_width + wider;
      }
    };
    std::vector<Footprint> footprints;
    for (const Flight& f : building->flights)
      if (f.to_level && *f.to_level == i && f.level != i)
        if (const std::optional<FlightFrame> frame = flight_frame(*building, f, i)) {
          Footprint fp{*frame, f.length, 0.5 * f.width + margin, {}};
          for (const auto& [x, y] : {std::pair{0.0, -1.0}, {1.0, -1.0}, {1.0, 1.0}, {0.0, 1.0}})
            fp.corners.push_back(to_level(l.transform, frame->at + x * fp.length * frame->axis +
                                                           y * fp.half_width * frame->side));
          footprints.push_back(std::move(fp));
        }
    if (footprints.empty()) continue;
    const double res = l.resolution;
    std::vector<std::pair<double, Polygon>> found;  // (area, floor)
    for (std::size_t k = 0; k < l.floors.size(); ++k) {
      const Polygon& floor = l.floors[k];
      // The floor rasterised on a grid of the map's cells round it.
      Eigen::Vector2d lo = floor.front(), hi = floor.front();
      for (const Eigen::Vector2d& p : floor) {
        lo = lo.cwiseMin(p);
        hi = hi.cwiseMax(p);
      }
      lo.array() -= 2.0 * res;
      hi.array() += 2.0 * res;
      const int cols = static_cast<int>(std::ceil((hi.x() - lo.x()) / res)) + 1;
      const int rows = static_cast<int>(std::ceil((hi.y() - lo.y()) / res)) + 1;
      const auto centre = [&](int x, int y) {
        return Eigen::Vector2d(lo.x() + x * res, lo.y() + y * res);
      };
      const auto cell = [&](const Eigen::Vector2d& p) {
        return cv::Point(static_cast<int>(std::lround((p.x() - lo.x()) / res)),
                         static_cast<int>(std::lround((p.y() - lo.y()) / res)));
      };
      cv::Mat mask = cv::Mat::zeros(rows, cols, CV_8U);
      std::vector<cv::Point> outline;
      for (const Eigen::Vector2d& p : floor) outline.push_back(cell(p));
      cv::fillPoly(mask, std::vector<std::vector<cv::Point>>{outline}, cv::Scalar(255));
      const int before = cv::countNonZero(mask);
      for (const Footprint& fp : footprints) {
        std::vector<cv::Point> corners;
        for (const Eigen::Vector2d& p : fp.corners) corners.push_back(cell(p));
        cv::fillConvexPoly(mask, corners, cv::Scalar(0));
      }
      if (cv::countNonZero(mask) == before) {  // the footprints miss it
        found.emplace_back(k < l.floor_areas.size() ? l.floor_areas[k] : 0.0, floor);
        continue;
      }
      std::vector<cv::Point> away, all;
      for (const Eigen::Vector2d& p : l.trajectory) {
        const cv::Point c = cell(p);
        if (c.x < 0 || c.y < 0 || c.x >= cols || c.y >= rows) continue;
        all.push_back(c);
        const Eigen::Vector2d b = to_building(l.transform, p);
        if (std::none_of(footprints.begin(), footprints.end(),
                         [&](const Footprint& fp) { return fp.holds(b, beyond_foot, 1.0); }))
          away.push_back(c);
      }
      keep_regions_holding(away.empty() ? all : away, &mask);
      for (auto& piece : outlines_of(mask, options, res, centre)) found.push_back(std::move(piece));
      ++changed;
    }
    // Largest first, as free_space_outlines gives them.
    std::stable_sort(found.begin(), found.end(),
                     [](const auto& a, const auto& b) { return a.first > b.first; });
    l.floors.clear();
    l.floor_areas.clear();
    for (auto& [area, floor] : found) {
      l.floors.push_back(std::move(floor));
      l.floor_areas.push_back(area);
    }
  }
  return changed;
}

void add_flights(Building* building, std::vector<Flight> flights,
                 const ExtractionOptions& options) {
  building->flights = std::move(flights);
  snap_flights_to_walls(building);
  level_heights_from_stairs(building);
  drop_walls_in_flights(building);
  if (cut_floors_over_flights(building, options.floors) > 0) drop_walls_of_other_levels(building);
  find_railings(building, options);
}

std::string format_building_scene(const Building& building, const std::string& title) {
  std::string out;
  out += fmt::format("# {}\n", title);
  out +=
      "# Written by storey extract from the SLAM stage's level maps (paper 004, section 5): walls "
      "by "
      "the\n# probabilistic Hough transform, floors from the free space, obstacles from the "
      "occupied cells no\n# wall explains. Ids come from where an element is, so an edit layer "
      "that includes this file\n# keeps applying when the maps are extracted again.\n";
  Ids ids;
  std::vector<std::string> level_ids;
  for (const LevelStructures& l : building.levels) {
    const std::string id = "level_" + identifier(l.map_id);
    level_ids.push_back(id);
    out += fmt::format("\nadd level {} z={} name=\"{}\"\n", id, number(l.z), l.map_id);
  }
  for (std::size_t i = 0; i < building.levels.size(); ++i) {
    const LevelStructures& l = building.levels[i];
    const std::string& level = level_ids[i];
    const Eigen::Rotation2Dd turn(l.transform.dtheta);
    const Eigen::Vector2d shift(l.transform.dx, l.transform.dy);
    const auto building_frame = [&](const Eigen::Vector2d& p) -> Eigen::Vector2d {
      return turn * p + shift;
    };
    const std::string stem = identifier(l.map_id);
    out += fmt::format("\n# ---- level {} ({}): {} walls, {} doorways, {} obstacles\n", l.map_id,
                       l.source, l.walls.walls.size(), l.walls.doorways.size(), l.obstacles.size());
    if (l.walls.flight_walls > 0)
      out += fmt::format("# ({} more the laser saw were the sides of stairs or a ramp)\n",
                         l.walls.flight_walls);
    if (l.walls.shared_walls > 0)
      out += fmt::format("# ({} more are written on a level near in height that shares them)\n",
                         l.walls.shared_walls);
    for (std::size_t f = 0; f < l.floors.size(); ++f) {
      Eigen::Vector2d centre = Eigen::Vector2d::Zero();
      for (const Eigen::Vector2d& p : l.floors[f]) centre += building_frame(p);
      centre /= static_cast<double>(l.floors[f].size());
      out += fmt::format("# the free space the laser saw, {:.1f} m2\n", l.floor_areas[f]);
      out += fmt::format("add floor {} level={} points=[", ids.make("floor" + stem, centre), level);
      for (std::size_t k = 0; k < l.floors[f].size(); ++k)
        out += fmt::format("{}{}", k ? ", " : "", point(building_frame(l.floors[f][k])));
      out += "]\n";
    }
    std::vector<std::string> wall_ids;
    for (const WallSegment& w : l.walls.walls) {
      const Eigen::Vector2d a = building_frame(w.from), b = building_frame(w.to);
      wall_ids.push_back(ids.make("wall" + stem, 0.5 * (a + b)));
      out += fmt::format("# {:.2f} m, {}\n", w.length(),
                         w.faces == 2 ? "both faces seen: thickness measured"
                         : w.railing  ? "one face seen over a storey's open floor: a railing"
                                      : "one face seen: the thickness assumed behind it");
      out += fmt::format("add wall {} level={} from={} to={} thickness={}\n", wall_ids.back(),
                         level, point(a), point(b), number(w.thickness));
    }
    for (const Doorway& d : l.walls.doorways) {
      const WallSegment& w = l.walls.walls[d.wall];
      const Eigen::Vector2d centre =
          building_frame(w.from + d.offset * (w.to - w.from).normalized());
      // Within the wall as written, its ends to the millimetre (up to 1.4 mm shorter), the
      // door's offset to the millimetre and its width down to one.
      const auto to_mm = [](const Eigen::Vector2d& p) -> Eigen::Vector2d {
        return (1000.0 * p).array().round() / 1000.0;
      };
      const double written =
          (to_mm(building_frame(w.to)) - to_mm(building_frame(w.from))).norm() - 0.001;
      const double lo = std::max(0.001, d.offset - 0.5 * d.width),
                   hi = std::min(written, d.offset + 0.5 * d.width);
      const double offset = 0.5 * (lo + hi), width = std::floor(1000.0 * (hi - lo)) / 1000.0;
      out += fmt::format("# a {:.2f} m gap between two walls on one line, {}\n", d.width,
                         d.driven_through ? "driven through" : "seen through");
      if (d.leaf_seen)
        out += fmt::format("# its leaf seen standing open {:.0f} deg from the {} jamb\n",
                           std::abs(d.open) * 180.0 / kPi, d.hinge_at_end ? "end" : "start");
      out += fmt::format("add door {} wall={} offset={} width={} open={}{}\n",
                         ids.make("door" + stem, centre), wall_ids[d.wall], number(offset),
                         number(width), d.leaf_seen ? number(d.open * 180.0 / kPi) : "90",
                         d.leaf_seen && d.hinge_at_end ? " hinge=end" : "");
    }
    for (const Obstacle& ob : l.obstacles) {
      const Eigen::Vector2d centre = building_frame(ob.centre);
      out += fmt::format("# {} occupied cells no wall explains\n", ob.cells);
      out += fmt::format("add column {} level={} at={} size=({}, {}) yaw={} height={}\n",
                         ids.make("obstacle" + stem, centre), level, point(centre),
                         number(ob.size.x()), number(ob.size.y()),
                         number((ob.yaw + l.transform.dtheta) * 180.0 / kPi), number(ob.height));
    }
  }
  for (const Flight& f : building.flights) {
    if (f.level >= building.levels.size()) continue;
    const LevelStructures& l = building.levels[f.level];
    const Eigen::Vector2d at = Eigen::Rotation2Dd(l.transform.dtheta) * f.at +
                               Eigen::Vector2d(l.transform.dx, l.transform.dy);
    const Eigen::Vector2d middle = at + 0.5 * f.length *
                                            Eigen::Vector2d(std::cos(f.yaw + l.transform.dtheta),
                                                            std::sin(f.yaw + l.transform.dtheta));
    const std::string yaw = number(wrap_angle(f.yaw + l.transform.dtheta) * 180.0 / kPi);
    const bool to = f.to_level && *f.to_level < level_ids.size();
    out += fmt::format("\n# {} seen in {} stereo frames ({:.1f} to {:.1f} s){}\n", f.kind, f.frames,
                       f.first_seen, f.last_seen,
                       to ? fmt::format(", the robot crossed from level {} to level {}", l.map_id,
                                        building.levels[*f.to_level].map_id)
                          : ", not crossed: its height from the images");
    if (f.kind == "stairs") {
      // Joined to the level it leads to where the levels' height difference holds its risers
      // (within a third of one); else the risers as the images measured them.
      const bool joined = joins_levels(f, level_ids.size());
      out += fmt::format("# {} risers of {:.3f} m, treads {:.3f} m, {:.2f} m wide\n", f.count,
                         joined ? f.level_difference / f.count : f.rise, f.tread, f.width);
      if (to && !joined)
        out += fmt::format(
            "# the levels are {:.3f} m apart by SLAM, the risers measure {:.3f} m: the risers' "
            "height\n# is kept, and the stairs do not name the level they lead to\n",
            f.level_difference, f.count * f.rise);
      out += fmt::format("add stairs {} level={} {}at={} yaw={} count={} tread={} width={}\n",
                         ids.make("stairs" + identifier(l.map_id), middle), level_ids[f.level],
                         joined ? fmt::format("to={} ", level_ids[*f.to_level])
                                : fmt::format("rise={} ", number(f.rise)),
                         point(at), yaw, f.count, number(f.tread), number(f.width));
    } else {
      out += fmt::format(
          "# sloping {:.2f} deg ({}), {:.2f} m long, {:.2f} m wide\n", f.slope * 180.0 / kPi,
          f.slope_from_imu ? "the IMU's pitch as the robot drove it" : "the stereo points' plane",
          f.length, f.width);
      out += fmt::format("add ramp {} level={} {}at={} yaw={} slope={}deg width={}\n",
                         ids.make("ramp" + identifier(l.map_id), middle), level_ids[f.level],
                         to ? fmt::format("to={} ", level_ids[*f.to_level])
                            : fmt::format("rise={} ", number(f.rise)),
                         point(at), yaw, number(f.slope * 180.0 / kPi), number(f.width));
    }
  }
  return out;
}

}  // namespace storey::semantics
