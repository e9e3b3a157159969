#include "storey/slam/scan_matching.hpp"

#include <ceres/ceres.h>
#include <ceres/cubic_interpolation.h>

#include <opencv2/core.hpp>

#include <algorithm>
#include <cmath>
#include <limits>

namespace storey::slam {
namespace {

struct Candidate {
  int angle = 0, x = 0, y = 0;  // angle index, cell offsets
  double score = 0.0;           // an upper bound of the scores of the poses it covers
};

// static_cast<int>(std::floor(v)) for v within int's range, without the library's floor
// (which a build for the x86-64 baseline makes a sequence of bit operations).
int floor_to_int(double v) {
  const int i = static_cast<int>(v);
  return i - (v < static_cast<double>(i) ? 1 : 0);
}

bool by_score(const Candidate& a, const Candidate& b) {
  if (a.score != b.score) return a.score > b.score;
  // Equal scores: the smallest move wins, so that the result does not depend on sort order.
  const int ma = std::abs(a.x) + std::abs(a.y) + std::abs(a.angle);
  const int mb = std::abs(b.x) + std::abs(b.y) + std::abs(b.angle);
  if (ma != mb) return ma < mb;
  return std::tie(a.angle, a.x, a.y) < std::tie(b.angle, b.x, b.y);
}

class Search {
 public:
  // `cells` per angle: the points' cells at the window's centre, counted from the grids'
  // min_cell, the `near` first (the others are beyond Group's reach). Points that fall outside
  // the grids (and `slack` cells beyond) at every offset of the window score 0 wherever the
  // search puts them, so they are left out of the sums (the mean still counts them).
  Search(const PrecomputationGrids& grids, std::vector<std::vector<Eigen::Vector2i>> cells,
         std::size_t near, std::vector<double> angle_penalty, int window, double cell_penalty,
         int slack = 0)
      : grids_(grids),
        cells_(std::move(cells)),
        angle_penalty_(std::move(angle_penalty)),
        window_(window),
        cell_penalty_(cell_penalty),
        lo_(grids.min_probability()),
        scale_((grids.max_probability() - grids.min_probability()) /
               (255.0 * static_cast<double>(cells_.front().size()))) {
    for (int h = 0; h < grids.depth(); ++h) levels_.push_back(grids.level(h));
    indices_.resize(levels_.size() * cells_.size());
    // The top level's values cover the most: cells from margin - offset to width - offset -
    // margin - 1 of the base (beyond, its margin of zeros).
    const PrecomputationGrids::LevelView& top = levels_.back();
    const int m = top.margin;
    const int reach = window + slack;
    const Eigen::Vector2i lowest(m - top.offset - reach, m - top.offset - reach);
    const Eigen::Vector2i highest(top.width - top.offset - m - 1 + reach,
                                  top.height - top.offset - m - 1 + reach);
    const auto outside = [&](const Eigen::Vector2i& p) {
      return (p.array() < lowest.array()).any() || (p.array() > highest.array()).any();
    };
    const auto box_of = [](auto begin, auto end) {
      Box b{Eigen::Vector2i::Zero(), Eigen::Vector2i::Zero()};
      if (begin != end) b = {*begin, *begin};
      for (auto p = begin; p != end; ++p) {
        b.min = b.min.cwiseMin(*p);
        b.max = b.max.cwiseMax(*p);
      }
      return b;
    };
    for (std::vector<Eigen::Vector2i>& c : cells_) {
      const auto split = c.begin() + static_cast<std::ptrdiff_t>(std::min(near, c.size()));
      const auto near_end = std::remove_if(c.begin(), split, outside);
      const auto far_end = std::remove_if(split, c.end(), outside);
      const auto kept = std::copy(split, far_end, near_end);
      c.erase(kept, c.end());
      const std::size_t n = static_cast<std::size_t>(near_end - c.begin());
      parts_.push_back({n, box_of(c.begin(), c.end()),
                        box_of(c.begin(), c.begin() + static_cast<std::ptrdiff_t>(n)),
                        box_of(c.begin() + static_cast<std::ptrdiff_t>(n), c.end())});
    }
  }

