// The grid SLAM back end (Slam2d): local SLAM into submaps, loop closure by branch and bound, and
// the pose graph, after Cartographer (Hess et al. 2016).
#include "storey/slam/slam_2d.hpp"

#include <ceres/ceres.h>
#include <fmt/format.h>

#include <Eigen/Eigenvalues>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <deque>
#include <limits>
#include <list>
#include <map>
#include <optional>
#include <unordered_map>

#include "storey/core/angles.hpp"

namespace storey::slam {
namespace {

// Adds the seconds of its life to a total.
class Stopwatch {
 public:
  explicit Stopwatch(double* total) : total_(total), start_(std::chrono::steady_clock::now()) {}
  ~Stopwatch() {
    *total_ += std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
  }
  Stopwatch(const Stopwatch&) = delete;
  Stopwatch& operator=(const Stopwatch&) = delete;

 private:
  double* total_;
  std::chrono::steady_clock::time_point start_;
};

struct Submap {
  Rigid2 local;   // the submap's frame in local SLAM's frame (a translation only)
  Rigid2 global;  // and in the map frame, optimised
  ProbabilityGrid grid;
  int inserted = 0;
  bool finished = false;
  Eigen::Vector2d centre_sum = Eigen::Vector2d::Zero();  // of its scans' local positions
  std::vector<std::size_t> nodes;

