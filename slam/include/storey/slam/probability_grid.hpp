// A submap's grid: the probability that each cell is occupied, updated by laser rays with the
// odds of a hit or a miss (Hess et al. 2016, "Real-time loop closure in 2D LIDAR SLAM", IV).
// The grid grows as scans reach further.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <vector>

namespace storey::slam {

struct ProbabilityGridOptions {
  double resolution = 0.05;      // m per cell
  double hit_probability = 0.7;  // a cell at a laser return (Cartographer: 0.55, for 10x the scans)
  double miss_probability = 0.4;  // a cell a ray passes through (Cartographer: 0.49)
  double min_probability = 0.1;   // probabilities are kept within [min, max]
  double max_probability = 0.9;
  double max_cells = 0.0;  // insert() grows the grid to at most this many cells (0: no limit)
};

class ProbabilityGrid {
 public:
  explicit ProbabilityGrid(const ProbabilityGridOptions& options);

  double resolution() const { return options_.resolution; }
  const ProbabilityGridOptions& options() const { return options_; }
  // Cells are numbered over the whole plane: cell (i, j) covers [i r, (i + 1) r) x [j r, ...).
  Eigen::Vector2i cell_of(const Eigen::Vector2d& p) const;
  // The cells the grid holds: [min_cell, min_cell + size).
  const Eigen::Vector2i& min_cell() const { return min_cell_; }
  const Eigen::Vector2i& size() const { return size_; }
  bool empty() const { return size_.x() == 0; }
  std::size_t known_cells() const { return known_; }
  // `count` cells of row j from column i (within the grid) into `out`: probability() of each.
  void copy_row(int i, int j, int count, float* out) const;
  // The smallest box of cells holding every known cell: [known_min, known_max]; empty when
  // known_cells() is 0.
  const Eigen::Vector2i& known_min() const { return known_min_; }
  const Eigen::Vector2i& known_max() const { return known_max_; }

  // 0 for a cell never observed (or outside), else within [min_probability, max_probability].
  float probability(int i, int j) const {
    const int x = i - min_cell_.x(), y = j - min_cell_.y();
    if (x < 0 || y < 0 || x >= size_.x() || y >= size_.y()) return 0.0f;
    const std::size_t at = static_cast<std::size_t>(y) * static_cast<std::size_t>(size_.x()) +
                           static_cast<std::size_t>(x);
    return finished_.empty() ? cells_[at] : decode(finished_[at]);
  }

  // No more scans will come: the grid shrinks to its known cells, drops what insertion needs
  // and keeps its probabilities in 16 bits (steps of 1.2e-5 over [min, max]), half the memory
  // of a finished submap. A scan inserted after that expands them again.
  void finish();

  // One scan from the laser at `origin`: `hits` are returns, `misses` the ends of rays that came
  // back with nothing (cleared but not marked). Each cell changes at most once per scan, a hit
  // winning over a miss. False, and nothing inserted, where the grid would grow beyond
  // options.max_cells.
  bool insert(const Eigen::Vector2d& origin, const std::vector<Eigen::Vector2d>& hits,
              const std::vector<Eigen::Vector2d>& misses);

 private:
  void grow_to_include(const Eigen::Vector2i& lo, const Eigen::Vector2i& hi);
  void update(const Eigen::Vector2i& cell, float odds_factor, float first_value);
  void cast(const Eigen::Vector2d& from, const Eigen::Vector2d& to);
  float decode(std::uint16_t v) const {
    return v == 0 ? 0.0f : min_ + static_cast<float>(v - 1) * step_;
  }
  std::uint16_t encode(float p) const;

  ProbabilityGridOptions options_;
  Eigen::Vector2i min_cell_ = Eigen::Vector2i::Zero();
  Eigen::Vector2i size_ = Eigen::Vector2i::Zero();
  std::vector<float> cells_;             // row by row from min_cell; 0 unknown
  std::vector<std::uint16_t> finished_;  // the same after finish(), 0 unknown, 1..65535
  std::vector<std::uint16_t> stamp_;     // the scan that last changed a cell (1.., 0 none)
  std::uint16_t scan_ = 0;               // when it would wrap, the stamps start again from 0
  std::size_t known_ = 0;
  Eigen::Vector2i known_min_ = Eigen::Vector2i::Zero(), known_max_ = Eigen::Vector2i::Zero();
  float hit_odds_, miss_odds_;
  float min_, step_;  // of the 16-bit values
};

}  // namespace storey::slam
