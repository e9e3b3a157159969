// Matching a scan against a submap grid: a branch-and-bound correlative search over a window of
// poses on precomputed max-pooled grids (Hess et al. 2016, V), refined by least squares on the
// bicubic interpolation of the grid with Ceres (IV.C).
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <optional>
#include <vector>

#include "storey/slam/probability_grid.hpp"
#include "storey/slam/rigid2.hpp"

namespace storey::slam {

// A scan's returns in the robot frame (m).
using PointCloud = std::vector<Eigen::Vector2d>;

// Grid maxima over squares of 1, 2, 4 ... 2^(depth-1) cells: the bounds that let the search
// discard a whole square of translations at once. Values are probabilities scaled to 0..255.
// Each level is stored with `margin` cells of 0 around it: a search of +- w cells on grids of
// depth d reads every candidate's points without a bounds test where the margin is at least
// 2 w + 2^(d-1) (the points that fall outside at every offset are left out of its sums).
class PrecomputationGrids {
 public:
  PrecomputationGrids(const ProbabilityGrid& grid, int depth, int margin = 0);
  // The same for a grid that changed, reusing the memory.
  void rebuild(const ProbabilityGrid& grid, int depth, int margin = 0);
  int depth() const { return static_cast<int>(levels_.size()); }
  double resolution() const { return resolution_; }
  const Eigen::Vector2i& min_cell() const { return min_cell_; }
  double min_probability() const { return min_probability_; }
  double max_probability() const { return max_probability_; }
  // Level h at grid cell (x, y) counted from min_cell: the largest value over the 2^h x 2^h
  // cells starting there; 0 outside.
  std::uint8_t value(int h, int x, int y) const {
    const Level& l = levels_[static_cast<std::size_t>(h)];
    x += l.offset;
    y += l.offset;
    if (x < 0 || y < 0 || x >= l.width || y >= l.height) return 0;
    return l.cells[static_cast<std::size_t>(y) * static_cast<std::size_t>(l.width) +
                   static_cast<std::size_t>(x)];
  }
  // Level h as an array, for the search's inner loop: cell (x, y) counted from min_cell is
  // cells[(y + offset) * width + x + offset] while 0 <= x + offset < width (and y likewise);
  // the outer `margin` cells of every side are 0.
  struct LevelView {
    const std::uint8_t* cells;
    int offset, width, height, margin;
  };
  LevelView level(int h) const {
    const Level& l = levels_[static_cast<std::size_t>(h)];
    return {l.cells.data(), l.offset, l.width, l.height, l.margin};
  }
  std::size_t bytes() const;

 private:
  struct Level {
    int offset = 0, width = 0, height = 0, margin = 0;
    std::vector<std::uint8_t> cells;
  };
  double resolution_ = 0.05, min_probability_ = 0.1, max_probability_ = 0.9;
  Eigen::Vector2i min_cell_ = Eigen::Vector2i::Zero();
  std::vector<Level> levels_;
};

// The margin for grids of `depth` levels at `resolution` that a search of +- linear_window
// reads without a bounds test, for windows up to 1 m (a wider one pays the test at its edges,
// rather than every grid its memory).
int search_margin(double linear_window, double resolution, int depth);

struct CorrelativeSearchOptions {
  double linear_window = 0.3;       // m; the search covers +- this in x and y
  double angular_window = 0.35;     // rad; and +- this in heading
  double min_score = 0.0;           // mean probability under the points; less is no match
  double max_angular_step = 0.02;   // rad; the step is also kept below one cell at the far point
  double angular_step_range = 1e9;  // m; the far point counts as no further than this
  // The motion prior: a pose d metres and a radians from the window's centre scores
  // motion_penalty * ((d / translation_sigma)^2 + (a / rotation_sigma)^2) less (0: none).
  double motion_penalty = 0.0;
  double translation_sigma = 1.0;  // m
  double rotation_sigma = 1.0;     // rad
  // The uniqueness test (0: none): a match is ambiguous when a pose further than
  // ambiguity_radius from it, at any heading, scores within ambiguity_margin of it.
  double ambiguity_radius = 0.0;  // m
  double ambiguity_margin = 0.0;  // score
};

struct CorrelativeMatch {
  Rigid2 pose;             // the scan's pose in the grid's frame
  double score = 0.0;      // mean probability under the points, 0.1 .. 0.9, less the motion penalty
  bool ambiguous = false;  // the uniqueness test failed: another pose scores about as well
  double second_score = 0.0;  // that pose's score, when ambiguous
};

// The best pose within the window around `initial` whose score is at least min_score.
std::optional<CorrelativeMatch> match_correlative(const PrecomputationGrids& grids,
                                                  const PointCloud& points, const Rigid2& initial,
                                                  const CorrelativeSearchOptions& options);

struct LeastSquaresMatchOptions {
  double occupied_space_weight = 1.0;  // on (1 - probability) under each point (Cartographer: 1)
  double translation_weight = 10.0;    // on the distance from the start (Cartographer: 10)
  double rotation_weight = 40.0;       // on the heading change (Cartographer: 40)
  int max_iterations = 20;
  // And on the distance from the target along one direction only (a corridor's).
  Eigen::Vector2d weak_direction = Eigen::Vector2d::Zero();
  double weak_direction_weight = 0.0;
};

// Refines `initial` by least squares; `target` is where the translation and rotation weights
// pull (the prediction, or the correlative match). Returns the refined pose.
Rigid2 refine_match(const ProbabilityGrid& grid, const PointCloud& points, const Rigid2& initial,
                    const Rigid2& target, const LeastSquaresMatchOptions& options);

// The mean probability under the points at `pose` (nearest cell).
double match_score(const ProbabilityGrid& grid, const PointCloud& points, const Rigid2& pose);

// How far a match slides along `direction` (a unit vector in the grid's frame): the smallest
// shift, in steps of one cell and then growing by half, at which match_score falls by at least
// `margin` below its score at `pose` on both sides; `limit` (m) when none below it does. A scan
// of a corridor's two walls slides along it to `limit`, and across it by a cell.
double match_spread(const ProbabilityGrid& grid, const PointCloud& points, const Rigid2& pose,
                    const Eigen::Vector2d& direction, double margin, double limit);

}  // namespace storey::slam