  explicit Submap(const ProbabilityGridOptions& o) : grid(o) {}
  Eigen::Vector2d local_centre() const {
    return nodes.empty() ? local.translation() : Eigen::Vector2d(centre_sum / nodes.size());
  }
  // The same in the map frame, as the graph has it now.
  Eigen::Vector2d global_centre() const { return global * (local.inverse() * local_centre()); }
};

struct Node {
  Rigid2 local, global;
  PointCloud points;  // matching points, robot frame
  std::vector<std::size_t> submaps;
  std::size_t matched_submap = 0;
  bool empty = false;
  double conditioning = 1.0;                           // scan_conditioning of its returns
  Eigen::Vector2d weakest = Eigen::Vector2d::UnitX();  // the direction it fixes least
  // How far (m) its pose may be off the map already built: odometry's drift since the last
  // loop closure, or the uncertainty of a level entered again (a level's first scan starts its
  // map, and is off nothing).
  double drift = 0.0;
  double heading_drift = 0.0;  // rad, the same for its heading
  // Placed by set_next_pose: held in the graph at entry_pose (the map frame) by these sigmas,
  // instead of by its motion from the scan before.
  double entry_translation_sigma = 0.0, entry_rotation_sigma = 0.0;
  Rigid2 entry_pose;
  int loop_closures = 0;    // found for it (LoopClosureOptions::max_closures_per_scan)
  int failed_searches = 0;  // branch-and-bound searches of it that found no loop closure
};

// A translation's sigmas along a direction and across it (m; the direction a unit vector).
struct TranslationSigmas {
  Eigen::Vector2d along = Eigen::Vector2d::UnitX();
  double along_sigma = 1.0, across_sigma = 1.0;
  static TranslationSigmas isotropic(double sigma) {
    return {Eigen::Vector2d::UnitX(), sigma, sigma};
  }
  Eigen::Vector2d across() const { return {-along.y(), along.x()}; }
  // Rows: an error's part along the direction and across it, each over its sigma.
  Eigen::Matrix2d weight() const {
    Eigen::Matrix2d w;
    w.row(0) = along.transpose() / along_sigma;
    w.row(1) = across().transpose() / across_sigma;
    return w;
  }
};

struct Constraint {
  std::size_t submap, node;
  Rigid2 relative;  // the node's pose in the submap's frame
  bool loop;
  bool rejected = false;  // a loop closure the rest of the graph disagrees with
  // In the submap's frame: a loop closure's from its match (PoseGraphOptions::
  // loop_spread_limit), a scan's in its submap submap_translation_sigma.
  TranslationSigmas translation;
};

// The residual of a relative pose between a submap and a node, in sigmas.
struct RelativePoseCost {
  RelativePoseCost(const Rigid2& relative, double translation_sigma, double rotation_sigma)
      : RelativePoseCost(relative, TranslationSigmas::isotropic(translation_sigma),
                         rotation_sigma) {}
  RelativePoseCost(const Rigid2& relative, const TranslationSigmas& translation,
                   double rotation_sigma)
      : x_(relative.x()),
        y_(relative.y()),
        theta_(relative.theta()),
        ir_(1.0 / rotation_sigma),
        w_(translation.weight()) {}
  template <typename T>
  bool operator()(const T* const a, const T* const b, T* residual) const {
    using std::cos;
    using std::sin;
    const T c = cos(a[2]), s = sin(a[2]);
    const T dx = b[0] - a[0], dy = b[1] - a[1];
    const T ex = c * dx + s * dy - x_, ey = -s * dx + c * dy - y_;
    residual[0] = w_(0, 0) * ex + w_(0, 1) * ey;
    residual[1] = w_(1, 0) * ex + w_(1, 1) * ey;
    T d = b[2] - a[2] - theta_;
    // Wrap into (-pi, pi]; the angle is well inside at a solution.
    while (d > T(kPi)) d -= T(2.0 * kPi);
    while (d < T(-kPi)) d += T(2.0 * kPi);
    residual[2] = ir_ * d;
    return true;
  }
  double x_, y_, theta_, ir_;
  Eigen::Matrix2d w_;
};

// The residual of a pose from a fixed one in the map frame, in sigmas: the relative pose from
// the map's origin.
struct PosePriorCost {
  PosePriorCost(const Rigid2& pose, double translation_sigma, double rotation_sigma)
      : relative_(pose, translation_sigma, rotation_sigma) {}
  template <typename T>
  bool operator()(const T* const p, T* residual) const {
    const T origin[3] = {T(0), T(0), T(0)};
    return relative_(origin, p, residual);
  }
  RelativePoseCost relative_;
};

// How well a scan fixes a pose in the plane: the smaller over the larger eigenvalue of the sum
// of n n^T over its points' normals (from their neighbours in the scan). Near 0 the scan sees
// one straight wall, along which any shift matches as well (a corridor without ends, a facade).
// `weakest` (if given) is told the direction, in the robot frame, that the scan fixes least.
double scan_conditioning(const PointCloud& hits, Eigen::Vector2d* weakest = nullptr) {
  Eigen::Matrix2d sum = Eigen::Matrix2d::Zero();
  for (std::size_t i = 1; i + 1 < hits.size(); ++i) {
    const Eigen::Vector2d d = hits[i + 1] - hits[i - 1];
    if (d.norm() < 1e-6 || d.norm() > 0.5) continue;  // a gap is no surface
    const Eigen::Vector2d n(-d.y() / d.norm(), d.x() / d.norm());
    sum += n * n.transpose();
  }
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> eig(sum);
  if (weakest) *weakest = eig.eigenvectors().col(0);
  const double hi = eig.eigenvalues()(1);
  return hi > 0.0 ? eig.eigenvalues()(0) / hi : 0.0;
}

bool finite(const Rigid2& r) {
  return std::isfinite(r.x()) && std::isfinite(r.y()) && std::isfinite(r.theta());
}

bool finite(const std::array<double, 3>& p) {
  return std::isfinite(p[0]) && std::isfinite(p[1]) && std::isfinite(p[2]);
}

PointCloud voxel_filter(const PointCloud& points, double size) {
  if (size <= 0.0) return points;
  std::unordered_map<std::uint64_t, bool> seen;
  seen.reserve(points.size() * 2);
  PointCloud out;
  for (const Eigen::Vector2d& p : points) {
    const auto ix = static_cast<std::int64_t>(std::floor(p.x() / size));
    const auto iy = static_cast<std::int64_t>(std::floor(p.y() / size));
    const std::uint64_t key =
        (static_cast<std::uint64_t>(ix) << 32) ^ (static_cast<std::uint64_t>(iy) & 0xffffffffu);
    if (seen.emplace(key, true).second) out.push_back(p);
  }
  return out;
}

}  // namespace

struct Slam2d::Impl {
  Slam2dOptions options;
  std::vector<std::unique_ptr<Submap>> submaps;
  std::vector<std::size_t> active;  // indices of the (at most two) submaps being built
  std::vector<Node> nodes;
  std::vector<Constraint> constraints;
  Rigid2 last_local, last_odometry;  // the last scan's, node or not
  double last_node_time = 0.0;
  struct ScanRef {
    std::size_t node;  // the node the scan is, or rides on
    Rigid2 relative;   // its pose in that node's frame
  };
  std::vector<ScanRef> scan_refs;  // one per scan added
  SlamStatistics stats;
  struct Hint {
    Rigid2 pose;
    double translation_sigma, rotation_sigma;
  };
  std::optional<Hint> hint;
  double drift = 0.0, heading_drift = 0.0;  // of the newest node (Node::drift)
  std::size_t since_optimization = 0;
  // The motion model's calibration (LocalSlamOptions::calibration_window): odometry's recent
  // errors in configured sigmas, oldest first (the scales they give are in stats).
  std::vector<double> translation_errors, rotation_errors;
  std::unique_ptr<PrecomputationGrids> local_grids;  // of the submap scans are matched against
  std::size_t local_grids_submap = 0;
  int local_grids_age = 0;
  // Loop closures that correct the graph by more than max_correction, waiting for another that
  // agrees with them (LoopClosureOptions::agreement_scans); the most recent kept.
  struct PendingClosure {
    std::size_t submap, node;
    Rigid2 relative;  // the node's pose in the submap's frame
    Rigid2 global;    // and the node's pose in the map frame it implies
    bool accepted = false;
    TranslationSigmas translation;  // Constraint::translation
  };
  std::deque<PendingClosure> pending_closures;
  // Precomputed grids of finished submaps, most recently used first.
  std::list<std::pair<std::size_t, std::unique_ptr<PrecomputationGrids>>> cache;
  std::size_t cache_bytes = 0;
  // Scans taken in the laser frame are stored for the final map: hits and misses, robot frame.
  struct Rays {
    Eigen::Vector2d origin;
    PointCloud hits, misses;
  };
  std::vector<Rays> rays;
  // What stopped the mapping (a grid beyond max_map_cells): later scans are not mapped.
  mutable std::string failure;

  explicit Impl(const Slam2dOptions& o) : options(o) {}

  // The map frame from local SLAM's frame, as the newest optimisation left it.
  Rigid2 global_from_local() const {
    if (nodes.empty()) return {};
    const Node& n = nodes.back();
    const Submap& s = *submaps[n.matched_submap];
    return s.global * s.local.inverse();
  }

