#include "storey/slam/probability_grid.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace storey::slam {
namespace {

float odds(double p) {
  return static_cast<float>(p / (1.0 - p));
}

}  // namespace

ProbabilityGrid::ProbabilityGrid(const ProbabilityGridOptions& options)
    : options_(options),
      hit_odds_(odds(options.hit_probability)),
      miss_odds_(odds(options.miss_probability)),
      min_(static_cast<float>(options.min_probability)),
      step_(static_cast<float>((options.max_probability - options.min_probability) / 65534.0)) {}

std::uint16_t ProbabilityGrid::encode(float p) const {
  if (p == 0.0f) return 0;
  const float v = std::round((p - min_) / step_);
  return static_cast<std::uint16_t>(1.0f + std::clamp(v, 0.0f, 65534.0f));
}

void ProbabilityGrid::copy_row(int i, int j, int count, float* out) const {
  const std::size_t at =
      static_cast<std::size_t>(j - min_cell_.y()) * static_cast<std::size_t>(size_.x()) +
      static_cast<std::size_t>(i - min_cell_.x());
  if (finished_.empty()) {
    std::copy_n(cells_.begin() + static_cast<std::ptrdiff_t>(at), count, out);
  } else {
    for (int k = 0; k < count; ++k) out[k] = decode(finished_[at + static_cast<std::size_t>(k)]);
  }
}

Eigen::Vector2i ProbabilityGrid::cell_of(const Eigen::Vector2d& p) const {
  // Clamped so that a point far off (or NaN) is a cell far off, not an overflow (here or in
  // cast(), which sums two such differences).
  const auto to_cell = [&](double v) {
    const double c = std::floor(v / options_.resolution);
    return static_cast<int>(std::isnan(c) ? 0.0 : std::clamp(c, -5e8, 5e8));
  };
  return {to_cell(p.x()), to_cell(p.y())};
}

void ProbabilityGrid::grow_to_include(const Eigen::Vector2i& lo, const Eigen::Vector2i& hi) {
  if (!empty() && (lo.array() >= min_cell_.array()).all() &&
      (hi.array() < (min_cell_ + size_).array()).all())
    return;
  // Grow with a margin so that a robot moving on does not copy the grid at every scan.
  constexpr int kMargin = 16;
  Eigen::Vector2i new_min = lo.array() - kMargin, new_max = hi.array() + kMargin;
  if (!empty()) {
    new_min = new_min.cwiseMin(min_cell_);
    new_max = new_max.cwiseMax(min_cell_ + size_ - Eigen::Vector2i::Ones());
  }
  const Eigen::Vector2i new_size = new_max - new_min + Eigen::Vector2i::Ones();
  std::vector<float> cells(
      static_cast<std::size_t>(new_size.x()) * static_cast<std::size_t>(new_size.y()), 0.0f);
  std::vector<std::uint16_t> stamp(cells.size(), 0);
  for (int y = 0; y < size_.y(); ++y) {
    const std::size_t from = static_cast<std::size_t>(y) * static_cast<std::size_t>(size_.x());
    const std::size_t to = static_cast<std::size_t>(y + min_cell_.y() - new_min.y()) *
                               static_cast<std::size_t>(new_size.x()) +
                           static_cast<std::size_t>(min_cell_.x() - new_min.x());
    std::copy_n(cells_.begin() + static_cast<std::ptrdiff_t>(from), size_.x(),
                cells.begin() + static_cast<std::ptrdiff_t>(to));
    std::copy_n(stamp_.begin() + static_cast<std::ptrdiff_t>(from), size_.x(),
                stamp.begin() + static_cast<std::ptrdiff_t>(to));
  }
  cells_ = std::move(cells);
  stamp_ = std::move(stamp);
  min_cell_ = new_min;
  size_ = new_size;
}

void ProbabilityGrid::finish() {
  if (!finished_.empty()) return;  // finished already
  stamp_.clear();
  stamp_.shrink_to_fit();
  if (known_ == 0) return;
  const Eigen::Vector2i size = known_max_ - known_min_ + Eigen::Vector2i::Ones();
  std::vector<float> cells(static_cast<std::size_t>(size.x()) * static_cast<std::size_t>(size.y()));
  for (int y = 0; y < size.y(); ++y) {
    const std::size_t from = static_cast<std::size_t>(y + known_min_.y() - min_cell_.y()) *
                                 static_cast<std::size_t>(size_.x()) +
                             static_cast<std::size_t>(known_min_.x() - min_cell_.x());
    std::copy_n(cells_.begin() + static_cast<std::ptrdiff_t>(from), size.x(),
                cells.begin() + static_cast<std::ptrdiff_t>(y) * size.x());
  }
  finished_.resize(cells.size());
  for (std::size_t i = 0; i < cells.size(); ++i) finished_[i] = encode(cells[i]);
  cells_.clear();
  cells_.shrink_to_fit();
  min_cell_ = known_min_;
  size_ = size;
}