  // The bound over the 2^h x 2^h offsets from (c.x, c.y): the largest mean probability less
  // the smallest motion penalty among them.
  double score(int h, const Candidate& c) const {
    return lo_ + scale_ * static_cast<double>(sum(h, c.angle, c.x, c.y, Part::all)) -
           square_penalty(h, c.x, c.y) - angle_penalty_[static_cast<std::size_t>(c.angle)];
  }

  // Angles taken together (match_correlative): `count` of them from `first`, whose near
  // points' cells lie within `shift` cells of those at the angle `centre`, each way.
  struct Group {
    int first, count, centre;
    double penalty;  // the smallest angle penalty among them
  };
  void set_groups(std::vector<Group> groups, int shift) {
    groups_ = std::move(groups);
    shift_ = shift;
  }

  // The bound over group c.angle's angles and the 2^(top-1) x 2^(top-1) offsets from (c.x,
  // c.y). For the near points, the top level (which bounds 2^top cells) read `shift` cells
  // before the centre angle's cells covers every cell a point takes at any of those poses, as
  // 2^(top-1) + 2 shift is at most 2^top; the far points, which move further, add the most
  // that level top - 1 gives them at any one of the angles.
  double group_score(const Candidate& c) const {
    const Group& g = groups_[static_cast<std::size_t>(c.angle)];
    const int top = grids_.depth() - 1;
    std::int64_t far = 0;
    for (int a = g.first; a < g.first + g.count; ++a)
      far = std::max(far, sum(top - 1, a, c.x, c.y, Part::far));
    const std::int64_t near = sum(top, g.centre, c.x - shift_, c.y - shift_, Part::near);
    return lo_ + scale_ * static_cast<double>(near + far) - square_penalty(top - 1, c.x, c.y) -
           g.penalty;
  }

  // The best pose of the groups' candidates (group_score, sorted) above min_score: each group
  // good enough is split into its angles at level top - 1, and those searched as below.
  Candidate search_groups(const std::vector<Candidate>& roots, double min_score, bool* found) {
    const int h = grids_.depth() - 2;
    return descend(roots, h, h, min_score, found,
                   [&](const Candidate& root, std::vector<Candidate>& children) {
                     const Group& g = groups_[static_cast<std::size_t>(root.angle)];
                     for (int a = g.first; a < g.first + g.count; ++a)
                       children.push_back({a, root.x, root.y, 0.0});
                   });
  }

  // Offsets within `radius` cells of (x, y), at any angle, are left out of later searches.
  void exclude(int x, int y, double radius) {
    exclude_x_ = x;
    exclude_y_ = y;
    exclude_r2_ = radius * radius;
  }

  Candidate branch_and_bound(const std::vector<Candidate>& candidates, int h, double min_score,
                             bool* found) {
    if (candidates.empty()) {
      *found = false;
      return Candidate{};
    }
    if (h == 0) {
      for (const Candidate& c : candidates) {
        if (excluded(c, 0)) continue;
        *found = c.score > min_score;
        return c;
      }
      *found = false;
      return candidates.front();
    }
    const int half = 1 << (h - 1);
    return descend(candidates, h, h - 1, min_score, found,
                   [&](const Candidate& c, std::vector<Candidate>& children) {
                     for (int dx : {0, half})
                       for (int dy : {0, half})
                         if (c.x + dx <= window_ && c.y + dy <= window_)
                           children.push_back({c.angle, c.x + dx, c.y + dy, 0.0});
                   });
  }