  const PrecomputationGrids& precomputed(std::size_t submap) {
    for (auto it = cache.begin(); it != cache.end(); ++it)
      if (it->first == submap) {
        cache.splice(cache.begin(), cache, it);
        return *cache.front().second;
      }
    // The drift allowed is mostly less than search_margin's 1 m.
    const LoopClosureOptions& lo = options.loop;
    const ProbabilityGrid& grid = submaps[submap]->grid;
    auto grids = std::make_unique<PrecomputationGrids>(
        grid, lo.branch_and_bound_depth,
        search_margin(lo.search.linear_window, grid.resolution(), lo.branch_and_bound_depth));
    cache_bytes += grids->bytes();
    cache.emplace_front(submap, std::move(grids));
    while (cache.size() > 1 &&
           static_cast<double>(cache_bytes) > options.loop.cache_mb * 1048576.0) {
      cache_bytes -= cache.back().second->bytes();
      cache.pop_back();
    }
    return *cache.front().second;
  }

  void try_loop_closure(std::size_t submap, std::size_t node) {
    const Submap& s = *submaps[submap];
    const Node& n = nodes[node];
    if (n.empty || n.points.empty()) return;
    if (n.conditioning < options.loop.min_conditioning) return;
    if (options.loop.max_closures_per_scan > 0 &&
        n.loop_closures >= options.loop.max_closures_per_scan)
      return;
    if (options.loop.max_failed_searches_per_scan > 0 &&
        n.failed_searches >= options.loop.max_failed_searches_per_scan)
      return;
    if (std::find(n.submaps.begin(), n.submaps.end(), submap) != n.submaps.end()) return;
    if (options.loop.sample_every > 1 && node % static_cast<std::size_t>(options.loop.sample_every))
      return;
    // Submaps built just before or after the scan are tied to it through local SLAM already.
    const auto gap = static_cast<long>(options.loop.min_scan_gap);
    const auto first = static_cast<long>(s.nodes.front()), last = static_cast<long>(s.nodes.back());
    const auto at = static_cast<long>(node);
    if (at + gap > first && at < last + gap) return;
    if ((s.global_centre() - n.global.translation()).norm() > options.loop.max_distance) return;
    // The node's pose in the submap's grid frame (local SLAM's frame when the submap was built).
    const Rigid2 initial = s.local * s.global.inverse() * n.global;
    // Only where the robot stands in space the submap saw free: elsewhere (another room within
    // max_distance) a search would only fail, and failing searches cost the most.
    if (options.loop.require_free_space) {
      bool inside = false;
      const double step = 0.5 * options.loop.search.linear_window;
      for (const Eigen::Vector2d& d :
           {Eigen::Vector2d(0, 0), Eigen::Vector2d(step, 0), Eigen::Vector2d(-step, 0),
            Eigen::Vector2d(0, step), Eigen::Vector2d(0, -step)}) {
        const Eigen::Vector2i c = s.grid.cell_of(initial.translation() + d);
        const float p = s.grid.probability(c.x(), c.y());
        inside = inside || (p > 0.0f && p < 0.5f);
      }
      if (!inside) return;
    }
    const Stopwatch watch(&stats.loop_seconds);
    ++stats.loop_searches;
    // Where the graph already agrees with the submap, least squares from the estimate finds the
    // match; a clearly good score there spares the branch-and-bound search.
    Rigid2 refined = refine_match(s.grid, n.points, initial, initial, options.loop.refine);
    const double quick = match_score(s.grid, n.points, refined);
    const LoopClosureOptions& lo = options.loop;
    // The graph can be this far off between the two: a match further away is a false one.
    const double plausible = lo.max_correction + n.drift + nodes[s.nodes.back()].drift;
    if (lo.quick_accept_margin < 0.0 || quick < lo.search.min_score + lo.quick_accept_margin ||
        (refined.translation() - initial.translation()).norm() > lo.quick_max_move) {
      ++stats.loop_full_searches;
      CorrelativeSearchOptions search = lo.search;
      if (n.conditioning < options.local.degenerate_conditioning) {
        // A scan of one straight wall slides along it: the narrower window.
        search.linear_window = std::min(search.linear_window, lo.degenerate_linear_window);
        search.angular_window = std::min(search.angular_window, lo.degenerate_angular_window);
      }
      if (lo.max_correction > 0.0) search.linear_window = std::min(search.linear_window, plausible);
      if (lo.max_heading_correction > 0.0)
        search.angular_window =
            std::min(search.angular_window, lo.max_heading_correction + n.heading_drift +
                                                nodes[s.nodes.back()].heading_drift);
      stats.widest_loop_window = std::max(stats.widest_loop_window, search.linear_window);
      const std::optional<CorrelativeMatch> m =
          match_correlative(precomputed(submap), n.points, initial, search);
      if (!m) {
        ++nodes[node].failed_searches;
        return;
      }
      if (m->ambiguous) {
        ++stats.ambiguous_loop_closures;
        return;
      }
      refined = refine_match(s.grid, n.points, m->pose, m->pose, lo.refine);
      if (match_score(s.grid, n.points, refined) < lo.search.min_score) {
        ++nodes[node].failed_searches;
        return;
      }
    }
    const Rigid2 correction = initial.inverse() * refined;
    const bool agrees_with_graph =
        lo.agreement_scans <= 0 || (correction.translation().norm() <= lo.max_correction &&
                                    std::abs(correction.theta()) <= lo.max_heading_correction);
    const PendingClosure closure{submap,
                                 node,
                                 s.local.inverse() * refined,
                                 s.global * s.local.inverse() * refined,
                                 false,
                                 closure_sigmas(s.grid, n, refined)};
    if (agrees_with_graph) {
      accept_loop_closure(closure);
      return;
    }
    // A closure that corrects the graph by more must agree with another such closure of a scan
    // nearby in the recording: both imply the same motion between their two scans as local SLAM
    // measured. A chance false match (a room that looks like another) rarely finds a partner
    // false the same way; a corridor or facade shifted along itself can (docs/slam.md).
    for (PendingClosure& other : pending_closures) {
      if (other.node == node) continue;
      const auto gap = static_cast<long>(other.node) - static_cast<long>(node);
      if (std::abs(gap) > lo.agreement_scans) continue;
      const Rigid2 implied = other.global.inverse() * closure.global;
      const Rigid2 measured = nodes[other.node].global.inverse() * nodes[node].global;
      const Rigid2 e = implied.inverse() * measured;
      if (e.translation().norm() > lo.agreement_distance ||
          std::abs(normalize_angle(e.theta())) > lo.agreement_angle)
        continue;
      if (!other.accepted) {
        other.accepted = true;
        accept_loop_closure(other);
      }
      PendingClosure confirmed = closure;
      confirmed.accepted = true;
      accept_loop_closure(confirmed);
      remember_pending(confirmed);
      return;
    }
    ++stats.unconfirmed_loop_closures;
    remember_pending(closure);
  }

