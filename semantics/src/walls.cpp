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

namespace storey::semantics {
namespace {

enum class Cell { kFree, kUnknown, kOccupied };

// The map's cells by the options' thresholds, and the map frame to pixels and back.
class Cells {
 public:
  Cells(const OccupancyGrid& map, const WallExtractionOptions& o) : map_(map) {
    state_.resize(static_cast<std::size_t>(map.width()) * static_cast<std::size_t>(map.height()));
    for (int r = 0; r < map.height(); ++r)
      for (int c = 0; c < map.width(); ++c) {
        const double p = map.probability(c, r);
        state_[index(c, r)] = map.log_odds(c, r) == 0.0f  ? Cell::kUnknown
                              : p >= o.occupied_threshold ? Cell::kOccupied
                              : p <= o.free_threshold     ? Cell::kFree
                                                          : Cell::kUnknown;
      }
  }
  int width() const { return map_.width(); }
  int height() const { return map_.height(); }
  double resolution() const { return map_.resolution(); }
  Cell at(int c, int r) const { return map_.contains(c, r) ? state_[index(c, r)] : Cell::kUnknown; }
  Cell at(const Eigen::Vector2d& p) const {
    const Eigen::Vector2i c = map_.cell(p);
    return at(c.x(), c.y());
  }
  // A cell's centre in the map frame, and a point in (fractional) cells.
  Eigen::Vector2d point(double col, double row) const {
    return map_.centre(0, 0) + map_.resolution() * Eigen::Vector2d(col, row);
  }
  Eigen::Vector2d pixel(const Eigen::Vector2d& p) const {
    return (p - map_.centre(0, 0)) / map_.resolution();
  }