 private:
  // The best of `candidates` (their bounds at level h, sorted) above min_score: each good
  // enough is split by `split(candidate, children)` into candidates of level child_h, which are
  // scored, sorted and searched in turn.
  template <typename Split>
  Candidate descend(const std::vector<Candidate>& candidates, int h, int child_h, double min_score,
                    bool* found, const Split& split) {
    Candidate best;
    best.score = min_score;
    *found = false;
    std::vector<Candidate> children;
    for (const Candidate& c : candidates) {
      if (c.score <= best.score) break;
      if (excluded(c, h)) continue;
      children.clear();
      split(c, children);
      for (Candidate& child : children) child.score = score(child_h, child);
      std::sort(children.begin(), children.end(), by_score);
      bool child_found = false;
      const Candidate b = branch_and_bound(children, child_h, best.score, &child_found);
      if (child_found && b.score > best.score) {
        best = b;
        *found = true;
      }
    }
    return best;
  }

  // Whether every offset of the 2^h x 2^h square from (c.x, c.y) is excluded.
  bool excluded(const Candidate& c, int h) const {
    if (exclude_r2_ < 0.0) return false;
    const int w = (1 << h) - 1;
    const double fx = std::max(std::abs(c.x - exclude_x_), std::abs(c.x + w - exclude_x_));
    const double fy = std::max(std::abs(c.y - exclude_y_), std::abs(c.y + w - exclude_y_));
    return fx * fx + fy * fy <= exclude_r2_;
  }

  enum class Part { all, near, far };
  // The sum of level h's values under angle `angle`'s points (of `part`) moved by (x, y)
  // cells.
  std::int64_t sum(int h, int angle, int x, int y, Part part) const {
    const std::vector<Eigen::Vector2i>& cells = cells_[static_cast<std::size_t>(angle)];
    const Parts& parts = parts_[static_cast<std::size_t>(angle)];
    const Box& b = part == Part::all ? parts.all : part == Part::near ? parts.near : parts.far;
    const std::size_t first = part == Part::far ? parts.near_count : 0;
    const std::size_t last = part == Part::near ? parts.near_count : cells.size();
    if (first == last) return 0;
    const PrecomputationGrids::LevelView& l = levels_[static_cast<std::size_t>(h)];
    const int x0 = x + l.offset, y0 = y + l.offset;
    std::int64_t total = 0;
    if (b.min.x() + x0 >= 0 && b.min.y() + y0 >= 0 && b.max.x() + x0 < l.width &&
        b.max.y() + y0 < l.height && l.width * static_cast<double>(l.height) < 2e9) {
      // Every point falls inside the grid: no test per point, and each point one index (an
      // int32 while the level has fewer than 2^31 cells).
      const std::uint8_t* base = l.cells + static_cast<std::ptrdiff_t>(y0) * l.width + x0;
      const std::int32_t* index = indices(h, angle);
      std::uint32_t s0 = 0, s1 = 0, s2 = 0, s3 = 0;
      std::size_t i = first;
      for (; i + 3 < last; i += 4) {
        s0 += base[index[i]];
        s1 += base[index[i + 1]];
        s2 += base[index[i + 2]];
        s3 += base[index[i + 3]];
      }
      for (; i < last; ++i) s0 += base[index[i]];
      total = static_cast<std::int64_t>(s0) + s1 + s2 + s3;
    } else {
      for (std::size_t i = first; i < last; ++i)
        total += grids_.value(h, cells[i].x() + x, cells[i].y() + y);
    }
    return total;
  }

  // Angle `angle`'s cells as offsets into level h's array, y * width + x: made on first use,
  // as most levels see few of the angles.
  const std::int32_t* indices(int h, int angle) const {
    std::vector<std::int32_t>& index =
        indices_[static_cast<std::size_t>(h) * cells_.size() + static_cast<std::size_t>(angle)];
    if (index.empty()) {
      const std::vector<Eigen::Vector2i>& cells = cells_[static_cast<std::size_t>(angle)];
      const int width = levels_[static_cast<std::size_t>(h)].width;
      index.reserve(cells.size());
      for (const Eigen::Vector2i& c : cells) index.push_back(c.y() * width + c.x());
    }
    return index.data();
  }