  // A loop closure's translation sigmas in its submap's frame (PoseGraphOptions::
  // loop_spread_limit): along the direction its scan fixes least and across it, how far its
  // match `pose` (the grid's frame, which a submap's frame is a translation of) slides before
  // its score falls by the uniqueness test's margin on both sides, and never below
  // loop_translation_sigma.
  TranslationSigmas closure_sigmas(const ProbabilityGrid& grid, const Node& n,
                                   const Rigid2& pose) const {
    const PoseGraphOptions& g = options.graph;
    const Eigen::Vector2d along = Eigen::Rotation2Dd(pose.theta()) * n.weakest;
    TranslationSigmas sigmas{along, g.loop_translation_sigma, g.loop_translation_sigma};
    const double margin = options.loop.search.ambiguity_margin;
    if (g.loop_spread_limit <= 0.0 || margin <= 0.0) return sigmas;
    sigmas.along_sigma = std::max(
        sigmas.along_sigma, match_spread(grid, n.points, pose, along, margin, g.loop_spread_limit));
    sigmas.across_sigma =
        std::max(sigmas.across_sigma,
                 match_spread(grid, n.points, pose, sigmas.across(), margin, g.loop_spread_limit));
    return sigmas;
  }

  // A loop closure believed: a constraint of the graph.
  void accept_loop_closure(const PendingClosure& c) {
    const Submap& s = *submaps[c.submap];
    constraints.push_back({c.submap, c.node, c.relative, true, false, c.translation});
    ++nodes[c.node].loop_closures;
    ++stats.loop_closures;
    if (c.translation.along_sigma > options.graph.loop_translation_sigma)
      ++stats.sliding_loop_closures;
    // The map now holds the newest scans where this closure put them.
    if (c.node + 1 == nodes.size() || (!s.nodes.empty() && s.nodes.back() + 1 == nodes.size()))
      drift = heading_drift = 0.0;
  }

  void remember_pending(const PendingClosure& c) {
    constexpr std::size_t kMaxPending = 256;
    if (pending_closures.size() >= kMaxPending) pending_closures.pop_front();
    pending_closures.push_back(c);
  }