 private:
  std::size_t index(int c, int r) const {
    return static_cast<std::size_t>(r) * static_cast<std::size_t>(map_.width()) +
           static_cast<std::size_t>(c);
  }
  const OccupancyGrid& map_;
  std::vector<Cell> state_;
};

struct Segment {
  Eigen::Vector2d a, b;
  double thickness = 0.0;
  int faces = 1;
  double length() const { return (b - a).norm(); }
  Eigen::Vector2d direction() const { return (b - a).normalized(); }
  Eigen::Vector2d normal() const {
    const Eigen::Vector2d d = direction();
    return {-d.y(), d.x()};
  }
  double angle() const {  // in [0, pi)
    double t = std::atan2(b.y() - a.y(), b.x() - a.x());
    if (t < 0.0) t += kPi;
    return t >= kPi ? t - kPi : t;
  }
};

// The angle between two undirected directions, in [0, pi/2].
double line_angle(double a, double b) {
  double d = std::fmod(std::abs(a - b), kPi);
  return std::min(d, kPi - d);
}

double distance_to_line(const Eigen::Vector2d& p, const Segment& s) {
  return std::abs(s.normal().dot(p - s.a));
}

// Where the lines of two segments cross, unless they are parallel.
std::optional<Eigen::Vector2d> crossing(const Segment& s, const Segment& t) {
  const Eigen::Vector2d d = s.b - s.a, e = t.b - t.a;
  const double den = d.x() * e.y() - d.y() * e.x();
  if (d.norm() < 1e-9 || e.norm() < 1e-9 || std::abs(den) < 1e-9 * d.norm() * e.norm())
    return std::nullopt;
  const Eigen::Vector2d w = t.a - s.a;
  const double u = (w.x() * e.y() - w.y() * e.x()) / den;
  return Eigen::Vector2d(s.a + u * d);
}

// The peaks of the length-weighted histogram of directions (one-degree bins, smoothed over five),
// strongest first, those holding dominant_min_share of the length (a building's right angles
// show as two peaks; nothing is assumed of the angle between them).
std::vector<double> dominant_directions(const std::vector<Segment>& segments,
                                        const WallExtractionOptions& o) {
  std::array<double, 180> hist{};
  double total = 0.0;
  for (const Segment& s : segments) {
    const int bin = static_cast<int>(std::floor(s.angle() / kRadiansPerDegree)) % 180;
    hist[static_cast<std::size_t>(bin)] += s.length();
    total += s.length();
  }
  std::vector<double> out;
  if (total <= 0.0 || o.snap_tolerance_deg <= 0.0) return out;
  const int reach = std::max(1, static_cast<int>(std::lround(o.snap_tolerance_deg)));
  std::array<bool, 180> taken{};
  for (int round = 0; round < 8; ++round) {
    // The window of +- reach bins holding the most length among those not taken.
    double best = 0.0;
    int at = -1;
    for (int i = 0; i < 180; ++i) {
      if (taken[static_cast<std::size_t>(i)]) continue;
      double sum = 0.0;
      for (int k = -2; k <= 2; ++k) sum += hist[static_cast<std::size_t>((i + k + 180) % 180)];
      if (sum > best) {
        best = sum;
        at = i;
      }
    }
    if (at < 0) break;
    // Its direction: the length-weighted mean of the segments within the tolerance.
    double sx = 0.0, sy = 0.0, share = 0.0;
    const double centre = (at + 0.5) * kRadiansPerDegree;
    for (const Segment& s : segments)
      if (line_angle(s.angle(), centre) <= reach * kRadiansPerDegree) {
        sx += s.length() * std::cos(2.0 * s.angle());
        sy += s.length() * std::sin(2.0 * s.angle());
        share += s.length();
      }
    for (int k = -2 * reach; k <= 2 * reach; ++k)
      taken[static_cast<std::size_t>((at + k + 180) % 180)] = true;
    if (share / total < o.dominant_min_share) continue;
    double direction = 0.5 * std::atan2(sy, sx);
    if (direction < 0.0) direction += kPi;
    out.push_back(direction);
  }
  return out;
}

void snap(std::vector<Segment>* segments, const std::vector<double>& directions,
          const WallExtractionOptions& o) {
  for (Segment& s : *segments) {
    double best = o.snap_tolerance_deg * kRadiansPerDegree;
    std::optional<double> to;
    for (double d : directions)
      if (const double a = line_angle(s.angle(), d); a <= best) {
        best = a;
        to = d;
      }
    if (!to) continue;
    const Eigen::Vector2d mid = 0.5 * (s.a + s.b), dir(std::cos(*to), std::sin(*to));
    const double half = 0.5 * s.length();
    // Keep the segment's sense (a before b along its own direction).
    const double sense = dir.dot(s.b - s.a) >= 0.0 ? 1.0 : -1.0;
    s.a = mid - sense * half * dir;
    s.b = mid + sense * half * dir;
  }
}

// Calls `f` with each occupied cell within half_width of a segment's line, along its length,
// relative to the segment's start.
template <typename F>
void for_each_band_cell(const Cells& cells, const Segment& s, double half_width, F&& f) {
  const Eigen::Vector2d n = s.normal(), d = s.direction();
  const Eigen::Vector2d lo =
      cells.pixel(s.a.cwiseMin(s.b)).array() - half_width / cells.resolution() - 1.0;
  const Eigen::Vector2d hi =
      cells.pixel(s.a.cwiseMax(s.b)).array() + half_width / cells.resolution() + 1.0;
  for (int r = std::max(0, static_cast<int>(lo.y()));
       r <= std::min(cells.height() - 1, static_cast<int>(hi.y())); ++r)
    for (int c = std::max(0, static_cast<int>(lo.x()));
         c <= std::min(cells.width() - 1, static_cast<int>(hi.x())); ++c) {
      if (cells.at(c, r) != Cell::kOccupied) continue;
      const Eigen::Vector2d q = cells.point(c, r) - s.a;
      if (d.dot(q) < 0.0 || d.dot(q) > s.length() || std::abs(n.dot(q)) > half_width) continue;
      f(q);
    }
}

// Moves a segment across itself onto the mean of the occupied cells within half_width of its
// line (along its length): a Hough line crossing a band of cells at a slant, once turned to its
// dominant direction, lies off the band's middle.
void refit_offset(const Cells& cells, Segment* s, double half_width) {
  const Eigen::Vector2d n = s->normal();
  double sum = 0.0;
  int count = 0;
  for_each_band_cell(cells, *s, half_width, [&](const Eigen::Vector2d& q) {
    sum += n.dot(q);
    ++count;
  });
  if (count == 0) return;
  const Eigen::Vector2d shift = (sum / count) * n;
  s->a += shift;
  s->b += shift;
}

// The direction (in [0, pi)) of the occupied cells within half_width of a segment's line by
// total least squares, and how many there were.
std::pair<double, int> fit_direction(const Cells& cells, const Segment& s, double half_width) {
  Eigen::Vector2d mean = Eigen::Vector2d::Zero();
  Eigen::Matrix2d second = Eigen::Matrix2d::Zero();
  int count = 0;
  for_each_band_cell(cells, s, half_width, [&](const Eigen::Vector2d& q) {
    mean += q;
    second += q * q.transpose();
    ++count;
  });
  if (count < 3) return {s.angle(), 0};
  mean /= count;
  const Eigen::Matrix2d cov = second / count - mean * mean.transpose();
  double t = 0.5 * std::atan2(2.0 * cov(0, 1), cov(0, 0) - cov(1, 1));
  if (t < 0.0) t += kPi;
  return {t >= kPi ? t - kPi : t, count};
}

// The dominant directions refined: the count-weighted mean of the fitted directions of the
// segments snapped to each.
void refine_directions(const Cells& cells, const std::vector<Segment>& snapped,
                       std::vector<double>* directions, double half_width) {
  for (double& dir : *directions) {
    double sum = 0.0, weight = 0.0;
    for (const Segment& s : snapped) {
      if (line_angle(s.angle(), dir) > 1e-6) continue;
      const auto [t, count] = fit_direction(cells, s, half_width);
      const double off = std::remainder(t - dir, kPi);
      if (count == 0 || std::abs(off) > 2.0 * kRadiansPerDegree) continue;
      sum += count * off;
      weight += count;
    }
    if (weight > 0.0) dir = std::fmod(dir + sum / weight + kPi, kPi);
  }
}

// The paper's overlap test on a mask of the kept rectangles, at twice the map's resolution.
class RectangleMask {
 public:
  RectangleMask(const Cells& cells, double width)
      : cells_(cells),
        width_(width),
        mask_(cv::Mat::zeros(2 * cells.height() + 2, 2 * cells.width() + 2, CV_8U)) {}
  // The share of the segment's rectangle already covered.
  double covered(const Segment& s) const {
    std::array<cv::Point, 4> corners = rectangle(s);
    const cv::Rect box =
        cv::boundingRect(corners) & cv::Rect(0, 0, mask_.cols * 16, mask_.rows * 16);
    const cv::Rect roi(box.x / 16, box.y / 16, box.width / 16 + 2, box.height / 16 + 2);
    const cv::Rect inside = roi & cv::Rect(0, 0, mask_.cols, mask_.rows);
    if (inside.area() == 0) return 0.0;
    cv::Mat own = cv::Mat::zeros(inside.size(), CV_8U);
    for (cv::Point& p : corners) p -= cv::Point(inside.x * 16, inside.y * 16);
    cv::fillConvexPoly(own, corners.data(), 4, cv::Scalar(255), cv::LINE_8, 4);
    const int total = cv::countNonZero(own);
    if (total == 0) return 0.0;
    cv::Mat both;
    cv::bitwise_and(own, mask_(inside), both);
    return static_cast<double>(cv::countNonZero(both)) / total;
  }
  void add(const Segment& s) {
    const std::array<cv::Point, 4> corners = rectangle(s);
    cv::fillConvexPoly(mask_, corners.data(), 4, cv::Scalar(255), cv::LINE_8, 4);
  }

