// The cells and segments the wall extraction works on (private to semantics): the map's cells by
// the thresholds, segments and their geometry, the paper's overlap mask, the free-space probes
// and the dominant directions (walls.cpp puts the steps together).
#pragma once

#include <Eigen/Geometry>
#include <array>
#include <opencv2/imgproc.hpp>
#include <optional>
#include <vector>

#include "storey/core/angles.hpp"
#include "storey/semantics/walls.hpp"

namespace storey::semantics::detail {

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
double line_angle(double a, double b);

double distance_to_line(const Eigen::Vector2d& p, const Segment& s);

// Where the lines of two segments cross, unless they are parallel.
std::optional<Eigen::Vector2d> crossing(const Segment& s, const Segment& t);

// The peaks of the length-weighted histogram of directions (one-degree bins, smoothed over five),
// strongest first, those holding dominant_min_share of the length (a building's right angles
// show as two peaks; nothing is assumed of the angle between them).
std::vector<double> dominant_directions(const std::vector<Segment>& segments,
                                        const WallExtractionOptions& o);

void snap(std::vector<Segment>* segments, const std::vector<double>& directions,
          const WallExtractionOptions& o);

// Calls `f` with each occupied cell within half_width of a segment's line, along its length,
// relative to the segment's start.
template <typename F>
inline void for_each_band_cell(const Cells& cells, const Segment& s, double half_width, F&& f) {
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
void refit_offset(const Cells& cells, Segment* s, double half_width);

// The direction (in [0, pi)) of the occupied cells within half_width of a segment's line by
// total least squares, and how many there were.
std::pair<double, int> fit_direction(const Cells& cells, const Segment& s, double half_width);

// The dominant directions refined: the count-weighted mean of the fitted directions of the
// segments snapped to each.
void refine_directions(const Cells& cells, const std::vector<Segment>& snapped,
                       std::vector<double>* directions, double half_width);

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

Extent extent_on(const Segment& s, const Segment& t);

// One segment over both: the length-weighted mean line, from the lowest to the highest
// projection of the four ends.
Segment merged(const Segment& s, const Segment& t);

// Free cells among those sampled along the segment (its middle 80 %) at `offset` to its left
// (negative: right), as a share.
double free_share(const Cells& cells, const Segment& s, double offset, double from = 0.1,
                  double to = 0.9);

// Whether any free cell lies within `reach` on the side (+1 left, -1 right), sampled densely.
double side_free_share(const Cells& cells, const Segment& s, double side, double reach);

// The occupied band across the segment at its samples: from the line out to each side through
// cells that are not free (a wall's inside is never seen), the furthest occupied cell; the
// median width between the two, in metres, or nothing when the widths spread over more than two
// cells (clutter against the wall, not its thickness).
std::optional<double> band_width(const Cells& cells, const Segment& s, double max_width);

// Moves each end of a face line out along its direction while occupied cells go on (within a
// cell across it, over gaps up to max_gap): Hough ends fall short of where a wall ends.
void extend_ends(const Cells& cells, Segment* s, double max_gap);

bool segments_cross(const Eigen::Vector2d& p, const Eigen::Vector2d& q, const Eigen::Vector2d& a,
                    const Eigen::Vector2d& b);

// Drawing: a map-frame point in image pixels (top row first) with 4 fractional bits.
cv::Point to_image(const Cells& cells, const Eigen::Vector2d& p);

cv::Mat map_image(const Cells& cells, bool light);

void draw(cv::Mat* image, const Cells& cells, const Segment& s, const cv::Scalar& colour,
          int thickness = 1);

cv::Scalar colour_of(std::size_t i);

}  // namespace storey::semantics::detail