  void optimize(int max_iterations) {
    const Stopwatch watch(&stats.optimization_seconds);
    if (nodes.empty()) return;
    std::vector<std::array<double, 3>> node_params(nodes.size()), submap_params(submaps.size());
    for (std::size_t i = 0; i < nodes.size(); ++i)
      node_params[i] = {nodes[i].global.x(), nodes[i].global.y(), nodes[i].global.theta()};
    for (std::size_t i = 0; i < submaps.size(); ++i)
      submap_params[i] = {submaps[i]->global.x(), submaps[i]->global.y(),
                          submaps[i]->global.theta()};
    const auto all_finite = [&] {
      const auto is_finite = [](const std::array<double, 3>& p) { return finite(p); };
      return std::all_of(node_params.begin(), node_params.end(), is_finite) &&
             std::all_of(submap_params.begin(), submap_params.end(), is_finite);
    };
    // Non-finite values never reach the solver: the graph is left as it is.
    if (!all_finite()) {
      ++stats.failed_optimizations;
      return;
    }
    // Angles unwrapped along the chain so that residuals need no large wraps.
    ceres::Problem problem;
    const PoseGraphOptions& g = options.graph;
    for (const Constraint& c : constraints) {
      if (c.rejected || !finite(c.relative)) continue;
      const double rs = c.loop ? g.loop_rotation_sigma : g.submap_rotation_sigma;
      problem.AddResidualBlock(new ceres::AutoDiffCostFunction<RelativePoseCost, 3, 3, 3>(
                                   new RelativePoseCost(c.relative, c.translation, rs)),
                               c.loop ? new ceres::HuberLoss(g.huber_scale) : nullptr,
                               submap_params[c.submap].data(), node_params[c.node].data());
    }
    for (std::size_t i = 1; i < nodes.size(); ++i) {
      const Node& n = nodes[i];
      if (n.entry_translation_sigma > 0.0) {
        // A level entered again: where the hint put it, not tied to the scan before (which was
        // taken before the robot left the level).
        problem.AddResidualBlock(
            new ceres::AutoDiffCostFunction<PosePriorCost, 3, 3>(
                new PosePriorCost(n.entry_pose, n.entry_translation_sigma, n.entry_rotation_sigma)),
            nullptr, node_params[i].data());
        continue;
      }
      const Rigid2 relative = nodes[i - 1].local.inverse() * n.local;
      if (!finite(relative)) continue;
      problem.AddResidualBlock(
          new ceres::AutoDiffCostFunction<RelativePoseCost, 3, 3, 3>(new RelativePoseCost(
              relative, g.consecutive_translation_sigma, g.consecutive_rotation_sigma)),
          nullptr, node_params[i - 1].data(), node_params[i].data());
    }
    problem.SetParameterBlockConstant(submap_params[0].data());
    ceres::Solver::Options solver;
    solver.linear_solver_type = ceres::SPARSE_NORMAL_CHOLESKY;
    solver.max_num_iterations = max_iterations;
    solver.num_threads = 1;
    solver.logging_type = ceres::SILENT;
    ceres::Solver::Summary summary;
    ceres::Solve(solver, &problem, &summary);
    // A solve that left any pose non-finite keeps the estimate from before it.
    if (!all_finite()) {
      ++stats.failed_optimizations;
      return;
    }
    for (std::size_t i = 0; i < nodes.size(); ++i)
      nodes[i].global = Rigid2(node_params[i][0], node_params[i][1], node_params[i][2]);
    for (std::size_t i = 0; i < submaps.size(); ++i)
      submaps[i]->global = Rigid2(submap_params[i][0], submap_params[i][1], submap_params[i][2]);
    ++stats.optimizations;
  }

  // Loop closures left further off than loop_outlier_sigmas after an optimisation are wrong
  // matches (a corridor that looks like another); they are dropped and the graph solved again.
  void optimize_rejecting_outliers(int max_iterations) {
    optimize(max_iterations);
    const PoseGraphOptions& g = options.graph;
    if (g.loop_outlier_sigmas <= 0.0) return;
    for (int round = 0; round < 3; ++round) {
      std::size_t rejected = 0;
      for (Constraint& c : constraints) {
        if (!c.loop || c.rejected) continue;
        const Submap& s = *submaps[c.submap];
        const Rigid2 e = c.relative.inverse() * (s.global.inverse() * nodes[c.node].global);
        // The translation's error in the submap's frame, as the graph's residual measures it.
        const Eigen::Vector2d et =
            (s.global.inverse() * nodes[c.node].global).translation() - c.relative.translation();
        const double t = (c.translation.weight() * et).norm();
        const double r = e.theta() / g.loop_rotation_sigma;
        if (std::sqrt(t * t + r * r) > g.loop_outlier_sigmas) {
          c.rejected = true;
          ++rejected;
        }
      }
      stats.rejected_loop_closures += rejected;
      if (rejected == 0) return;
      optimize(max_iterations);
    }
  }

  // Odometry's error on a scan that fixes its pose: the prediction against the laser's own
  // match (least squares from `matched` with no pull to the prediction), in configured sigmas.
  void calibrate(const ProbabilityGrid& grid, const PointCloud& points, const Rigid2& matched,
                 const Rigid2& predicted, double translation_sigma, double rotation_sigma) {
    const LocalSlamOptions& l = options.local;
    LeastSquaresMatchOptions free = l.refine;
    free.translation_weight = 0.0;
    free.rotation_weight = 0.0;
    free.max_iterations = 10;
    const Rigid2 laser = refine_match(grid, points, matched, matched, free);
    const auto push = [&](std::vector<double>& errors, double e) {
      if (errors.size() >= static_cast<std::size_t>(l.calibration_window))
        errors.erase(errors.begin());
      errors.push_back(e);
    };
    push(translation_errors,
         (laser.translation() - predicted.translation()).norm() / translation_sigma);
    push(rotation_errors,
         std::abs(normalize_angle(laser.theta() - predicted.theta())) / rotation_sigma);
    if (translation_errors.size() < static_cast<std::size_t>(l.calibration_min_scans)) return;
    // The 90th percentiles of the distance in the plane (Rayleigh: 2.146 sigma) and of the
    // absolute heading error (1.645 sigma) for errors drawn from the model: heavier tails
    // (wheels slipping on a turn) widen the sigmas more than a median would.
    const auto percentile = [](std::vector<double> v) {
      const auto at = v.begin() + static_cast<std::ptrdiff_t>(v.size() * 9 / 10);
      std::nth_element(v.begin(), at, v.end());
      return *at;
    };
    stats.translation_sigma_scale = std::clamp(percentile(translation_errors) / 2.146,
                                               l.calibration_min_scale, l.calibration_max_scale);
    stats.rotation_sigma_scale = std::clamp(percentile(rotation_errors) / 1.645,
                                            l.calibration_min_scale, l.calibration_max_scale);
  }

  void finish_submap(std::size_t index) {
    Submap& s = *submaps[index];
    s.finished = true;
    s.grid.finish();
    if (local_grids_submap == index) local_grids.reset();
    // Every earlier scan not in it is a candidate for a loop closure with it.
    for (std::size_t node = 0; node < nodes.size(); ++node) try_loop_closure(index, node);
  }

