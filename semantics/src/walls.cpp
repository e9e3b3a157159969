// Wall extraction from an occupancy map (paper 004, section 4): the threshold, the Hough
// transform, the overlap test and the joining of extremities, each a step below; with the two
// faces of one wall, doorways and door leaves beyond the paper.
#include "storey/semantics/walls.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <cmath>
#include <functional>
#include <map>
#include <numeric>
#include <opencv2/imgproc.hpp>
#include <optional>

#include "storey/core/angles.hpp"
#include "wall_geometry.hpp"

namespace storey::semantics {
namespace {

using namespace detail;

// Sorted by length (then by position, so that equal lengths keep one order on every run).
bool longer_first(const Segment& x, const Segment& y) {
  if (x.length() != y.length()) return x.length() > y.length();
  if (x.a.x() != y.a.x()) return x.a.x() < y.a.x();
  return x.a.y() < y.a.y();
}

// Two segments on one line: directions within merge_angle_deg, each one's middle within `offset`
// of the other's line.
bool collinear(const Segment& s, const Segment& t, double offset, const WallExtractionOptions& o) {
  return line_angle(s.angle(), t.angle()) <= o.merge_angle_deg * kRadiansPerDegree &&
         distance_to_line(0.5 * (t.a + t.b), s) <= offset &&
         distance_to_line(0.5 * (s.a + s.b), t) <= offset;
}

// A gap between collinear walls that is a doorway (the laser saw through and both sides are
// free), with whether the robot drove through it.
// Walls at least this far from parallel meet at a corner or a T junction (step 4), and a wall
// across a line ends it (a doorway beside a corner).
constexpr double kCornerAngle = 30.0 * kRadiansPerDegree;

struct Gap {
  Eigen::Vector2d a, b;
  bool driven = false;
};

// Step 1: the threshold, the map's occupied cells white.
cv::Mat threshold_image(const Cells& cells) {
  cv::Mat binary = cv::Mat::zeros(cells.height(), cells.width(), CV_8U);
  for (int r = 0; r < cells.height(); ++r)
    for (int c = 0; c < cells.width(); ++c)
      if (cells.at(c, r) == Cell::kOccupied) binary.at<unsigned char>(r, c) = 255;
  return binary;
}

// Step 2: the probabilistic Hough transform (Kiryati et al. 1991, as OpenCV has it) over the
// threshold image with gaps up to close_gap closed, longest first.
std::vector<Segment> hough_segments(const cv::Mat& binary, const Cells& cells,
                                    const WallExtractionOptions& o) {
  const double res = cells.resolution();
  cv::Mat lines_image = binary;
  if (o.close_gap > 0.0) {
    const int k = 2 * static_cast<int>(std::ceil(0.5 * o.close_gap / res)) + 1;
    cv::morphologyEx(binary, lines_image, cv::MORPH_CLOSE,
                     cv::getStructuringElement(cv::MORPH_RECT, cv::Size(k, k)));
  }
  std::vector<cv::Vec4i> lines;
  cv::HoughLinesP(lines_image, lines, 1.0, kRadiansPerDegree,
                  std::max(3, static_cast<int>(std::lround(o.hough_vote_length / res))),
                  std::max(1.0, o.hough_min_length / res), std::max(0.0, o.hough_max_gap / res));
  std::vector<Segment> hough;
  for (const cv::Vec4i& l : lines) {
    Segment s;
    s.a = cells.point(l[0], l[1]);
    s.b = cells.point(l[2], l[3]);
    if (s.length() > 0.0) hough.push_back(s);
  }
  std::sort(hough.begin(), hough.end(), longer_first);
  return hough;
}

// Beyond the paper: the dominant directions, and the segments snapped to them (and their
// offsets refitted on their cells), longest first.
std::vector<Segment> snapped_segments(const std::vector<Segment>& hough, const Cells& cells,
                                      const WallExtractionOptions& o,
                                      std::vector<double>* directions) {
  const double res = cells.resolution();
  *directions = dominant_directions(hough, o);
  std::vector<Segment> snapped = hough;
  const double band = 0.75 * std::max(o.overlap_width, res);
  snap(&snapped, *directions, o);
  for (Segment& s : snapped) refit_offset(cells, &s, band);
  refine_directions(cells, snapped, directions, band);
  snapped = hough;
  snap(&snapped, *directions, o);
  for (Segment& s : snapped) refit_offset(cells, &s, band);
  std::sort(snapped.begin(), snapped.end(), longer_first);
  return snapped;
}

// Step 3: short segments dropped, then the overlap test from the longest down.
std::vector<Segment> suppress_overlaps(const std::vector<Segment>& snapped, const Cells& cells,
                                       const WallExtractionOptions& o) {
  std::vector<Segment> kept;
  RectangleMask mask(cells, std::max(o.overlap_width, cells.resolution()));
  for (const Segment& s : snapped) {
    if (s.length() < o.min_segment_length) continue;
    if (mask.covered(s) > o.max_overlap_ratio) continue;
    mask.add(s);
    kept.push_back(s);
  }
  return kept;
}

// Hough's ends fall short of the wall's; then collinear merging: overlapping or nearly
// touching pieces of one line are one wall.
void merge_collinear(const Cells& cells, const WallExtractionOptions& o,
                     std::vector<Segment>* segments) {
  std::vector<Segment>& kept = *segments;
  for (Segment& s : kept) extend_ends(cells, &s, o.hough_max_gap);
  const auto gap_between = [](const Segment& s, const Segment& t) {
    const Extent e = extent_on(s, t);
    return std::max(e.lo - s.length(), -e.hi);
  };
  for (bool changed = true; changed;) {
    changed = false;
    for (std::size_t i = 0; i < kept.size() && !changed; ++i)
      for (std::size_t j = i + 1; j < kept.size() && !changed; ++j)
        if (collinear(kept[i], kept[j], o.merge_offset, o) &&
            gap_between(kept[i], kept[j]) <= o.merge_gap) {
          kept[i] = merged(kept[i], kept[j]);
          kept.erase(kept.begin() + static_cast<std::ptrdiff_t>(j));
          changed = true;
        }
    std::sort(kept.begin(), kept.end(), longer_first);
  }
}

// Two faces of one wall: parallel lines a wall's thickness apart, nothing free between, are one
// wall between them. One face seen: the wall lies behind it, away from the free side; seen free
// on both sides, the line is a thin wall's middle and its occupied band its thickness.
std::vector<Segment> pair_faces(const std::vector<Segment>& kept, const Cells& cells,
                                const WallExtractionOptions& o) {
  const double res = cells.resolution();
  std::vector<bool> used(kept.size(), false);
  std::vector<Segment> walls;
  for (std::size_t i = 0; i < kept.size(); ++i) {
    if (used[i]) continue;
    std::optional<std::size_t> partner;
    double best_overlap = 0.0;
    for (std::size_t j = i + 1; j < kept.size(); ++j) {
      if (used[j] ||
          line_angle(kept[i].angle(), kept[j].angle()) > o.merge_angle_deg * kRadiansPerDegree)
        continue;
      const double d = distance_to_line(0.5 * (kept[j].a + kept[j].b), kept[i]);
      if (d < o.min_thickness || d > o.max_thickness) continue;
      const Extent e = extent_on(kept[i], kept[j]);
      const double overlap = std::min(e.hi, kept[i].length()) - std::max(e.lo, 0.0);
      if (overlap < 0.5 * std::min(kept[i].length(), kept[j].length())) continue;
      // The side of i that j lies on, and the cells between them.
      const double side = kept[i].normal().dot(kept[j].a - kept[i].a) > 0.0 ? 1.0 : -1.0;
      const double from = std::max(e.lo, 0.0) / kept[i].length(),
                   to = std::min(e.hi, kept[i].length()) / kept[i].length();
      if (free_share(cells, kept[i], side * 0.5 * d, from, to) > 0.2) continue;
      if (overlap > best_overlap) {
        best_overlap = overlap;
        partner = j;
      }
    }
    Segment w = kept[i];
    if (partner) {
      const Segment& t = kept[*partner];
      const double d = distance_to_line(0.5 * (t.a + t.b), w);
      const double side = w.normal().dot(t.a - w.a) > 0.0 ? 1.0 : -1.0;
      const Extent e = extent_on(w, t);
      const Eigen::Vector2d dir = w.direction(), shift = side * 0.5 * d * w.normal();
      const double lo = std::min(0.0, e.lo), hi = std::max(w.length(), e.hi);
      Segment c;
      c.a = w.a + lo * dir + shift;
      c.b = w.a + hi * dir + shift;
      c.thickness = d;  // a face lies within half a cell of its cells' centres, on average on them
      c.faces = 2;
      used[*partner] = true;
      walls.push_back(c);
      continue;
    }
    // One face seen: the wall lies behind it, away from the free side. Seen free on both
    // sides, the line is a thin wall's middle and its occupied band its thickness.
    const double reach = 3.5 * res;
    bool left = side_free_share(cells, w, 1.0, reach) > 0.3,
         right = side_free_share(cells, w, -1.0, reach) > 0.3;
    if (!left && !right && o.free_side_reach > reach) {
      // Unknown next to the face on both sides: grazing rays from far off. The side free
      // further off, where the other is not, is the side it was seen from.
      const double l = side_free_share(cells, w, 1.0, o.free_side_reach),
                   r = side_free_share(cells, w, -1.0, o.free_side_reach);
      left = l > 0.3 && r < 0.1;
      right = r > 0.3 && l < 0.1;
    }
    const std::optional<double> band =
        left && right ? band_width(cells, w, o.max_thickness) : std::nullopt;
    if (left && right) {
      // Free on both sides: a thin wall's middle; its band is its thickness, unless clutter
      // against it makes the band irregular.
      w.thickness = band ? std::max(res, *band) : o.default_thickness;
      w.faces = band ? 2 : 1;
    } else {
      w.thickness = o.default_thickness;
      w.faces = 1;
      const double side = left ? -1.0 : right ? 1.0 : 0.0;
      const Eigen::Vector2d shift = side * 0.5 * o.default_thickness * w.normal();
      w.a += shift;
      w.b += shift;
    }
    walls.push_back(w);
  }
  std::sort(walls.begin(), walls.end(), longer_first);
  return walls;
}

// A gap in a wall line of this thickness is a doorway: door-sized, the laser saw through it, and
// free space on both sides of the line.
bool is_doorway(const Cells& cells, const Segment& g, double thickness,
                const WallExtractionOptions& o) {
  const double res = cells.resolution();
  if (g.length() < o.door_min_width || g.length() > o.door_max_width) return false;
  const double reach = std::max(3.5 * res, 0.5 * thickness + 2.0 * res);
  return free_share(cells, g, 0.0, 0.15, 0.85) > 0.6 &&
         free_share(cells, g, reach, 0.2, 0.8) > 0.5 &&
         free_share(cells, g, -reach, 0.2, 0.8) > 0.5;
}

bool driven_through(const Segment& g, const std::vector<Eigen::Vector2d>& trajectory) {
  for (std::size_t k = 1; k < trajectory.size(); ++k)
    if (segments_cross(trajectory[k - 1], trajectory[k], g.a, g.b)) return true;
  return false;
}

// Gaps between collinear walls: a doorway where the laser saw through and both sides are free,
// else closed when within join_distance (the holes the paper's step 4 closes). The walls either
// side of a gap become one; the doorways are returned.
std::vector<Gap> close_gaps(const Cells& cells, const WallExtractionOptions& o,
                            const std::vector<Eigen::Vector2d>& trajectory,
                            std::vector<Segment>* segments) {
  std::vector<Segment>& kept = *segments;
  std::vector<Gap> gaps;
  // Which of kept are walls joined across a gap here. Two of them that overlap are one wall
  // joined two ways (the pieces either side of a doorway paired crosswise, 2 merge_offset
  // allowing it): they merge, where other overlapping pieces were left as merge_collinear had them.
  std::vector<char> joined(kept.size(), 0);
  const auto merge = [&](std::size_t i, std::size_t j) {
    Segment m = merged(kept[i], kept[j]);
    m.thickness = std::max(kept[i].thickness, kept[j].thickness);
    m.faces = std::min(kept[i].faces, kept[j].faces);
    kept[i] = m;
    joined[i] = 1;
    kept.erase(kept.begin() + static_cast<std::ptrdiff_t>(j));
    joined.erase(joined.begin() + static_cast<std::ptrdiff_t>(j));
  };
  for (bool changed = true; changed;) {
    changed = false;
    for (std::size_t i = 0; i < kept.size() && !changed; ++i)
      for (std::size_t j = 0; j < kept.size() && !changed; ++j) {
        if (i == j || !collinear(kept[i], kept[j], 2.0 * o.merge_offset, o)) continue;
        const Segment& s = kept[i];
        const Extent e = extent_on(s, kept[j]);
        const Eigen::Vector2d d = s.direction();
        Segment g;  // the gap, along s
        if (e.lo >= s.length()) {
          g.a = s.b;
          g.b = s.a + e.lo * d;
        } else if (e.hi <= 0.0) {
          g.a = s.a + e.hi * d;
          g.b = s.a;
        } else {
          if (joined[i] && joined[j]) {
            merge(i, j);
            changed = true;
          }
          continue;  // other overlapping pieces: merged above, or not one wall
        }
        const bool door = is_doorway(cells, g, std::max(s.thickness, kept[j].thickness), o);
        if (!door && g.length() > o.join_distance) continue;
        if (door) gaps.push_back({g.a, g.b, driven_through(g, trajectory)});
        merge(i, j);
        changed = true;
      }
  }
  return gaps;
}

// Beyond the paper: a doorway beside a corner. Its jamb on the corner's side is a stub of wall
// shorter than min_segment_length (step 3 dropped it), so no two collinear walls bound the gap.
// From a wall's end at p, along its line (u outward), to the face of a wall across the line at
// `face`: the laser saw through a door-sized run, then a stub of occupied cells as thin as the
// wall (not a cabinet standing there) up to that face. The doorway, if so.
std::optional<Segment> doorway_before(const Cells& cells, const Segment& s,
                                      const Eigen::Vector2d& p, const Eigen::Vector2d& u,
                                      double face, const WallExtractionOptions& o) {
  const double res = cells.resolution(), step = 0.5 * res;
  const Eigen::Vector2d n = s.normal();
  const double half = std::max(0.5 * s.thickness, res);
  const auto occupied = [&](double t) {
    for (double c = -half; c <= half + 1e-9; c += step)
      if (cells.at(p + t * u + c * n) == Cell::kOccupied) return true;
    return false;
  };
  // The run seen through, from the wall's end (within a few cells of it).
  double t = 0.0;
  while (t < 3.0 * res && (cells.at(p + t * u) != Cell::kFree || occupied(t))) t += step;
  const double from = t;
  while (t < face && !occupied(t)) t += step;
  const double to = t;
  if (from >= 3.0 * res || to >= face) return std::nullopt;
  // The stub: occupied on the line all the way to the face across, thin: free or unseen beside
  // its middle.
  const double stub = face - to;
  if (stub < 2.0 * res || stub > o.join_distance) return std::nullopt;
  int samples = 0, solid = 0, inside = 0, beside = 0;
  for (double q = to; q < face; q += step, ++samples) {
    solid += occupied(q) ? 1 : 0;
    // Beside the stub's middle (its ends meet the face across and perhaps a leaf at the jamb).
    if (q < to + 2.0 * res || q > face - 2.0 * res) continue;
    ++inside;
    for (double side : {-1.0, 1.0})
      for (double c = half + 2.0 * res; c <= half + 0.3; c += step)
        if (cells.at(p + q * u + side * c * n) == Cell::kOccupied) {
          ++beside;
          break;
        }
  }
  if (solid < 0.9 * samples || beside > 0.2 * inside) return std::nullopt;
  Segment g;
  g.a = p + from * u;
  g.b = p + to * u;
  if (!is_doorway(cells, g, s.thickness, o)) return std::nullopt;
  return g;
}

// Each wall's ends: the walls across its line ahead, nearest first (a door's leaf standing open
// across it may come before the corner), the first with a doorway before it. The wall then runs
// on to that wall with the doorway in it.
void doorways_beside_corners(const Cells& cells, const WallExtractionOptions& o,
                             const std::vector<Eigen::Vector2d>& trajectory,
                             std::vector<Segment>* segments, std::vector<Gap>* gaps) {
  const double res = cells.resolution();
  std::vector<Segment>& kept = *segments;
  for (std::size_t i = 0; i < kept.size(); ++i)
    for (int end = 0; end < 2; ++end) {
      const Segment& s = kept[i];
      const Eigen::Vector2d p = end == 0 ? s.a : s.b;
      const Eigen::Vector2d u = end == 0 ? Eigen::Vector2d(-s.direction()) : s.direction();
      // (distance to the crossing, distance to the face) of each wall across, ahead within a
      // doorway's width and a stub's length.
      std::vector<std::pair<double, double>> across;
      for (std::size_t j = 0; j < kept.size(); ++j) {
        const double angle = line_angle(s.angle(), kept[j].angle());
        if (j == i || angle < kCornerAngle) continue;
        const auto x = crossing(s, kept[j]);
        if (!x) continue;
        const double along = kept[j].direction().dot(*x - kept[j].a), t = u.dot(*x - p);
        if (along < -res || along > kept[j].length() + res || t <= o.door_min_width ||
            t > o.door_max_width + o.join_distance)
          continue;
        across.emplace_back(t, t - 0.5 * kept[j].thickness / std::sin(angle));
      }
      std::sort(across.begin(), across.end());
      for (const auto& [ahead, face] : across) {
        const std::optional<Segment> g = doorway_before(cells, s, p, u, face, o);
        if (!g) continue;
        gaps->push_back({g->a, g->b, driven_through(*g, trajectory)});
        (end == 0 ? kept[i].a : kept[i].b) = p + ahead * u;
        break;
      }
    }
}

// Step 4: extremities joined. The nearest extremity of another wall within join_distance: both
// move to where the two lines cross (a corner). Else an extremity near the side of a wall meets
// its line (a T junction). Walls pulled to a point are dropped.
void join_extremities(double res, const WallExtractionOptions& o, std::vector<Segment>* segments) {
  std::vector<Segment>& kept = *segments;
  for (std::size_t i = 0; i < kept.size(); ++i)
    for (int end = 0; end < 2; ++end) {
      if (kept[i].length() < res) break;  // pulled to a point by an earlier join
      Eigen::Vector2d& p = end == 0 ? kept[i].a : kept[i].b;
      double best = o.join_distance;
      std::optional<std::pair<std::size_t, int>> nearest;
      for (std::size_t j = 0; j < kept.size(); ++j) {
        if (j == i || kept[j].length() < res) continue;
        for (int f = 0; f < 2; ++f) {
          const double d = (p - (f == 0 ? kept[j].a : kept[j].b)).norm();
          if (d < best) {
            best = d;
            nearest = {j, f};
          }
        }
      }
      if (nearest && line_angle(kept[i].angle(), kept[nearest->first].angle()) >= kCornerAngle) {
        Eigen::Vector2d& q = nearest->second == 0 ? kept[nearest->first].a : kept[nearest->first].b;
        if (const auto x = crossing(kept[i], kept[nearest->first]);
            x && (*x - p).norm() <= o.join_distance && (*x - q).norm() <= o.join_distance) {
          p = *x;
          q = *x;
          continue;
        }
      }
      // A T junction: the line of another wall, crossed within its length, near this end.
      double best_t = o.join_distance;
      std::optional<Eigen::Vector2d> meet;
      for (std::size_t j = 0; j < kept.size(); ++j) {
        if (j == i || kept[j].length() < res ||
            line_angle(kept[i].angle(), kept[j].angle()) < kCornerAngle)
          continue;
        const auto x = crossing(kept[i], kept[j]);
        if (!x) continue;
        const double along = kept[j].direction().dot(*x - kept[j].a);
        if (along < 0.0 || along > kept[j].length()) continue;
        // The crossing must lie off this end, not inside the wall (that is a crossing wall).
        const Eigen::Vector2d outward =
            end == 0 ? Eigen::Vector2d(-kept[i].direction()) : kept[i].direction();
        const double ahead = outward.dot(*x - p);
        if (ahead < -0.5 * kept[j].thickness - res || (*x - p).norm() > best_t) continue;
        best_t = (*x - p).norm();
        meet = *x;
      }
      if (meet) p = *meet;
    }
  kept.erase(
      std::remove_if(kept.begin(), kept.end(), [&](const Segment& s) { return s.length() < res; }),
      kept.end());
}

// Structures: walls whose ends touch another wall (within two cells) are one; a structure
// shorter than min_structure_length and no larger than max_furniture_size is furniture. The
// others are the walls.
void keep_structures(const std::vector<Segment>& kept, double res, const WallExtractionOptions& o,
                     WallExtraction* out) {
  std::vector<std::size_t> parent(kept.size());
  std::iota(parent.begin(), parent.end(), 0);
  const std::function<std::size_t(std::size_t)> root = [&](std::size_t i) {
    return parent[i] == i ? i : parent[i] = root(parent[i]);
  };
  const auto near_segment = [&](const Eigen::Vector2d& p, const Segment& s) {
    const double t = std::clamp(s.direction().dot(p - s.a), 0.0, s.length());
    return (s.a + t * s.direction() - p).norm() <= 2.0 * res;
  };
  for (std::size_t i = 0; i < kept.size(); ++i)
    for (std::size_t j = 0; j < kept.size(); ++j)
      if (i != j && (near_segment(kept[i].a, kept[j]) || near_segment(kept[i].b, kept[j])))
        parent[root(i)] = root(j);
  std::map<std::size_t, std::pair<double, Eigen::AlignedBox2d>> structures;
  for (std::size_t i = 0; i < kept.size(); ++i) {
    auto& [length, box] = structures[root(i)];
    length += kept[i].length();
    box.extend(kept[i].a);
    box.extend(kept[i].b);
  }
  for (std::size_t i = 0; i < kept.size(); ++i) {
    const auto& [length, box] = structures[root(i)];
    if (length < o.min_structure_length && box.sizes().maxCoeff() <= o.max_furniture_size) {
      ++out->furniture_segments;
      continue;
    }
    out->walls.push_back({kept[i].a, kept[i].b, kept[i].thickness, kept[i].faces});
  }
}

// Each doorway on the wall holding it: the nearest line whose extent covers its centre.
void place_doorways(const std::vector<Gap>& gaps, const WallExtractionOptions& o,
                    WallExtraction* out) {
  for (const Gap& g : gaps) {
    const Eigen::Vector2d centre = 0.5 * (g.a + g.b);
    // The wall holding the gap: nearest line whose extent covers its centre.
    std::optional<std::size_t> wall;
    double best = 2.0 * o.merge_offset;
    for (std::size_t w = 0; w < out->walls.size(); ++w) {
      Segment s;
      s.a = out->walls[w].from;
      s.b = out->walls[w].to;
      const double along = s.direction().dot(centre - s.a);
      if (along <= 0.0 || along >= s.length()) continue;
      const double d = distance_to_line(centre, s);
      if (d <= best) {
        best = d;
        wall = w;
      }
    }
    if (!wall) continue;
    const WallSegment& w = out->walls[*wall];
    // The opening within the wall: a gap beside a corner can reach past the end that joining
    // the corner put the wall's at; what is left of it under a door's width is no doorway.
    const Eigen::Vector2d dir = (w.to - w.from).normalized();
    const double ga = dir.dot(g.a - w.from), gb = dir.dot(g.b - w.from);
    const double lo = std::max(0.0, std::min(ga, gb)), hi = std::min(w.length(), std::max(ga, gb));
    if (hi - lo < o.door_min_width) continue;
    Doorway d{*wall, 0.5 * (lo + hi), hi - lo, g.driven};
    // Two gaps on one wall that overlap are one doorway seen twice (the lines either side of
    // it merged into the wall two ways): the one driven through, else the wider, stays.
    const auto overlaps = [&](const Doorway& e) {
      return e.wall == d.wall && std::abs(e.offset - d.offset) < 0.5 * (e.width + d.width);
    };
    const auto same = std::find_if(out->doorways.begin(), out->doorways.end(), overlaps);
    if (same == out->doorways.end()) {
      out->doorways.push_back(d);
    } else if (d.driven_through > same->driven_through ||
               (d.driven_through == same->driven_through && d.width > same->width)) {
      *same = d;
    }
  }
}

// Leaves: a wall from a jamb, about as long as the opening, turned from its wall, is the door's
// leaf, and no wall.
void find_leaves(const WallExtractionOptions& o, WallExtraction* out) {
  std::vector<bool> leaf(out->walls.size(), false);
  for (Doorway& d : out->doorways) {
    const WallSegment& w = out->walls[d.wall];
    const Eigen::Vector2d dir = (w.to - w.from).normalized();
    const double wall_yaw = std::atan2(dir.y(), dir.x());
    const std::array<Eigen::Vector2d, 2> jambs = {w.from + (d.offset - 0.5 * d.width) * dir,
                                                  w.from + (d.offset + 0.5 * d.width) * dir};
    double best = o.leaf_reach;
    std::optional<std::size_t> chosen;
    for (std::size_t k = 0; k < out->walls.size(); ++k) {
      const WallSegment& l = out->walls[k];
      if (k == d.wall || leaf[k] ||
          std::abs(l.length() - d.width) > o.leaf_length_tolerance * d.width)
        continue;
      const Eigen::Vector2d ld = (l.to - l.from).normalized();
      if (std::abs(ld.dot(dir)) > std::cos(15.0 * kRadiansPerDegree)) continue;  // along the wall
      for (int j = 0; j < 2; ++j)
        for (int end = 0; end < 2; ++end) {
          const Eigen::Vector2d hinge = end == 0 ? l.from : l.to, tip = end == 0 ? l.to : l.from;
          const double gap = (hinge - jambs[static_cast<std::size_t>(j)]).norm();
          if (gap >= best) continue;
          best = gap;
          const double leaf_yaw = std::atan2(tip.y() - hinge.y(), tip.x() - hinge.x());
          d.leaf_seen = true;
          d.hinge_at_end = j == 1;
          // The door element turns a start-hinged leaf to wall_yaw + open, an end-hinged one to
          // wall_yaw + pi - open.
          d.open = wrap_angle(j == 0 ? leaf_yaw - wall_yaw : wall_yaw + kPi - leaf_yaw);
          chosen = k;
        }
    }
    if (chosen) leaf[*chosen] = true;
  }
  drop_walls(out, leaf);  // a leaf is no door's wall: every doorway stays
}

// The paper's five steps as images: the map, the threshold, Hough's segments, those the overlap
// test kept, and the joined walls with their doorways.
void draw_steps(const Cells& cells, const cv::Mat& binary, const std::vector<Segment>& hough,
                const std::vector<Segment>& suppressed, const WallExtraction& out,
                WallDebugImages* debug) {
  const double res = cells.resolution();
  debug->map = map_image(cells, false);
  debug->threshold = cv::Mat(cells.height(), cells.width(), CV_8UC3, cv::Scalar(255, 255, 255));
  for (int r = 0; r < cells.height(); ++r)
    for (int c = 0; c < cells.width(); ++c)
      if (binary.at<unsigned char>(r, c))
        debug->threshold.at<cv::Vec3b>(cells.height() - 1 - r, c) = cv::Vec3b(0, 0, 0);
  debug->hough = map_image(cells, true);
  for (const Segment& s : hough) draw(&debug->hough, cells, s, cv::Scalar(0, 0, 230));
  debug->suppressed = map_image(cells, true);
  for (std::size_t i = 0; i < suppressed.size(); ++i)
    draw(&debug->suppressed, cells, suppressed[i], colour_of(i));
  debug->joined = map_image(cells, true);
  for (std::size_t i = 0; i < out.walls.size(); ++i) {
    Segment s;
    s.a = out.walls[i].from;
    s.b = out.walls[i].to;
    draw(&debug->joined, cells, s, colour_of(i),
         std::max(1, static_cast<int>(std::lround(out.walls[i].thickness / res))));
  }
  for (const Doorway& d : out.doorways) {
    const WallSegment& w = out.walls[d.wall];
    const Eigen::Vector2d dir = (w.to - w.from).normalized();
    Segment g;
    g.a = w.from + (d.offset - 0.5 * d.width) * dir;
    g.b = w.from + (d.offset + 0.5 * d.width) * dir;
    draw(&debug->joined, cells, g, cv::Scalar(40, 200, 40),
         std::max(2, static_cast<int>(std::lround(w.thickness / res)) + 1));
  }
}

}  // namespace

std::size_t drop_walls(WallExtraction* e, const std::vector<bool>& drop) {
  std::vector<std::size_t> index(e->walls.size(), 0);
  std::vector<WallSegment> kept;
  for (std::size_t k = 0; k < e->walls.size(); ++k) {
    index[k] = kept.size();
    if (!drop[k]) kept.push_back(e->walls[k]);
  }
  std::vector<Doorway> doorways;
  for (Doorway d : e->doorways) {
    if (drop[d.wall]) continue;
    d.wall = index[d.wall];
    doorways.push_back(d);
  }
  const std::size_t gone = e->walls.size() - kept.size();
  e->walls = std::move(kept);
  e->doorways = std::move(doorways);
  return gone;
}

WallExtraction extract_walls(const OccupancyGrid& map, const WallExtractionOptions& o,
                             const std::vector<Eigen::Vector2d>& trajectory,
                             WallDebugImages* debug) {
  WallExtraction out;
  const Cells cells(map, o);
  const double res = map.resolution();
  const cv::Mat binary = threshold_image(cells);
  const std::vector<Segment> hough = hough_segments(binary, cells, o);
  const std::vector<Segment> snapped = snapped_segments(hough, cells, o, &out.dominant_directions);
  std::vector<Segment> kept = suppress_overlaps(snapped, cells, o);
  const std::vector<Segment> suppressed = kept;
  merge_collinear(cells, o, &kept);
  kept = pair_faces(kept, cells, o);
  std::vector<Gap> gaps = close_gaps(cells, o, trajectory, &kept);
  doorways_beside_corners(cells, o, trajectory, &kept, &gaps);
  join_extremities(res, o, &kept);
  keep_structures(kept, res, o, &out);
  place_doorways(gaps, o, &out);
  find_leaves(o, &out);
  if (debug) draw_steps(cells, binary, hough, suppressed, out, debug);
  return out;
}

}  // namespace storey::semantics
