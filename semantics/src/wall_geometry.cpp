// The cells, segments, free-space probes and dominant directions of the wall extraction
// (wall_geometry.hpp).
#include "wall_geometry.hpp"

#include <algorithm>
#include <cmath>
#include <map>

#include "storey/core/angles.hpp"

namespace storey::semantics::detail {

double line_angle(double a, double b) {
  double d = std::fmod(std::abs(a - b), kPi);
  return std::min(d, kPi - d);
}

double distance_to_line(const Eigen::Vector2d& p, const Segment& s) {
  return std::abs(s.normal().dot(p - s.a));
}

std::optional<Eigen::Vector2d> crossing(const Segment& s, const Segment& t) {
  const Eigen::Vector2d d = s.b - s.a, e = t.b - t.a;
  const double den = d.x() * e.y() - d.y() * e.x();
  if (d.norm() < 1e-9 || e.norm() < 1e-9 || std::abs(den) < 1e-9 * d.norm() * e.norm())
    return std::nullopt;
  const Eigen::Vector2d w = t.a - s.a;
  const double u = (w.x() * e.y() - w.y() * e.x()) / den;
  return Eigen::Vector2d(s.a + u * d);
}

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

Extent extent_on(const Segment& s, const Segment& t) {
  const Eigen::Vector2d d = s.direction();
  const double u = d.dot(t.a - s.a), v = d.dot(t.b - s.a);
  return {std::min(u, v), std::max(u, v)};
}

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

double free_share(const Cells& cells, const Segment& s, double offset, double from, double to) {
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

double side_free_share(const Cells& cells, const Segment& s, double side, double reach) {
  double best = 0.0;
  for (double d = 1.5 * cells.resolution(); d <= reach; d += cells.resolution())
    best = std::max(best, free_share(cells, s, side * d));
  return best;
}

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
          int thickness) {
  cv::line(*image, to_image(cells, s.a), to_image(cells, s.b), colour, thickness, cv::LINE_AA, 4);
}

cv::Scalar colour_of(std::size_t i) {
  static const std::array<cv::Scalar, 6> kColours = {
      cv::Scalar(200, 60, 20),  cv::Scalar(20, 20, 200), cv::Scalar(160, 20, 160),
      cv::Scalar(20, 140, 220), cv::Scalar(120, 90, 0),  cv::Scalar(90, 0, 200)};
  return kColours[i % kColours.size()];
}

}  // namespace storey::semantics::detail