 private:
  // Corners in mask pixels with 4 fractional bits (cv's shift), offset by one pixel.
  std::array<cv::Point, 4> rectangle(const Segment& s) const {
    const Eigen::Vector2d n = s.normal() * (0.5 * width_);
    std::array<cv::Point, 4> out;
    const std::array<Eigen::Vector2d, 4> p = {s.a + n, s.b + n, s.b - n, s.a - n};
    for (std::size_t i = 0; i < 4; ++i) {
      const Eigen::Vector2d q = (cells_.pixel(p[i]) * 2.0 + Eigen::Vector2d(1.5, 1.5)) * 16.0;
      out[i] =
          cv::Point(static_cast<int>(std::lround(q.x())), static_cast<int>(std::lround(q.y())));
    }
    return out;
  }
  const Cells& cells_;
  double width_;
  cv::Mat mask_;
};

// Projections of both segments' ends on s's direction, from s.a.
struct Extent {
  double lo, hi;
};
Extent extent_on(const Segment& s, const Segment& t) {
  const Eigen::Vector2d d = s.direction();
  const double u = d.dot(t.a - s.a), v = d.dot(t.b - s.a);
  return {std::min(u, v), std::max(u, v)};
}

// One segment over both: the length-weighted mean line, from the lowest to the highest
// projection of the four ends.
Segment merged(const Segment& s, const Segment& t) {
  Eigen::Vector2d dt = t.direction();
  if (dt.dot(s.direction()) < 0.0) dt = -dt;
  const Eigen::Vector2d d = (s.length() * s.direction() + t.length() * dt).normalized();
  const Eigen::Vector2d c =
      (s.length() * 0.5 * (s.a + s.b) + t.length() * 0.5 * (t.a + t.b)) / (s.length() + t.length());
  double lo = 1e300, hi = -1e300;
  for (const Eigen::Vector2d& p : {s.a, s.b, t.a, t.b}) {
    lo = std::min(lo, d.dot(p - c));
    hi = std::max(hi, d.dot(p - c));
  }
  Segment out = s;
  out.a = c + lo * d;
  out.b = c + hi * d;
  return out;
}

// Free cells among those sampled along the segment (its middle 80 %) at `offset` to its left
// (negative: right), as a share.
double free_share(const Cells& cells, const Segment& s, double offset, double from = 0.1,
                  double to = 0.9) {
  const double step = 0.5 * cells.resolution();
  const int n = std::max(1, static_cast<int>((to - from) * s.length() / step));
  int free = 0;
  for (int i = 0; i <= n; ++i) {
    const double t = from + (to - from) * i / n;
    const Eigen::Vector2d p = s.a + t * (s.b - s.a) + offset * s.normal();
    free += cells.at(p) == Cell::kFree;
  }
  return static_cast<double>(free) / (n + 1);
}

// Whether any free cell lies within `reach` on the side (+1 left, -1 right), sampled densely.
double side_free_share(const Cells& cells, const Segment& s, double side, double reach) {
  double best = 0.0;
  for (double d = 1.5 * cells.resolution(); d <= reach; d += cells.resolution())
    best = std::max(best, free_share(cells, s, side * d));
  return best;
}

// The occupied band across the segment at its samples: from the line out to each side through
// cells that are not free (a wall's inside is never seen), the furthest occupied cell; the
// median width between the two, in metres, or nothing when the widths spread over more than two
// cells (clutter against the wall, not its thickness).
std::optional<double> band_width(const Cells& cells, const Segment& s, double max_width) {
  const double r = cells.resolution();
  std::vector<double> widths;
  for (double t = 0.05; t <= 0.95; t += 0.05) {
    const Eigen::Vector2d p = s.a + t * (s.b - s.a);
    if (cells.at(p) == Cell::kFree) continue;
    std::array<double, 2> reach{-1.0, -1.0};
    for (int side = 0; side < 2; ++side)
      for (double d = 0.0; d <= 0.5 * max_width; d += r) {
        const Cell c = cells.at(Eigen::Vector2d(p + (side ? -d : d) * s.normal()));
        if (c == Cell::kFree) break;
        if (c == Cell::kOccupied) reach[static_cast<std::size_t>(side)] = d;
      }
    if (reach[0] < 0.0 || reach[1] < 0.0) continue;
    widths.push_back(reach[0] + reach[1] + r);
  }
  if (widths.empty()) return r;
  std::sort(widths.begin(), widths.end());
  const double q1 = widths[widths.size() / 4], q3 = widths[widths.size() * 3 / 4];
  if (q3 - q1 > 2.0 * r + 1e-9) return std::nullopt;
  return widths[widths.size() / 2];
}

// Moves each end of a face line out along its direction while occupied cells go on (within a
// cell across it, over gaps up to max_gap): Hough ends fall short of where a wall ends.
void extend_ends(const Cells& cells, Segment* s, double max_gap) {
  const double r = cells.resolution(), step = 0.5 * r;
  const Eigen::Vector2d n = s->normal();
  for (int end = 0; end < 2; ++end) {
    Eigen::Vector2d& p = end == 0 ? s->a : s->b;
    const Eigen::Vector2d out = end == 0 ? Eigen::Vector2d(s->a - s->b).normalized()
                                         : Eigen::Vector2d(s->b - s->a).normalized();
    double last = 0.0;
    for (double t = step; t - last <= max_gap + step; t += step) {
      const Eigen::Vector2d q = p + t * out;
      bool hit = false;
      for (double k : {0.0, -1.0, 1.0})
        hit = hit || cells.at(Eigen::Vector2d(q + k * r * n)) == Cell::kOccupied;
      if (hit) last = t;
    }
    p += last * out;
  }
}

bool segments_cross(const Eigen::Vector2d& p, const Eigen::Vector2d& q, const Eigen::Vector2d& a,
                    const Eigen::Vector2d& b) {
  const auto orient = [](const Eigen::Vector2d& u, const Eigen::Vector2d& v,
                         const Eigen::Vector2d& w) {
    const double c = (v.x() - u.x()) * (w.y() - u.y()) - (v.y() - u.y()) * (w.x() - u.x());
    return (c > 0.0) - (c < 0.0);
  };
  return orient(p, q, a) * orient(p, q, b) < 0 && orient(a, b, p) * orient(a, b, q) < 0;
}

// Drawing: a map-frame point in image pixels (top row first) with 4 fractional bits.
cv::Point to_image(const Cells& cells, const Eigen::Vector2d& p) {
  const Eigen::Vector2d q = cells.pixel(p);
  return {static_cast<int>(std::lround((q.x() + 0.5) * 16.0)),
          static_cast<int>(std::lround((cells.height() - 0.5 - q.y()) * 16.0))};
}

cv::Mat map_image(const Cells& cells, bool light) {
  cv::Mat out(cells.height(), cells.width(), CV_8UC3);
  for (int r = 0; r < cells.height(); ++r)
    for (int c = 0; c < cells.width(); ++c) {
      const Cell s = cells.at(c, r);
      const unsigned char v = s == Cell::kOccupied ? (light ? 150 : 0)
                              : s == Cell::kFree   ? 254
                                                   : (light ? 225 : 205);
      out.at<cv::Vec3b>(cells.height() - 1 - r, c) = cv::Vec3b(v, v, v);
    }
  return out;
}

void draw(cv::Mat* image, const Cells& cells, const Segment& s, const cv::Scalar& colour,
          int thickness = 1) {
  cv::line(*image, to_image(cells, s.a), to_image(cells, s.b), colour, thickness, cv::LINE_AA, 4);
}

cv::Scalar colour_of(std::size_t i) {
  static const std::array<cv::Scalar, 6> kColours = {
      cv::Scalar(200, 60, 20),  cv::Scalar(20, 20, 200), cv::Scalar(160, 20, 160),
      cv::Scalar(20, 140, 220), cv::Scalar(120, 90, 0),  cv::Scalar(90, 0, 200)};
  return kColours[i % kColours.size()];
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

  // Step 1: the threshold.
  cv::Mat binary = cv::Mat::zeros(cells.height(), cells.width(), CV_8U);
  for (int r = 0; r < cells.height(); ++r)
    for (int c = 0; c < cells.width(); ++c)
      if (cells.at(c, r) == Cell::kOccupied) binary.at<unsigned char>(r, c) = 255;

  cv::Mat lines_image = binary;
  if (o.close_gap > 0.0) {
    const int k = 2 * static_cast<int>(std::ceil(0.5 * o.close_gap / res)) + 1;
    cv::morphologyEx(binary, lines_image, cv::MORPH_CLOSE,
                     cv::getStructuringElement(cv::MORPH_RECT, cv::Size(k, k)));
  }

  // Step 2: the probabilistic Hough transform (Kiryati et al. 1991, as OpenCV has it).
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
  // Sorted by length (then by position, so that equal lengths keep one order on every run).
  const auto by_length = [](const Segment& x, const Segment& y) {
    if (x.length() != y.length()) return x.length() > y.length();
    if (x.a.x() != y.a.x()) return x.a.x() < y.a.x();
    return x.a.y() < y.a.y();
  };
  std::sort(hough.begin(), hough.end(), by_length);

  // Beyond the paper: the dominant directions, and snapping to them.
  out.dominant_directions = dominant_directions(hough, o);
  std::vector<Segment> snapped = hough;
  const double band = 0.75 * std::max(o.overlap_width, res);
  snap(&snapped, out.dominant_directions, o);
  for (Segment& s : snapped) refit_offset(cells, &s, band);
  refine_directions(cells, snapped, &out.dominant_directions, band);
  snapped = hough;
  snap(&snapped, out.dominant_directions, o);
  for (Segment& s : snapped) refit_offset(cells, &s, band);
  std::sort(snapped.begin(), snapped.end(), by_length);

  // Step 3: short segments dropped, then the overlap test from the longest down.
  std::vector<Segment> kept;
  {
    RectangleMask mask(cells, std::max(o.overlap_width, res));
    for (const Segment& s : snapped) {
      if (s.length() < o.min_segment_length) continue;
      if (mask.covered(s) > o.max_overlap_ratio) continue;
      mask.add(s);
      kept.push_back(s);
    }
  }
  const std::vector<Segment> suppressed = kept;

  // Hough's ends fall short of the wall's; then collinear merging: overlapping or nearly
  // touching pieces of one line are one wall.
  for (Segment& s : kept) extend_ends(cells, &s, o.hough_max_gap);
  const auto collinear = [&](const Segment& s, const Segment& t, double offset) {
    return line_angle(s.angle(), t.angle()) <= o.merge_angle_deg * kRadiansPerDegree &&
           distance_to_line(0.5 * (t.a + t.b), s) <= offset &&
           distance_to_line(0.5 * (s.a + s.b), t) <= offset;
  };
  const auto gap_between = [](const Segment& s, const Segment& t) {
    const Extent e = extent_on(s, t);
    return std::max(e.lo - s.length(), -e.hi);
  };
  for (bool changed = true; changed;) {
    changed = false;
    for (std::size_t i = 0; i < kept.size() && !changed; ++i)
      for (std::size_t j = i + 1; j < kept.size() && !changed; ++j)
        if (collinear(kept[i], kept[j], o.merge_offset) &&
            gap_between(kept[i], kept[j]) <= o.merge_gap) {
          kept[i] = merged(kept[i], kept[j]);
          kept.erase(kept.begin() + static_cast<std::ptrdiff_t>(j));
          changed = true;
        }
    std::sort(kept.begin(), kept.end(), by_length);
  }

  // Two faces of one wall: parallel lines a wall's thickness apart, nothing free between.
  {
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
        c.thickness =
            d;  // a face lies within half a cell of its cells' centres, on average on them
        c.faces = 2;
        used[*partner] = true;
        walls.push_back(c);
        continue;
      }
      // One face seen: the wall lies behind it, away from the free side. Seen free on both
      // sides, the line is a thin wall's middle and its occupied band its thickness.
      const double reach = 3.5 * res;
      const bool left = side_free_share(cells, w, 1.0, reach) > 0.3,
                 right = side_free_share(cells, w, -1.0, reach) > 0.3;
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
    kept = walls;
    std::sort(kept.begin(), kept.end(), by_length);
  }