  // The smallest translation penalty over the 2^h x 2^h offsets from (x, y).
  double square_penalty(int h, int x, int y) const {
    const int w = 1 << h;
    const auto nearest = [w](int o) { return o > 0 ? o : (o + w - 1 < 0 ? o + w - 1 : 0); };
    const double dx = nearest(x), dy = nearest(y);
    return cell_penalty_ * (dx * dx + dy * dy);
  }

  struct Box {
    Eigen::Vector2i min, max;  // of an angle's cells
  };
  struct Parts {
    std::size_t near_count;  // the near points come first
    Box all, near, far;
  };
  const PrecomputationGrids& grids_;
  std::vector<std::vector<Eigen::Vector2i>> cells_;
  std::vector<Parts> parts_;
  std::vector<PrecomputationGrids::LevelView> levels_;
  mutable std::vector<std::vector<std::int32_t>> indices_;  // by level, then angle
  std::vector<double> angle_penalty_;
  int window_;
  double cell_penalty_, lo_, scale_;
  int exclude_x_ = 0, exclude_y_ = 0;
  double exclude_r2_ = -1.0;
  std::vector<Group> groups_;
  int shift_ = 0;
};

// The grid as ceres::BiCubicInterpolator reads it: the cost 1 - p at each cell centre, the
// largest cost for unknown cells and beyond the edges.
class CostGrid {
 public:
  enum { DATA_DIMENSION = 1 };
  explicit CostGrid(const ProbabilityGrid& grid)
      : grid_(grid), max_cost_(1.0 - grid.options().min_probability) {}
  void GetValue(int row, int col, double* f) const {
    const float p = grid_.probability(col, row);
    *f = p == 0.0f ? max_cost_ : 1.0 - p;
  }

 private:
  const ProbabilityGrid& grid_;
  double max_cost_;
};

struct OccupiedSpaceCost {
  OccupiedSpaceCost(const ceres::BiCubicInterpolator<CostGrid>& interpolator,
                    const PointCloud& points, double weight, double resolution)
      : interpolator_(interpolator), points_(points), weight_(weight), inv_r_(1.0 / resolution) {}

  template <typename T>
  bool operator()(const T* const pose, T* residual) const {
    using std::cos;
    using std::sin;
    const T c = cos(pose[2]), s = sin(pose[2]);
    for (std::size_t i = 0; i < points_.size(); ++i) {
      const T x = c * points_[i].x() - s * points_[i].y() + pose[0];
      const T y = s * points_[i].x() + c * points_[i].y() + pose[1];
      // Cell (i, j) has its value at its centre, (i + 0.5) r.
      interpolator_.Evaluate(y * inv_r_ - 0.5, x * inv_r_ - 0.5, &residual[i]);
      residual[i] *= weight_;
    }
    return true;
  }