  // The scan's returns in the robot frame: hits, and rays with no return cut to
  // missing_data_ray_length (they clear the grid).
  Rays scan_rays(const LaserScan& scan, const Rigid2& laser_in_robot) const {
    const ScanFilterOptions& f = options.filter;
    Rays r;
    r.origin = laser_in_robot.translation();
    for (std::size_t i = 0; i < scan.ranges.size(); ++i) {
      const double range = scan.ranges[i];
      // +inf is no return (a ray to the laser's maximum); NaN no reading.
      if (std::isnan(range) || range < f.min_range) continue;
      const double a = scan.angle(i);
      if (!std::isfinite(a)) continue;
      const Eigen::Vector2d dir(std::cos(a), std::sin(a));
      const double max_range =
          scan.max_range > 0.0 ? std::min(scan.max_range, f.max_range) : f.max_range;
      if (range >= max_range)
        r.misses.push_back(laser_in_robot * (dir * f.missing_data_ray_length));
      else
        r.hits.push_back(laser_in_robot * (dir * range));
    }
    return r;
  }

  // The scan matched in the oldest active submap around the prediction: the correlative search
  // (with odometry's uncertainty, or visual odometry's on entering a level again), then least
  // squares; a scan that sees straight walls one way keeps odometry's motion along them. The
  // motion model's sigmas are calibrated on the way.
  Rigid2 match_scan(const Node& node, const Rigid2& predicted, const Rigid2& motion,
                    const std::optional<Hint>& entry) {
    const std::size_t m = active.front();
    const Submap& s = *submaps[m];
    Rigid2 pose = predicted;
    const LocalSlamOptions& l = options.local;
    const double dist = motion.translation().norm(), turn = std::abs(motion.theta());
    CorrelativeSearchOptions search = l.search;
    search.min_score = -std::numeric_limits<double>::infinity();
    const double translation_sigma = l.translation_sigma + l.translation_sigma_per_metre * dist +
                                     l.translation_sigma_per_radian * turn;
    const double rotation_sigma =
        l.rotation_sigma + l.rotation_sigma_per_radian * turn + l.rotation_sigma_per_metre * dist;
    search.translation_sigma = stats.translation_sigma_scale * translation_sigma;
    search.rotation_sigma = stats.rotation_sigma_scale * rotation_sigma;
    search.motion_penalty = l.motion_penalty;
    if (entry) {
      // Visual odometry's uncertainty replaces odometry's, and the window spreads with it.
      search.translation_sigma = entry->translation_sigma;
      search.rotation_sigma = entry->rotation_sigma;
      search.linear_window = std::max(search.linear_window, 3.0 * entry->translation_sigma);
      search.angular_window = std::max(search.angular_window, 3.0 * entry->rotation_sigma);
    }
    // The search's grids may be a few scans old; the refinement below reads the live grid.
    if (!local_grids || local_grids_submap != m || ++local_grids_age >= l.precompute_every) {
      const int margin =
          search_margin(search.linear_window, s.grid.resolution(), l.branch_and_bound_depth);
      if (local_grids)
        local_grids->rebuild(s.grid, l.branch_and_bound_depth, margin);
      else
        local_grids =
            std::make_unique<PrecomputationGrids>(s.grid, l.branch_and_bound_depth, margin);
      local_grids_submap = m;
      local_grids_age = 0;
    }
    const std::optional<CorrelativeMatch> match =
        match_correlative(*local_grids, node.points, predicted, search);
    if (match) pose = match->pose;
    LeastSquaresMatchOptions refine = l.refine;
    refine.translation_weight = l.prior_weight / search.translation_sigma;
    refine.rotation_weight = l.prior_weight / search.rotation_sigma;
    if (node.conditioning < l.degenerate_conditioning) {
      // A scan that sees straight walls one way (a corridor) leaves the motion along them
      // to odometry: the search's shift that way is undone, and least squares pulls to the
      // prediction along them with the degenerate weight.
      const Eigen::Vector2d along = Eigen::Rotation2Dd(predicted.theta()) * node.weakest;
      const Eigen::Vector2d shift = pose.translation() - predicted.translation();
      pose = Rigid2(pose.translation() - along * along.dot(shift), pose.theta());
      refine.weak_direction = along;
      refine.weak_direction_weight = l.degenerate_prior_weight / search.translation_sigma;
    }
    pose = refine_match(s.grid, node.points, pose, predicted, refine);
    if (!entry && l.calibration_window > 0 && translation_sigma > 0.0 &&
        node.conditioning >= l.calibration_min_conditioning)
      calibrate(s.grid, node.points, pose, predicted, translation_sigma, rotation_sigma);
    return pose;
  }

  // The drift allowed to a loop closure of the new node: from the entry's uncertainty, or grown
  // by the motion since the last node.
  void update_drift(Node& node, const std::optional<Hint>& entry) {
    if (entry && nodes.empty()) {
      // The first scan of a level entered for the first time: the entry's uncertainty places
      // the map in the building, and no scan of this map is off it.
      drift = heading_drift = 0.0;
    } else if (entry) {
      drift = 3.0 * entry->translation_sigma;
      heading_drift = 3.0 * entry->rotation_sigma;
    } else if (!nodes.empty()) {
      const Rigid2 rel = nodes.back().local.inverse() * node.local;
      drift += options.loop.drift_per_metre * rel.translation().norm() +
               options.loop.drift_per_radian * std::abs(rel.theta());
      heading_drift += options.loop.heading_drift_per_metre * rel.translation().norm() +
                       options.loop.heading_drift_per_radian * std::abs(rel.theta());
    }
    node.drift = drift;
    node.heading_drift = heading_drift;
  }