void ProbabilityGrid::update(const Eigen::Vector2i& cell, float odds_factor, float first_value) {
  const int x = cell.x() - min_cell_.x(), y = cell.y() - min_cell_.y();
  const std::size_t at = static_cast<std::size_t>(y) * static_cast<std::size_t>(size_.x()) +
                         static_cast<std::size_t>(x);
  if (stamp_[at] == scan_) return;
  stamp_[at] = scan_;
  float& p = cells_[at];
  if (p == 0.0f) {
    // Clamped as every later update is: hit_probability may be set above max_probability.
    p = std::clamp(first_value, static_cast<float>(options_.min_probability),
                   static_cast<float>(options_.max_probability));
    if (known_++ == 0) known_min_ = known_max_ = cell;
    known_min_ = known_min_.cwiseMin(cell);
    known_max_ = known_max_.cwiseMax(cell);
    return;
  }
  const float o = p / (1.0f - p) * odds_factor;
  p = std::clamp(o / (1.0f + o), static_cast<float>(options_.min_probability),
                 static_cast<float>(options_.max_probability));
}

// The cells a ray crosses before its end cell (Amanatides and Woo's traversal), each a miss.
void ProbabilityGrid::cast(const Eigen::Vector2d& from, const Eigen::Vector2d& to) {
  const double r = options_.resolution;
  Eigen::Vector2i cell = cell_of(from);
  const Eigen::Vector2i end = cell_of(to);
  const Eigen::Vector2d d = to - from;
  int step[2];
  double t_max[2], t_delta[2];
  for (int a = 0; a < 2; ++a) {
    step[a] = d[a] > 0 ? 1 : (d[a] < 0 ? -1 : 0);
    if (step[a] == 0) {
      t_max[a] = t_delta[a] = std::numeric_limits<double>::infinity();
      continue;
    }
    const double boundary = (cell[a] + (step[a] > 0 ? 1 : 0)) * r;
    t_max[a] = (boundary - from[a]) / d[a];
    t_delta[a] = r / std::abs(d[a]);
  }
  const float miss = static_cast<float>(options_.miss_probability);
  const int limit = std::abs(end.x() - cell.x()) + std::abs(end.y() - cell.y());
  for (int n = 0; n < limit && cell != end; ++n) {
    update(cell, miss_odds_, miss);
    const int a = t_max[0] < t_max[1] ? 0 : 1;
    cell[a] += step[a];
    t_max[a] += t_delta[a];
  }
}

bool ProbabilityGrid::insert(const Eigen::Vector2d& origin,
                             const std::vector<Eigen::Vector2d>& hits,
                             const std::vector<Eigen::Vector2d>& misses) {
  Eigen::Vector2i lo = cell_of(origin), hi = lo;
  for (const auto* set : {&hits, &misses})
    for (const Eigen::Vector2d& p : *set) {
      const Eigen::Vector2i c = cell_of(p);
      lo = lo.cwiseMin(c);
      hi = hi.cwiseMax(c);
    }
  if (options_.max_cells > 0.0) {
    // The grid's size after growing, margin included, before any of it is allocated.
    Eigen::Vector2d low = lo.cast<double>().array() - 16.0, high = hi.cast<double>().array() + 16.0;
    if (!empty()) {
      low = low.cwiseMin(min_cell_.cast<double>());
      high = high.cwiseMax((min_cell_ + size_).cast<double>());
    }
    if ((high.x() - low.x() + 1.0) * (high.y() - low.y() + 1.0) > options_.max_cells) return false;
  }
  if (!finished_.empty()) {  // after finish(): back to floats
    cells_.resize(finished_.size());
    for (std::size_t i = 0; i < finished_.size(); ++i) cells_[i] = decode(finished_[i]);
    finished_.clear();
    finished_.shrink_to_fit();
  }
  // After finish() the stamps are gone: new ones before growing, which copies them.
  if (stamp_.size() != cells_.size()) stamp_.assign(cells_.size(), 0);
  grow_to_include(lo, hi);
  if (scan_ == std::numeric_limits<std::uint16_t>::max()) {
    std::fill(stamp_.begin(), stamp_.end(), std::uint16_t{0});
    scan_ = 0;
  }
  ++scan_;
  const float hit = static_cast<float>(options_.hit_probability);
  for (const Eigen::Vector2d& p : hits) update(cell_of(p), hit_odds_, hit);
  for (const Eigen::Vector2d& p : hits) cast(origin, p);
  const float miss = static_cast<float>(options_.miss_probability);
  for (const Eigen::Vector2d& p : misses) {
    cast(origin, p);
    update(cell_of(p), miss_odds_, miss);
  }
  return true;
}

}  // namespace storey::slam