  const ceres::BiCubicInterpolator<CostGrid>& interpolator_;
  const PointCloud& points_;
  double weight_, inv_r_;
};

struct PriorCost {
  PriorCost(double x, double y, double theta, const LeastSquaresMatchOptions& o)
      : x_(x),
        y_(y),
        theta_(theta),
        tw_(o.translation_weight),
        rw_(o.rotation_weight),
        dx_(o.weak_direction.x() * o.weak_direction_weight),
        dy_(o.weak_direction.y() * o.weak_direction_weight) {}
  template <typename T>
  bool operator()(const T* const pose, T* residual) const {
    residual[0] = tw_ * (pose[0] - x_);
    residual[1] = tw_ * (pose[1] - y_);
    residual[2] = rw_ * (pose[2] - theta_);
    residual[3] = dx_ * (pose[0] - x_) + dy_ * (pose[1] - y_);
    return true;
  }
  double x_, y_, theta_, tw_, rw_, dx_, dy_;
};

// out (n + half values each way along rows, or along columns) = the larger of in at i - half
// and at i, a value outside in being 0: three runs, each one call of OpenCV's vectorised
// max or copy.
void shifted_max(const cv::Mat& in, int half, bool along_rows, cv::Mat& out) {
  const int n = along_rows ? in.cols : in.rows;
  const auto part = [along_rows](const cv::Mat& m, int from, int to) {
    return along_rows ? m.colRange(from, to) : m.rowRange(from, to);
  };
  if (in.empty()) {  // a grid with no known cell
    out.setTo(0);
    return;
  }
  if (half >= n) {
    // The shifted copy does not overlap the other: in, zeros, in again.
    out.setTo(0);
    in.copyTo(part(out, 0, n));
    in.copyTo(part(out, half, half + n));
    return;
  }
  part(in, 0, half).copyTo(part(out, 0, half));
  cv::Mat both = part(out, half, n);
  cv::max(part(in, 0, n - half), part(in, half, n), both);
  part(in, n - half, n).copyTo(part(out, n, n + half));
}

}  // namespace

PrecomputationGrids::PrecomputationGrids(const ProbabilityGrid& grid, int depth, int margin) {
  rebuild(grid, depth, margin);
}

void PrecomputationGrids::rebuild(const ProbabilityGrid& grid, int depth, int margin) {
  resolution_ = grid.resolution();
  min_probability_ = grid.options().min_probability;
  max_probability_ = grid.options().max_probability;
  margin = std::max(margin, 0);
  // Only the box of known cells: a submap grid has room to grow around it.
  min_cell_ = grid.known_min();
  levels_.resize(static_cast<std::size_t>(std::max(depth, 1)));
  const int width = grid.known_cells() ? grid.known_max().x() - min_cell_.x() + 1 : 0;
  const int height = grid.known_cells() ? grid.known_max().y() - min_cell_.y() + 1 : 0;
  const float lo = static_cast<float>(min_probability_);
  const float scale = 255.0f / static_cast<float>(max_probability_ - min_probability_);
  // Level h holds (width + 2^h - 1) x (height + 2^h - 1) values, stored with `margin` zeros
  // on every side: in the level's own coordinates u, v (the array without its margin),
  // value (u, v) is cells[(v + margin) * stride + u + margin].
  const auto allocate = [margin](Level& l, int w, int h, int extra) {
    l.margin = margin;
    l.offset = extra + margin;
    l.width = w + extra + 2 * margin;
    l.height = h + extra + 2 * margin;
    l.cells.resize(static_cast<std::size_t>(l.width) * static_cast<std::size_t>(l.height));
    // The margin's zeros; the values within are all written below.
    if (margin == 0) return;
    const auto stride = static_cast<std::size_t>(l.width), m = static_cast<std::size_t>(margin);
    std::uint8_t* cells = l.cells.data();
    std::fill_n(cells, m * stride, std::uint8_t{0});
    std::fill_n(cells + (static_cast<std::size_t>(l.height) - m) * stride, m * stride,
                std::uint8_t{0});
    for (std::size_t v = m; v + m < static_cast<std::size_t>(l.height); ++v) {
      std::fill_n(cells + v * stride, m, std::uint8_t{0});
      std::fill_n(cells + (v + 1) * stride - m, m, std::uint8_t{0});
    }
  };
  const auto row_of = [margin](Level& l, int v) {
    return l.cells.data() + static_cast<std::size_t>(v + margin) * l.width + margin;
  };
  Level& base = levels_[0];
  allocate(base, width, height, 0);
  std::vector<float> row(static_cast<std::size_t>(width));
  for (int y = 0; y < height; ++y) {
    grid.copy_row(min_cell_.x(), min_cell_.y() + y, width, row.data());
    std::uint8_t* out = row_of(base, y);
    for (int x = 0; x < width; ++x) {
      const float p = row[static_cast<std::size_t>(x)];
      out[x] = p == 0.0f
                   ? 0
                   : static_cast<std::uint8_t>(std::clamp((p - lo) * scale + 0.5f, 0.0f, 255.0f));
    }
  }
  // Level h from level h - 1 (half = 2^(h-1)): in level coordinates,
  // P_h(x, y) = max of P_(h-1) at (x - half | x, y - half | y), 0 outside; first along rows,
  // then along columns, each by shifted_max.
  cv::Mat rows;
  for (int h = 1; h < depth; ++h) {
    const Level& prev = levels_[static_cast<std::size_t>(h - 1)];
    const int w = 1 << h, half = w / 2;
    const int prev_width = width + half - 1, prev_height = height + half - 1;
    const int lw = width + w - 1, lh = height + w - 1;
    Level& l = levels_[static_cast<std::size_t>(h)];
    allocate(l, width, height, w - 1);
    const cv::Mat in(prev_height, prev_width, CV_8U,
                     const_cast<std::uint8_t*>(prev.cells.data()) +
                         static_cast<std::size_t>(margin) * prev.width + margin,
                     static_cast<std::size_t>(prev.width));
    rows.create(prev_height, lw, CV_8U);
    shifted_max(in, half, /*along_rows=*/true, rows);
    cv::Mat out(lh, lw, CV_8U, l.cells.data() + static_cast<std::size_t>(margin) * l.width + margin,
                static_cast<std::size_t>(l.width));
    shifted_max(rows, half, /*along_rows=*/false, out);
  }
}

int search_margin(double linear_window, double resolution, int depth) {
  const double window = std::clamp(linear_window, 0.0, 1.0);
  return 2 * static_cast<int>(std::ceil(window / resolution)) + (1 << std::max(depth - 1, 0));
}

std::size_t PrecomputationGrids::bytes() const {
  std::size_t n = 0;
  for (const Level& l : levels_) n += l.cells.size();
  return n;
}

std::optional<CorrelativeMatch> match_correlative(const PrecomputationGrids& grids,
                                                  const PointCloud& points, const Rigid2& initial,
                                                  const CorrelativeSearchOptions& options) {
  if (points.empty()) return std::nullopt;
  const double r = grids.resolution();
  double far = r;
  for (const Eigen::Vector2d& p : points) far = std::max(far, p.norm());
  far = std::min(far, std::max(r, options.angular_step_range));
  const double step = std::min(options.max_angular_step,
                               std::acos(std::clamp(1.0 - r * r / (2.0 * far * far), -1.0, 1.0)));
  // The window's centre scores `centre`, and no pose more than max_probability: a pose whose
  // motion penalty is more than their difference (and the uniqueness test's margin) scores
  // below the centre and below the uniqueness test's threshold, so the window ends where the
  // penalty reaches that. An exact bound, and narrow where odometry is good.
  double linear_window = options.linear_window, angular_window = options.angular_window;
  if (options.motion_penalty > 0.0) {
    std::int64_t sum = 0;
    for (const Eigen::Vector2d& p : points) {
      const Eigen::Vector2d w = initial * p;
      sum += grids.value(0, static_cast<int>(std::floor(w.x() / r)) - grids.min_cell().x(),
                         static_cast<int>(std::floor(w.y() / r)) - grids.min_cell().y());
    }
    const double lo = grids.min_probability(), hi = grids.max_probability();
    const double centre =
        lo + (hi - lo) / (255.0 * static_cast<double>(points.size())) * static_cast<double>(sum);
    const double spread =
        hi - centre + 1e-9 +
        (options.ambiguity_radius > 0.0 ? std::max(options.ambiguity_margin, 0.0) : 0.0);
    const double reach = std::sqrt(spread / options.motion_penalty);
    linear_window = std::min(linear_window, reach * options.translation_sigma);
    angular_window = std::min(angular_window, reach * options.rotation_sigma);
  }
  const int n_angles = static_cast<int>(std::ceil(angular_window / step));
  const int window = static_cast<int>(std::ceil(linear_window / r));
  // The points the angular step was set by first (the near ones: see the groups below).
  PointCloud ordered;
  ordered.reserve(points.size());
  for (const Eigen::Vector2d& p : points)
    if (p.norm() <= far) ordered.push_back(p);
  const std::size_t near = ordered.size();
  for (const Eigen::Vector2d& p : points)
    if (!(p.norm() <= far)) ordered.push_back(p);
  std::vector<std::vector<Eigen::Vector2i>> cells;
  std::vector<double> angles;
  for (int k = -n_angles; k <= n_angles; ++k) {
    const double theta = initial.theta() + k * step;
    angles.push_back(theta);
    const Rigid2 pose(initial.translation(), theta);
    std::vector<Eigen::Vector2i> c;
    c.reserve(ordered.size());
    for (const Eigen::Vector2d& p : ordered) {
      const Eigen::Vector2d w = pose * p;
      c.emplace_back(floor_to_int(w.x() / r) - grids.min_cell().x(),
                     floor_to_int(w.y() / r) - grids.min_cell().y());
    }
    cells.push_back(std::move(c));
  }
  std::vector<double> angle_penalty;
  for (int k = -n_angles; k <= n_angles; ++k) {
    const double a = k * step / options.rotation_sigma;
    angle_penalty.push_back(options.motion_penalty * a * a);
  }
  const double cell = r / options.translation_sigma;
  const int top = grids.depth() - 1;
  // Angles in groups (Search::group_score): a near point (at most `far` away) moves at most
  // far * k * step from the group's centre angle k steps away, so less than 2^(top-2) cells
  // while k <= half_group; the top level then bounds a group of 2 half_group + 1 angles over a
  // square of 2^(top-1) cells, one sum of the near points for what would be as many.
  const int shift = top >= 2 ? 1 << (top - 2) : 0;
  int half_group = 0;
  while (shift > 0 && half_group < 2 * n_angles &&
         far * (half_group + 1) * step / r <= shift - 0.01)
    ++half_group;
  std::vector<Search::Group> groups;
  if (half_group > 0)
    for (int first = 0; first < static_cast<int>(angles.size()); first += 2 * half_group + 1) {
      const int count = std::min(2 * half_group + 1, static_cast<int>(angles.size()) - first);
      double penalty = std::numeric_limits<double>::infinity();
      for (int a = first; a < first + count; ++a)
        penalty = std::min(penalty, angle_penalty[static_cast<std::size_t>(a)]);
      groups.push_back({first, count, first + count / 2, penalty});
    }
  Search search(grids, std::move(cells), near, std::move(angle_penalty), window,
                options.motion_penalty * cell * cell, groups.empty() ? 0 : shift);
  const double lowest_threshold =
      options.min_score - 1e-9 -
      (options.ambiguity_radius > 0.0 ? std::max(options.ambiguity_margin, 0.0) : 0.0);
  // A bound at or below every threshold searched for (the match's, the uniqueness test's) is
  // never looked into.
  std::vector<Candidate> candidates;
  const bool grouped = !groups.empty();
  const int w = grouped ? 1 << (top - 1) : 1 << top;
  const int roots = grouped ? static_cast<int>(groups.size()) : static_cast<int>(angles.size());
  if (grouped) search.set_groups(std::move(groups), shift);
  for (int a = 0; a < roots; ++a)
    for (int x = -window; x <= window; x += w)
      for (int y = -window; y <= window; y += w) {
        Candidate c{a, x, y, 0.0};
        c.score = grouped ? search.group_score(c) : search.score(top, c);
        if (c.score > lowest_threshold) candidates.push_back(c);
      }
  std::sort(candidates.begin(), candidates.end(), by_score);
  const auto run = [&](double min_score, bool* found) {
    return grouped ? search.search_groups(candidates, min_score, found)
                   : search.branch_and_bound(candidates, top, min_score, found);
  };
  bool found = false;
  const Candidate best = run(options.min_score - 1e-9, &found);
  if (!found) return std::nullopt;
  CorrelativeMatch m;
  m.pose = Rigid2(initial.translation() + Eigen::Vector2d(best.x, best.y) * r,
                  angles[static_cast<std::size_t>(best.angle)]);
  m.score = best.score;
  if (options.ambiguity_radius > 0.0) {
    // The best pose away from the match: a second one nearly as good (a corridor shifted along
    // itself, a row of like doors) makes the match ambiguous.
    search.exclude(best.x, best.y, options.ambiguity_radius / r);
    bool second_found = false;
    const Candidate second = run(best.score - options.ambiguity_margin - 1e-9, &second_found);
    if (second_found) {
      m.ambiguous = true;
      m.second_score = second.score;
    }
  }
  return m;
}

Rigid2 refine_match(const ProbabilityGrid& grid, const PointCloud& points, const Rigid2& initial,
                    const Rigid2& target, const LeastSquaresMatchOptions& options) {
  if (points.empty()) return initial;
  double pose[3] = {initial.x(), initial.y(), initial.theta()};
  const CostGrid cost_grid(grid);
  const ceres::BiCubicInterpolator<CostGrid> interpolator(cost_grid);
  ceres::Problem::Options problem_options;
  problem_options.enable_fast_removal = false;
  ceres::Problem problem(problem_options);
  const double weight =
      options.occupied_space_weight / std::sqrt(static_cast<double>(points.size()));
  problem.AddResidualBlock(
      new ceres::AutoDiffCostFunction<OccupiedSpaceCost, ceres::DYNAMIC, 3>(
          new OccupiedSpaceCost(interpolator, points, weight, grid.resolution()),
          static_cast<int>(points.size())),
      nullptr, pose);
  // The prior's angle is unwrapped next to the start so that the residual stays small.
  const double target_theta = initial.theta() + normalize_angle(target.theta() - initial.theta());
  problem.AddResidualBlock(new ceres::AutoDiffCostFunction<PriorCost, 4, 3>(
                               new PriorCost(target.x(), target.y(), target_theta, options)),
                           nullptr, pose);
  ceres::Solver::Options solver;
  solver.linear_solver_type = ceres::DENSE_QR;
  solver.max_num_iterations = options.max_iterations;
  solver.num_threads = 1;
  solver.logging_type = ceres::SILENT;
  solver.minimizer_progress_to_stdout = false;
  ceres::Solver::Summary summary;
  ceres::Solve(solver, &problem, &summary);
  return Rigid2(pose[0], pose[1], pose[2]);
}

double match_score(const ProbabilityGrid& grid, const PointCloud& points, const Rigid2& pose) {
  if (points.empty()) return 0.0;
  double sum = 0.0;
  for (const Eigen::Vector2d& p : points) {
    const Eigen::Vector2i c = grid.cell_of(pose * p);
    const float v = grid.probability(c.x(), c.y());
    sum += v == 0.0f ? grid.options().min_probability : v;
  }
  return sum / static_cast<double>(points.size());
}

double match_spread(const ProbabilityGrid& grid, const PointCloud& points, const Rigid2& pose,
                    const Eigen::Vector2d& direction, double margin, double limit) {
  const double threshold = match_score(grid, points, pose) - margin;
  const double cell = grid.resolution();
  for (double d = cell; d < limit; d = std::max(d + cell, 1.5 * d)) {
    const auto falls = [&](double side) {
      const Rigid2 shifted(pose.x() + side * d * direction.x(), pose.y() + side * d * direction.y(),
                           pose.theta());
      return match_score(grid, points, shifted) <= threshold;
    };
    if (falls(-1.0) && falls(1.0)) return d;
  }
  return limit;
}

}  // namespace storey::slam