  // Submaps: one started at the first scan and whenever the newest is half full.
  void start_submap_if_due(const Node& node) {
    if (active.empty() || submaps[active.back()]->inserted >= options.local.scans_per_submap / 2) {
      ProbabilityGridOptions grid = options.local.grid;
      grid.max_cells = options.max_map_cells;
      auto s = std::make_unique<Submap>(grid);
      s->local = Rigid2(node.local.translation(), 0.0);
      s->global = global_from_local() * s->local;
      if (nodes.empty()) s->global = s->local;
      submaps.push_back(std::move(s));
      active.push_back(submaps.size() - 1);
      ++stats.submaps;
    }
  }

  // The node in the map frame through the submap it was matched against, its rays inserted in
  // every active submap (each a constraint of the graph).
  void insert_node(Node node, Rays r) {
    node.matched_submap = active.front();
    const std::size_t index = nodes.size();
    // The map frame for this node through the submap it was matched against.
    {
      const Submap& s = *submaps[node.matched_submap];
      node.global = nodes.empty() ? node.local : s.global * s.local.inverse() * node.local;
    }
    std::vector<Eigen::Vector2d> hits, misses;
    hits.reserve(r.hits.size());
    misses.reserve(r.misses.size());
    for (const Eigen::Vector2d& p : r.hits) hits.push_back(node.local * p);
    for (const Eigen::Vector2d& p : r.misses) misses.push_back(node.local * p);
    const Eigen::Vector2d origin = node.local * r.origin;
    for (std::size_t a : active) {
      Submap& s = *submaps[a];
      if (!s.grid.insert(origin, hits, misses)) {
        failure = fmt::format(
            "a submap would grow beyond mapping.max_map_cells ({:.0f} cells) at scan {}; the "
            "scans' poses spread further than a laser sees",
            options.max_map_cells, scan_refs.size());
        return;
      }
      ++s.inserted;
      s.nodes.push_back(index);
      s.centre_sum += node.local.translation();
      node.submaps.push_back(a);
      constraints.push_back({a, index, s.local.inverse() * node.local, false, false,
                             TranslationSigmas::isotropic(options.graph.submap_translation_sigma)});
    }
    nodes.push_back(std::move(node));
    rays.push_back(std::move(r));
    ++stats.scans;
  }

  // The older active submap full: finished, searched for loop closures; then the new node
  // against the finished submaps, and the graph optimised every optimize_every_n_scans.
  void close_loops_and_optimize(std::size_t index) {
    // The older active submap is full: finished, searched for loop closures.
    if (submaps[active.front()]->inserted >= options.local.scans_per_submap) {
      const std::size_t done = active.front();
      active.erase(active.begin());
      finish_submap(done);
    }
    // The nearest finished submaps first, so that the closure budget goes to them.
    std::vector<std::pair<double, std::size_t>> finished;
    const Eigen::Vector2d at = nodes[index].global.translation();
    for (std::size_t s = 0; s < submaps.size(); ++s)
      if (submaps[s]->finished)
        finished.push_back({(submaps[s]->global_centre() - at).squaredNorm(), s});
    std::sort(finished.begin(), finished.end());
    for (const auto& [distance, s] : finished) try_loop_closure(s, index);
    if (++since_optimization >= static_cast<std::size_t>(options.graph.optimize_every_n_scans)) {
      since_optimization = 0;
      optimize_rejecting_outliers(options.graph.max_iterations);
    }
  }