  // Gaps between collinear walls: a doorway where the laser saw through and both sides are
  // free, else closed when within join_distance (the holes the paper's step 4 closes).
  struct Gap {
    Eigen::Vector2d a, b;
    bool driven = false;
  };
  std::vector<Gap> gaps;
  for (bool changed = true; changed;) {
    changed = false;
    for (std::size_t i = 0; i < kept.size() && !changed; ++i)
      for (std::size_t j = 0; j < kept.size() && !changed; ++j) {
        if (i == j || !collinear(kept[i], kept[j], 2.0 * o.merge_offset)) continue;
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
          continue;  // overlapping: merged above
        }
        const double gap = g.length();
        bool door = false;
        if (gap >= o.door_min_width && gap <= o.door_max_width) {
          const double through = free_share(cells, g, 0.0, 0.15, 0.85);
          const double reach =
              std::max(3.5 * res, 0.5 * std::max(s.thickness, kept[j].thickness) + 2.0 * res);
          door = through > 0.6 && free_share(cells, g, reach, 0.2, 0.8) > 0.5 &&
                 free_share(cells, g, -reach, 0.2, 0.8) > 0.5;
        }
        if (!door && gap > o.join_distance) continue;
        if (door) {
          Gap doorway{g.a, g.b, false};
          for (std::size_t k = 1; k < trajectory.size(); ++k)
            doorway.driven =
                doorway.driven || segments_cross(trajectory[k - 1], trajectory[k], g.a, g.b);
          gaps.push_back(doorway);
        }
        Segment m = merged(s, kept[j]);
        m.thickness = std::max(s.thickness, kept[j].thickness);
        m.faces = std::min(s.faces, kept[j].faces);
        kept[i] = m;
        kept.erase(kept.begin() + static_cast<std::ptrdiff_t>(j));
        changed = true;
      }
  }