  void add(const LaserScan& scan, const Rigid2& odometry, const Rigid2& laser_in_robot_given) {
    if (!failure.empty()) return;
    const ScanFilterOptions& f = options.filter;
    // Non-finite odometry or mount (believe_odometry keeps them from a log) is no motion.
    const Rigid2 odom = finite(odometry) ? odometry : last_odometry;
    const Rigid2 laser_in_robot = finite(laser_in_robot_given) ? laser_in_robot_given : Rigid2();
    Rays r = scan_rays(scan, laser_in_robot);
    Node node;
    node.points = voxel_filter(r.hits, f.voxel_size);
    node.conditioning = scan_conditioning(r.hits, &node.weakest);
    node.empty = node.points.empty();
    // Prediction: the last pose moved by odometry's motion since.
    Rigid2 predicted;
    const std::optional<Hint> entry = hint;
    hint.reset();
    if (entry) {
      predicted = global_from_local().inverse() * entry->pose;
      node.entry_translation_sigma = entry->translation_sigma;
      node.entry_rotation_sigma = entry->rotation_sigma;
      node.entry_pose = entry->pose;
    } else if (!nodes.empty()) {
      predicted = last_local * (last_odometry.inverse() * odom);
    }
    const Rigid2 previous_odometry = nodes.empty() ? odom : last_odometry;
    last_odometry = odom;
    if (node.empty) ++stats.empty_scans;
    // A level entered again: the submaps being built lie where the robot left the level, so
    // they are finished (and become loop closure candidates) and new ones start at the hint.
    if (entry && options.local.restart_submaps_on_entry) {
      for (std::size_t a : std::vector<std::size_t>(active))
        if (submaps[a]->nodes.size() >= 2) finish_submap(a);
      active.clear();
      local_grids.reset();
    }

    // A map of a scan or two holds its few far returns cells apart: a scan taken a few
    // centimetres on, matched against it, snaps back to the pose the map's scan was taken from,
    // the motion filter then keeps it out, and the robot would seem to stand still. So the first
    // scans of a map (of a level entered again) that odometry puts closer than the motion
    // filter's distance keep odometry's motion and all join the map.
    const bool young =
        active.empty() ||
        (submaps[active.front()]->inserted < options.local.min_scans_to_match &&
         (previous_odometry.inverse() * odom).translation().norm() < f.min_node_distance);
    node.local = young || node.empty
                     ? predicted
                     : match_scan(node, predicted, previous_odometry.inverse() * odom, entry);
    last_local = node.local;
    // The motion filter: a scan close to the last node rides on it.
    if (!nodes.empty() && !entry && !young) {
      const Rigid2 rel = nodes.back().local.inverse() * node.local;
      if (rel.translation().norm() < f.min_node_distance &&
          std::abs(rel.theta()) < f.min_node_angle &&
          scan.timestamp - last_node_time < f.max_node_interval) {
        scan_refs.push_back({nodes.size() - 1, rel});
        return;
      }
    }
    last_node_time = scan.timestamp;
    scan_refs.push_back({nodes.size(), Rigid2()});
    update_drift(node, entry);
    start_submap_if_due(node);
    const std::size_t index = nodes.size();
    insert_node(std::move(node), std::move(r));
    if (!failure.empty()) return;
    close_loops_and_optimize(index);
  }
};

Slam2d::Slam2d(const Slam2dOptions& options) : impl_(std::make_unique<Impl>(options)) {}
Slam2d::~Slam2d() = default;

void Slam2d::add_scan(const LaserScan& scan, const Rigid2& odometry, const Rigid2& laser_in_robot) {
  const Stopwatch watch(&impl_->stats.scan_seconds);
  impl_->add(scan, odometry, laser_in_robot);
}

void Slam2d::set_next_pose(const Rigid2& pose, double translation_sigma, double rotation_sigma) {
  impl_->hint = Impl::Hint{pose, std::max(translation_sigma, 1e-3), std::max(rotation_sigma, 1e-4)};
}

void Slam2d::finish() {
  if (!impl_->failure.empty()) return;
  // Loop closures against the submaps still being built, then the final optimisation.
  for (std::size_t a : std::vector<std::size_t>(impl_->active)) {
    if (impl_->submaps[a]->nodes.size() < 2) continue;
    impl_->finish_submap(a);
  }
  impl_->active.clear();
  impl_->optimize_rejecting_outliers(impl_->options.graph.max_iterations * 2);
}

std::vector<Rigid2> Slam2d::trajectory() const {
  std::vector<Rigid2> out;
  out.reserve(impl_->scan_refs.size());
  if (!impl_->failure.empty()) {  // not to be used (failure())
    out.resize(impl_->scan_refs.size());
    return out;
  }
  for (const Impl::ScanRef& r : impl_->scan_refs)
    out.push_back(impl_->nodes[r.node].global * r.relative);
  return out;
}

OccupancyGrid Slam2d::occupancy_grid(double resolution) const {
  Eigen::Vector2d lo(0, 0), hi(0, 0);
  bool any = false;
  for (std::size_t i = 0; i < impl_->nodes.size(); ++i) {
    const Rigid2& pose = impl_->nodes[i].global;
    for (const auto* set : {&impl_->rays[i].hits, &impl_->rays[i].misses})
      for (const Eigen::Vector2d& p : *set) {
        const Eigen::Vector2d w = pose * p;
        lo = any ? lo.cwiseMin(w) : w;
        hi = any ? hi.cwiseMax(w) : w;
        any = true;
      }
  }
  const double margin = 1.0;
  lo.array() -= margin;
  hi.array() += margin;
  const double cells =
      std::ceil((hi.x() - lo.x()) / resolution) * std::ceil((hi.y() - lo.y()) / resolution);
  if (!impl_->failure.empty() || !(cells <= impl_->options.max_map_cells)) {
    if (impl_->failure.empty())
      impl_->failure = fmt::format(
          "the map would need {:.3g} cells ({:.6g} x {:.6g} m at {} m), more than "
          "mapping.max_map_cells ({:.0f})",
          cells, hi.x() - lo.x(), hi.y() - lo.y(), resolution, impl_->options.max_map_cells);
    return OccupancyGrid(resolution, Eigen::Vector2d::Zero(), 1, 1);
  }
  OccupancyGrid grid(resolution, lo, static_cast<int>(std::ceil((hi.x() - lo.x()) / resolution)),
                     static_cast<int>(std::ceil((hi.y() - lo.y()) / resolution)));
  for (std::size_t i = 0; i < impl_->nodes.size(); ++i) {
    const Rigid2& pose = impl_->nodes[i].global;
    const Eigen::Vector2d origin = pose * impl_->rays[i].origin;
    for (const Eigen::Vector2d& p : impl_->rays[i].hits) grid.add_ray(origin, pose * p, true);
    for (const Eigen::Vector2d& p : impl_->rays[i].misses) grid.add_ray(origin, pose * p, false);
  }
  return grid;
}

const SlamStatistics& Slam2d::statistics() const {
  return impl_->stats;
}

std::string Slam2d::failure() const {
  return impl_->failure;
}

}  // namespace storey::slam