  // Step 4: extremities joined. The nearest extremity of another wall within join_distance:
  // both move to where the two lines cross (a corner). Else an extremity near the side of a
  // wall meets its line (a T junction).
  const double corner_angle = 30.0 * kRadiansPerDegree;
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
      if (nearest && line_angle(kept[i].angle(), kept[nearest->first].angle()) >= corner_angle) {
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
            line_angle(kept[i].angle(), kept[j].angle()) < corner_angle)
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
  // Structures: walls whose ends touch another wall (within two cells) are one.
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
      ++out.furniture_segments;
      continue;
    }
    out.walls.push_back({kept[i].a, kept[i].b, kept[i].thickness, kept[i].faces});
  }
  for (const Gap& g : gaps) {
    const Eigen::Vector2d centre = 0.5 * (g.a + g.b);
    // The wall holding the gap: nearest line whose extent covers its centre.
    std::optional<std::size_t> wall;
    double best = 2.0 * o.merge_offset;
    for (std::size_t w = 0; w < out.walls.size(); ++w) {
      Segment s;
      s.a = out.walls[w].from;
      s.b = out.walls[w].to;
      const double along = s.direction().dot(centre - s.a);
      if (along <= 0.0 || along >= s.length()) continue;
      const double d = distance_to_line(centre, s);
      if (d <= best) {
        best = d;
        wall = w;
      }
    }
    if (!wall) continue;
    const WallSegment& w = out.walls[*wall];
    Doorway d{*wall, (w.to - w.from).normalized().dot(centre - w.from), (g.b - g.a).norm(),
              g.driven};
    out.doorways.push_back(d);
  }

  // Leaves: a wall from a jamb, about as long as the opening, turned from its wall.
  std::vector<bool> leaf(out.walls.size(), false);
  for (Doorway& d : out.doorways) {
    const WallSegment& w = out.walls[d.wall];
    const Eigen::Vector2d dir = (w.to - w.from).normalized();
    const double wall_yaw = std::atan2(dir.y(), dir.x());
    const std::array<Eigen::Vector2d, 2> jambs = {w.from + (d.offset - 0.5 * d.width) * dir,
                                                  w.from + (d.offset + 0.5 * d.width) * dir};
    double best = o.leaf_reach;
    std::optional<std::size_t> chosen;
    for (std::size_t k = 0; k < out.walls.size(); ++k) {
      const WallSegment& l = out.walls[k];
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
          d.open =
              std::remainder(j == 0 ? leaf_yaw - wall_yaw : wall_yaw + kPi - leaf_yaw, 2.0 * kPi);
          chosen = k;
        }
    }
    if (chosen) leaf[*chosen] = true;
  }
  drop_walls(&out, leaf);  // a leaf is no door's wall: every doorway stays

  if (debug) {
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
  return out;
}

}  // namespace storey::semantics
