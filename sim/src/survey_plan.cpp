#include "storey/sim/survey_plan.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <queue>
#include <string>
#include <utility>
#include <vector>

#include "storey/script/compile.hpp"
#include "world.hpp"

namespace storey::sim {
namespace {

constexpr double kInfinity = std::numeric_limits<double>::infinity();
// The eight neighbours of a cell: the four sides first.
constexpr std::array<int, 8> kDx{1, -1, 0, 0, 1, 1, -1, -1};
constexpr std::array<int, 8> kDy{0, 0, 1, -1, 1, -1, 1, -1};
// A floor cell is on a level where its ground is this close to the level's height (split
// levels lie 8 cm apart and more).
constexpr double kLevelTolerance = 0.03;
// Heights over the ground of the level rays that find walls and furniture: those of the
// simulator's collision rays (RobotOptions::max_climb + 0.05, and 0.6 m); the line of sight
// between a viewpoint and what it sees is drawn at the lower.
constexpr std::array<double, 2> kObstacleHeights{0.3, 0.6};
// Floor cells to see come in blocks this large (m), viewpoints to choose from in these.
constexpr double kTargetSpacing = 0.5, kCandidateSpacing = 0.3;
// How far ahead of its middle the simulator's robot looks for what it would run into
// (RobotOptions::track_length / 2 + 0.05), and a little more.
constexpr double kStoppingReach = 0.45;
// How much clearance pulling a path straight may give up (m).
constexpr double kStraightening = 0.08;

struct Level {
  std::string id;
  double z = 0.0;
};

// One piece of ground in one cell: several where levels, galleries or stairs stack.
struct Ground {
  int cx = 0, cy = 0;
  double z = 0.0;
  int level = -1;  // index into the levels whose floor it is on; -1 on a flight or elsewhere
  bool boundary = false;
  double clearance = 0.0;
  std::array<int, 8> link{-1, -1, -1, -1, -1, -1, -1, -1};
};

class Planner {
 public:
  Planner(const World& world, const Eigen::AlignedBox3d& bounds, std::vector<Level> levels,
          const SurveyPlanOptions& o)
      : world_(world), bounds_(bounds), levels_(std::move(levels)), o_(o) {
    nx_ = std::max(1, static_cast<int>(std::ceil(bounds.sizes().x() / o.cell)));
    ny_ = std::max(1, static_cast<int>(std::ceil(bounds.sizes().y() / o.cell)));
  }

  std::size_t cells() const { return static_cast<std::size_t>(nx_) * ny_; }

  std::optional<SurveyPlan> run(const std::string& world_file, DiagnosticList& diagnostics) {
    find_ground();
    link_ground();
    find_boundaries();
    measure_clearance();
    const int start_level = level_index(o_.start_level);
    if (start_level < 0) {
      diagnostics.error({world_file, 0, 0},
                        fmt::format("no level '{}' to start on", o_.start_level));
      return std::nullopt;
    }
    const int start = start_node(start_level, world_file, diagnostics);
    if (start < 0) return std::nullopt;
    reach_from(start);
    if (!check_reached(start_level, world_file, diagnostics)) return std::nullopt;
    std::vector<int> viewpoints = choose_viewpoints(start);
    std::vector<int> tour = order(viewpoints);
    return follow(tour, start_level);
  }

 private:
  Eigen::Vector2d centre(int cx, int cy) const {
    return {bounds_.min().x() + (cx + 0.5) * o_.cell, bounds_.min().y() + (cy + 0.5) * o_.cell};
  }
  Eigen::Vector3d position(int n) const {
    const Ground& g = ground_[static_cast<std::size_t>(n)];
    const Eigen::Vector2d c = centre(g.cx, g.cy);
    return {c.x(), c.y(), g.z};
  }
  std::size_t cell_of(int cx, int cy) const { return static_cast<std::size_t>(cy) * nx_ + cx; }
  bool inside(int cx, int cy) const { return cx >= 0 && cy >= 0 && cx < nx_ && cy < ny_; }
  const Ground& at(int n) const { return ground_[static_cast<std::size_t>(n)]; }
  bool drivable(int n) const { return at(n).clearance >= o_.pass_clearance - 1e-9; }

  int level_index(const std::string& id) const {
    if (id.empty()) return 0;
    for (std::size_t i = 0; i < levels_.size(); ++i)
      if (levels_[i].id == id) return static_cast<int>(i);
    return -1;
  }

  // Every surface flat enough with the robot's headroom over it, top down each cell.
  void find_ground() {
    const double min_up = std::cos(o_.max_slope_deg * M_PI / 180.0);
    const double top = bounds_.max().z() + 1.0;
    first_.assign(cells() + 1, 0);
    for (int cy = 0; cy < ny_; ++cy)
      for (int cx = 0; cx < nx_; ++cx) {
        first_[cell_of(cx, cy)] = static_cast<int>(ground_.size());
        const Eigen::Vector2d c = centre(cx, cy);
        Eigen::Vector3d origin(c.x(), c.y(), top);
        double above = kInfinity;  // the surface last met, over this one
        for (int k = 0; k < 64; ++k) {
          const auto hit =
              world_.cast(origin, -Eigen::Vector3d::UnitZ(), origin.z() - bounds_.min().z() + 1.0);
          if (!hit) break;
          const double z = origin.z() - hit->distance;
          // Ground faces up: a face whose outward side is down is the bottom of a solid (a
          // wall's foot seen from inside it).
          if (hit->normal.z() >= min_up && hit->face.z() > 0.0 && above - z >= o_.robot_height) {
            Ground g;
            g.cx = cx;
            g.cy = cy;
            g.z = z;
            for (std::size_t l = 0; l < levels_.size(); ++l)
              if (std::abs(z - levels_[l].z) <= kLevelTolerance &&
                  (g.level < 0 || std::abs(z - levels_[l].z) <
                                      std::abs(z - levels_[static_cast<std::size_t>(g.level)].z)))
                g.level = static_cast<int>(l);
            ground_.push_back(g);
          }
          above = z;
          origin.z() = z - 1e-4;
        }
      }
    first_[cells()] = static_cast<int>(ground_.size());
  }

  // The ground in a cell the robot steps onto from height z: the nearest within max_step.
  int step_to(int cx, int cy, double z) const {
    if (!inside(cx, cy)) return -1;
    const std::size_t c = cell_of(cx, cy);
    int best = -1;
    double best_dz = o_.max_step;
    for (int n = first_[c]; n < first_[c + 1]; ++n) {
      const double dz = std::abs(at(n).z - z);
      if (dz <= best_dz) {
        best = n;
        best_dz = dz;
      }
    }
    return best;
  }

  void link_ground() {
    for (std::size_t n = 0; n < ground_.size(); ++n) {
      Ground& g = ground_[n];
      for (int d = 0; d < 8; ++d) g.link[d] = step_to(g.cx + kDx[d], g.cy + kDy[d], g.z);
    }
  }

  // Ground the robot cannot stand on is a boundary: an edge (a neighbour missing, a drop, a
  // wall's foot) or something standing within about half a cell (a level ray from the cell's
  // centre meets a surface).
  void find_boundaries() {
    // A little over half a cell: a grid laid along a wall has centres half a cell off its faces.
    const double reach = 0.6 * o_.cell;
    for (Ground& g : ground_) {
      for (int d = 0; d < 8 && !g.boundary; ++d) g.boundary = g.link[d] < 0;
      const Eigen::Vector2d c = centre(g.cx, g.cy);
      for (int d = 0; d < 8 && !g.boundary; ++d)
        for (double h : kObstacleHeights)
          if (world_.cast({c.x(), c.y(), g.z + h}, Eigen::Vector3d(kDx[d], kDy[d], 0).normalized(),
                          d < 4 ? reach : reach * M_SQRT2)) {
            g.boundary = true;
            break;
          }
    }
  }

  // Each cell's distance to the nearest boundary: Dijkstra from all boundaries along the
  // ground, each cell taking the straight-line distance to the boundary cell its neighbour
  // got its own from (near Euclidean, not the grid's steps). A boundary cell's middle lies
  // within about half a cell of what bounds it, a quarter cell on average.
  void measure_clearance() {
    const double base = 0.25 * o_.cell;
    using Item = std::pair<double, int>;
    std::priority_queue<Item, std::vector<Item>, std::greater<>> queue;
    std::vector<int> source(ground_.size(), -1);
    for (std::size_t n = 0; n < ground_.size(); ++n) {
      ground_[n].clearance = ground_[n].boundary ? base : kInfinity;
      if (ground_[n].boundary) {
        source[n] = static_cast<int>(n);
        queue.push({base, static_cast<int>(n)});
      }
    }
    while (!queue.empty()) {
      const auto [c, n] = queue.top();
      queue.pop();
      if (c > at(n).clearance) continue;
      const Eigen::Vector2d from = position(source[static_cast<std::size_t>(n)]).head<2>();
      for (int d = 0; d < 8; ++d) {
        const int m = at(n).link[d];
        if (m < 0) continue;
        const double next = base + (position(m).head<2>() - from).norm();
        if (next < at(m).clearance - 1e-12) {
          ground_[static_cast<std::size_t>(m)].clearance = next;
          source[static_cast<std::size_t>(m)] = source[static_cast<std::size_t>(n)];
          queue.push({next, m});
        }
      }
    }
  }

  // The start: the given point, or the most open ground of the start level's largest open part.
  int start_node(int level, const std::string& world_file, DiagnosticList& diagnostics) {
    const std::string& name = levels_[static_cast<std::size_t>(level)].id;
    if (o_.start) {
      const int cx = static_cast<int>(std::floor((o_.start->x() - bounds_.min().x()) / o_.cell));
      const int cy = static_cast<int>(std::floor((o_.start->y() - bounds_.min().y()) / o_.cell));
      const int n = step_to(cx, cy, levels_[static_cast<std::size_t>(level)].z);
      if (n < 0 || !drivable(n)) {
        diagnostics.error(
            {world_file, 0, 0},
            fmt::format("the start ({:.2f}, {:.2f}) on level '{}' is no ground the robot fits on "
                        "(it needs {:.2f} m from walls and furniture{})",
                        o_.start->x(), o_.start->y(), name, o_.pass_clearance,
                        n < 0 ? "; there is no floor there"
                              : fmt::format("; it has {:.2f} m", at(n).clearance)));
        return -1;
      }
      return n;
    }
    // The open parts of the ground, by flood fill over drivable cells.
    std::vector<int> part(ground_.size(), -1);
    std::vector<int> on_level;  // per part, its cells on the start level
    for (std::size_t s = 0; s < ground_.size(); ++s) {
      if (part[s] >= 0 || !drivable(static_cast<int>(s))) continue;
      const int id = static_cast<int>(on_level.size());
      on_level.push_back(0);
      std::vector<int> stack{static_cast<int>(s)};
      part[s] = id;
      while (!stack.empty()) {
        const int n = stack.back();
        stack.pop_back();
        if (at(n).level == level) ++on_level[static_cast<std::size_t>(id)];
        for (int m : at(n).link)
          if (m >= 0 && part[static_cast<std::size_t>(m)] < 0 && drivable(m)) {
            part[static_cast<std::size_t>(m)] = id;
            stack.push_back(m);
          }
      }
    }
    const auto largest = std::max_element(on_level.begin(), on_level.end());
    if (largest == on_level.end() || *largest == 0) {
      diagnostics.error({world_file, 0, 0},
                        fmt::format("level '{}' has no floor the robot fits on ({:.2f} m from "
                                    "walls and furniture) to start from",
                                    name, o_.pass_clearance));
      return -1;
    }
    const int best_part = static_cast<int>(largest - on_level.begin());
    int best = -1;
    for (std::size_t n = 0; n < ground_.size(); ++n)
      if (part[n] == best_part && ground_[n].level == level &&
          (best < 0 || ground_[n].clearance > at(best).clearance + 1e-9))
        best = static_cast<int>(n);
    return best;
  }

  void reach_from(int start) {
    reached_.assign(ground_.size(), false);
    std::vector<int> stack{start};
    reached_[static_cast<std::size_t>(start)] = true;
    while (!stack.empty()) {
      const int n = stack.back();
      stack.pop_back();
      for (int m : at(n).link)
        if (m >= 0 && !reached_[static_cast<std::size_t>(m)] && drivable(m)) {
          reached_[static_cast<std::size_t>(m)] = true;
          stack.push_back(m);
        }
    }
  }

  // Every level with floor the robot fits on is reached, and no floor area the size of a room
  // is left out: errors naming the level and the place.
  bool check_reached(int start_level, const std::string& world_file, DiagnosticList& diagnostics) {
    bool ok = true;
    std::vector<bool> level_reached(levels_.size(), false), level_has_floor(levels_.size(), false);
    for (std::size_t n = 0; n < ground_.size(); ++n) {
      if (ground_[n].level < 0 || !drivable(static_cast<int>(n))) continue;
      level_has_floor[static_cast<std::size_t>(ground_[n].level)] = true;
      if (reached_[n]) level_reached[static_cast<std::size_t>(ground_[n].level)] = true;
    }
    const std::string& from = levels_[static_cast<std::size_t>(start_level)].id;
    for (std::size_t l = 0; l < levels_.size(); ++l)
      if (level_has_floor[l] && !level_reached[l]) {
        diagnostics.error({world_file, 0, 0},
                          fmt::format("level '{}' cannot be reached from the start on '{}': no "
                                      "stair, ramp, step or door the robot fits through leads "
                                      "there",
                                      levels_[l].id, from));
        ok = false;
      }
    // Floor areas of reached levels that the tour cannot enter.
    std::vector<bool> seen(ground_.size(), false);
    const double cell_area = o_.cell * o_.cell;
    for (std::size_t s = 0; s < ground_.size(); ++s) {
      const Ground& g = ground_[s];
      if (seen[s] || reached_[s] || g.level < 0 || !drivable(static_cast<int>(s)) ||
          !level_reached[static_cast<std::size_t>(g.level)])
        continue;
      std::vector<int> stack{static_cast<int>(s)};
      seen[s] = true;
      int count = 0;
      Eigen::Vector2d sum = Eigen::Vector2d::Zero();
      while (!stack.empty()) {
        const int n = stack.back();
        stack.pop_back();
        ++count;
        sum += position(n).head<2>();
        for (int m : at(n).link)
          if (m >= 0 && !seen[static_cast<std::size_t>(m)] &&
              !reached_[static_cast<std::size_t>(m)] && drivable(m) && at(m).level == g.level) {
            seen[static_cast<std::size_t>(m)] = true;
            stack.push_back(m);
          }
      }
      if (count * cell_area >= o_.min_unreached_area) {
        const Eigen::Vector2d c = sum / count;
        diagnostics.error(
            {world_file, 0, 0},
            fmt::format("a room of {:.1f} m2 around ({:.1f}, {:.1f}) on level '{}' cannot be "
                        "reached from the start: no door the robot fits through ({:.2f} m "
                        "either side) opens it",
                        count * cell_area, c.x(), c.y(),
                        levels_[static_cast<std::size_t>(g.level)].id, o_.pass_clearance));
        ok = false;
      }
    }
    return ok;
  }

  // One cell of each block of `spacing` per ground level of it (keyed by block and level),
  // among the cells `keep` accepts: the one `better` prefers.
  template <typename Keep, typename Better>
  std::vector<int> sample(double spacing, Keep keep, Better better) const {
    const int per = std::max(1, static_cast<int>(std::lround(spacing / o_.cell)));
    const int bx = (nx_ + per - 1) / per;
    std::vector<int> chosen;
    // Keys: block index times the levels + 1, plus the level.
    const long levels = static_cast<long>(levels_.size()) + 1;
    std::vector<int> pick(static_cast<std::size_t>(bx) * ((ny_ + per - 1) / per) * levels, -1);
    for (std::size_t n = 0; n < ground_.size(); ++n) {
      if (!keep(static_cast<int>(n))) continue;
      const Ground& g = ground_[n];
      const long block = static_cast<long>(g.cy / per) * bx + g.cx / per;
      const std::size_t k = static_cast<std::size_t>(block * levels + (g.level + 1));
      if (pick[k] < 0 || better(static_cast<int>(n), pick[k])) pick[k] = static_cast<int>(n);
    }
    for (int n : pick)
      if (n >= 0) chosen.push_back(n);
    return chosen;
  }

  bool sees(int from, int to) const {
    const Eigen::Vector3d a = position(from) + Eigen::Vector3d(0, 0, kObstacleHeights[0]);
    const Eigen::Vector3d b = position(to) + Eigen::Vector3d(0, 0, kObstacleHeights[0]);
    const double d = (b - a).norm();
    if (d < 1e-9) return true;
    return !world_.cast(a, (b - a) / d, d);
  }

  // A greedy cover of the reached floor: viewpoints where the robot turns first, then where it
  // only fits, until every floor cell a viewpoint can see is seen. The start is the first.
  std::vector<int> choose_viewpoints(int start) {
    const auto floor = [&](int n) {
      return reached_[static_cast<std::size_t>(n)] && at(n).level >= 0;
    };
    // A block's target is its cell nearest the block's middle.
    const int target_per = std::max(1, static_cast<int>(std::lround(kTargetSpacing / o_.cell)));
    const auto off_middle = [&](const Ground& g) {
      return std::hypot(g.cx % target_per - 0.5 * (target_per - 1),
                        g.cy % target_per - 0.5 * (target_per - 1));
    };
    const std::vector<int> targets = sample(kTargetSpacing, floor, [&](int a, int b) {
      return off_middle(at(a)) < off_middle(at(b)) - 1e-9;
    });
    const auto clearer = [&](int a, int b) { return at(a).clearance > at(b).clearance + 1e-9; };
    const std::vector<int> turning = sample(
        kCandidateSpacing, [&](int n) { return floor(n) && at(n).clearance >= o_.turn_clearance; },
        clearer);
    // Where the robot cannot turn but can stop: the simulator's robot looks kStoppingReach
    // ahead for what it would run into, whichever way it came.
    const std::vector<int> fitting = sample(
        kCandidateSpacing,
        [&](int n) {
          return floor(n) && at(n).clearance < o_.turn_clearance &&
                 at(n).clearance >= std::max(kStoppingReach, o_.pass_clearance);
        },
        clearer);
    // Targets by block, to find those near a candidate quickly.
    const int per = std::max(1, static_cast<int>(std::ceil(o_.reach / o_.cell)));
    const int bx = (nx_ + per - 1) / per, by = (ny_ + per - 1) / per;
    std::vector<std::vector<int>> by_block(static_cast<std::size_t>(bx) * by);
    for (std::size_t t = 0; t < targets.size(); ++t) {
      const Ground& g = at(targets[t]);
      by_block[static_cast<std::size_t>(g.cy / per) * bx + g.cx / per].push_back(
          static_cast<int>(t));
    }
    const auto seen_from = [&](int v) {
      std::vector<int> out;
      const Ground& g = at(v);
      const Eigen::Vector3d p = position(v);
      for (int yy = g.cy / per - 1; yy <= g.cy / per + 1; ++yy)
        for (int xx = g.cx / per - 1; xx <= g.cx / per + 1; ++xx) {
          if (xx < 0 || yy < 0 || xx >= bx || yy >= by) continue;
          for (int t : by_block[static_cast<std::size_t>(yy) * bx + xx]) {
            const Eigen::Vector3d q = position(targets[static_cast<std::size_t>(t)]);
            if ((q - p).head<2>().norm() <= o_.reach && std::abs(q.z() - p.z()) < 0.5 &&
                sees(v, targets[static_cast<std::size_t>(t)]))
              out.push_back(t);
          }
        }
      return out;
    };
    std::vector<bool> covered(targets.size(), false);
    std::vector<int> chosen{start};
    for (int t : seen_from(start)) covered[static_cast<std::size_t>(t)] = true;
    for (const std::vector<int>* candidates : {&turning, &fitting}) {
      std::vector<std::vector<int>> sees_of(candidates->size());
      for (std::size_t c = 0; c < candidates->size(); ++c) sees_of[c] = seen_from((*candidates)[c]);
      // Lazy greedy: a candidate's gain only falls as others are chosen.
      using Item = std::pair<int, int>;  // (gain, -index): the larger gain, then the first
      std::priority_queue<Item> queue;
      const auto gain = [&](std::size_t c) {
        int g = 0;
        for (int t : sees_of[c]) g += covered[static_cast<std::size_t>(t)] ? 0 : 1;
        return g;
      };
      for (std::size_t c = 0; c < candidates->size(); ++c)
        if (const int g = gain(c); g > 0) queue.push({g, -static_cast<int>(c)});
      while (!queue.empty()) {
        const auto [g, neg] = queue.top();
        queue.pop();
        const auto c = static_cast<std::size_t>(-neg);
        const int now = gain(c);
        if (now <= 0) continue;
        if (now < g) {
          queue.push({now, neg});
          continue;
        }
        chosen.push_back((*candidates)[c]);
        for (int t : sees_of[c]) covered[static_cast<std::size_t>(t)] = true;
      }
    }
    coverage_ = targets.empty()
                    ? 1.0
                    : static_cast<double>(std::count(covered.begin(), covered.end(), true)) /
                          targets.size();
    return chosen;
  }

  // The cost of driving from a cell to its neighbour d: length, more where clearance is short
  // of turn_clearance, so that paths keep to the middle of corridors, doors and flights.
  double step_cost(int n, int d) const {
    const int m = at(n).link[d];
    const double c = std::min(at(n).clearance, at(m).clearance);
    const double tight = std::max(0.0, (o_.turn_clearance - c) / o_.turn_clearance);
    return o_.cell * (d < 4 ? 1.0 : M_SQRT2) * (1.0 + 4.0 * tight);
  }

  // Dijkstra over the drivable ground from `source`; stops once every one of `goals` is settled.
  void cheapest(int source, const std::vector<int>& goals, std::vector<double>* cost,
                std::vector<int>* parent) const {
    cost->assign(ground_.size(), kInfinity);
    if (parent) parent->assign(ground_.size(), -1);
    std::vector<bool> goal(ground_.size(), false);
    std::size_t left = 0;
    for (int g : goals)
      if (!goal[static_cast<std::size_t>(g)]) {
        goal[static_cast<std::size_t>(g)] = true;
        ++left;
      }
    using Item = std::pair<double, int>;
    std::priority_queue<Item, std::vector<Item>, std::greater<>> queue;
    (*cost)[static_cast<std::size_t>(source)] = 0.0;
    queue.push({0.0, source});
    while (!queue.empty() && left > 0) {
      const auto [c, n] = queue.top();
      queue.pop();
      if (c > (*cost)[static_cast<std::size_t>(n)]) continue;
      if (goal[static_cast<std::size_t>(n)]) {
        goal[static_cast<std::size_t>(n)] = false;
        --left;
      }
      for (int d = 0; d < 8; ++d) {
        const int m = at(n).link[d];
        if (m < 0 || !drivable(m)) continue;
        const double next = c + step_cost(n, d);
        if (next < (*cost)[static_cast<std::size_t>(m)]) {
          (*cost)[static_cast<std::size_t>(m)] = next;
          if (parent) (*parent)[static_cast<std::size_t>(m)] = n;
          queue.push({next, m});
        }
      }
    }
  }

  // A closed tour from the first viewpoint: nearest neighbour, then 2-opt.
  std::vector<int> order(const std::vector<int>& viewpoints) const {
    const std::size_t n = viewpoints.size();
    std::vector<std::vector<double>> d(n, std::vector<double>(n, 0.0));
    std::vector<double> cost;
    for (std::size_t i = 0; i < n; ++i) {
      cheapest(viewpoints[i], viewpoints, &cost, nullptr);
      for (std::size_t j = 0; j < n; ++j) d[i][j] = cost[static_cast<std::size_t>(viewpoints[j])];
    }
    std::vector<std::size_t> tour{0};
    std::vector<bool> used(n, false);
    used[0] = true;
    for (std::size_t k = 1; k < n; ++k) {
      std::size_t best = n;
      for (std::size_t j = 0; j < n; ++j)
        if (!used[j] && (best == n || d[tour.back()][j] < d[tour.back()][best])) best = j;
      used[best] = true;
      tour.push_back(best);
    }
    tour.push_back(0);  // back to the start
    for (bool improved = true; improved;) {
      improved = false;
      for (std::size_t i = 1; i + 1 < tour.size(); ++i)
        for (std::size_t j = i + 1; j + 1 < tour.size(); ++j) {
          const double before = d[tour[i - 1]][tour[i]] + d[tour[j]][tour[j + 1]];
          const double after = d[tour[i - 1]][tour[j]] + d[tour[i]][tour[j + 1]];
          if (after < before - 1e-9) {
            std::reverse(tour.begin() + static_cast<long>(i),
                         tour.begin() + static_cast<long>(j) + 1);
            improved = true;
          }
        }
    }
    std::vector<int> out;
    for (std::size_t k : tour) out.push_back(viewpoints[k]);
    return out;
  }

  // Whether the robot drives straight from ground a to ground b keeping pass_clearance either
  // side, and stops there with its front (kStoppingReach ahead of its middle, as far as the
  // simulator's collision rays look) clear.
  bool straight(int a, int b, double clearance) const {
    const Eigen::Vector3d pa = position(a), pb = position(b);
    const double length = (pb - pa).head<2>().norm();
    if (length < 1e-9) return a == b;
    const Eigen::Vector2d u = (pb - pa).head<2>() / length;
    if (walk(a, pa.head<2>(), u, length, clearance) != b) return false;
    return walk(b, pb.head<2>(), u, kStoppingReach, o_.pass_clearance) >= 0;
  }

  // From ground n at `from`, along u for `length` by half cells: the ground reached, or -1
  // where the line meets ground of less than `clearance`.
  int walk(int n, const Eigen::Vector2d& from, const Eigen::Vector2d& u, double length,
           double clearance) const {
    const int steps = std::max(1, static_cast<int>(std::ceil(length / (0.5 * o_.cell))));
    for (int s = 1; s <= steps; ++s) {
      const Eigen::Vector2d p = from + u * (length * s / steps);
      const int cx = static_cast<int>(std::floor((p.x() - bounds_.min().x()) / o_.cell));
      const int cy = static_cast<int>(std::floor((p.y() - bounds_.min().y()) / o_.cell));
      if (cx == at(n).cx && cy == at(n).cy) continue;
      // The next cell neighbours this one (steps are half a cell).
      int next = -1;
      for (int d = 0; d < 8; ++d)
        if (at(n).cx + kDx[d] == cx && at(n).cy + kDy[d] == cy) next = at(n).link[d];
      if (next < 0 || at(next).clearance < clearance - 1e-9) return -1;
      n = next;
    }
    return n;
  }

  SurveyPlan follow(const std::vector<int>& tour, int start_level) const {
    SurveyPlan plan;
    plan.level = levels_[static_cast<std::size_t>(start_level)].id;
    plan.viewpoints = static_cast<int>(tour.size()) - 1;
    plan.coverage = coverage_;
    std::vector<int> waypoints{tour.front()};
    int level = start_level;
    plan.levels.push_back(plan.level);
    std::vector<double> cost;
    std::vector<int> parent;
    for (std::size_t k = 0; k + 1 < tour.size(); ++k) {
      if (tour[k] == tour[k + 1]) continue;
      cheapest(tour[k], {tour[k + 1]}, &cost, &parent);
      std::vector<int> leg;
      for (int n = tour[k + 1]; n >= 0; n = parent[static_cast<std::size_t>(n)]) {
        leg.push_back(n);
        if (n == tour[k]) break;
      }
      std::reverse(leg.begin(), leg.end());
      for (int n : leg)
        if (at(n).level >= 0 && at(n).level != level) {
          level = at(n).level;
          plan.levels.push_back(levels_[static_cast<std::size_t>(level)].id);
        }
      // Pulled straight: from each waypoint to the furthest cell of the leg in a straight drive
      // where the robot can turn (turn_clearance), else where it can stop (kStoppingReach),
      // else to the furthest in a straight drive. A straight drive keeps the clearance of the
      // path it replaces (up to turn_clearance, less kStraightening), so that it still goes
      // through the middle of a door or a flight, where the robot's own line wanders.
      std::size_t from = 0;
      while (from + 1 < leg.size()) {
        std::vector<double> least(leg.size(), kInfinity);  // the path's clearance from `from`
        for (std::size_t j = from + 1; j < leg.size(); ++j)
          least[j] = std::min(least[j - 1] == kInfinity ? at(leg[from]).clearance : least[j - 1],
                              at(leg[j]).clearance);
        std::size_t to = 0, stops = 0, fallback = 0;
        for (std::size_t j = leg.size() - 1; j > from && to == 0; --j) {
          const double keep =
              std::max(o_.pass_clearance, std::min(least[j], o_.turn_clearance) - kStraightening);
          if (!straight(leg[from], leg[j], keep)) continue;
          const double c = at(leg[j]).clearance;
          // Never a stop on a flight: the robot drives a stair or ramp through, along it.
          const bool on_floor = at(leg[j]).level >= 0;
          if (fallback == 0) fallback = j;
          if (stops == 0 && on_floor && c >= kStoppingReach) stops = j;
          if (j + 1 == leg.size() || (on_floor && c >= o_.turn_clearance)) to = j;
        }
        if (to == 0) to = stops > 0 ? stops : fallback > 0 ? fallback : from + 1;
        waypoints.push_back(leg[to]);
        from = to;
      }
    }
    for (int n : waypoints) {
      const Eigen::Vector3d p = position(n);
      if (!plan.points.empty()) {
        if ((p - plan.points.back()).head<2>().norm() < 1e-6) continue;
        plan.length += (p - plan.points.back()).head<2>().norm();
      }
      plan.points.push_back(p);
    }
    return plan;
  }

  const World& world_;
  Eigen::AlignedBox3d bounds_;
  std::vector<Level> levels_;
  SurveyPlanOptions o_;
  int nx_ = 0, ny_ = 0;
  std::vector<Ground> ground_;
  std::vector<int> first_;  // per cell, its first ground; ground_.size() after the last
  std::vector<bool> reached_;
  double coverage_ = 0.0;
};

Eigen::AlignedBox3d model_bounds(const renderer::Model& model) {
  Eigen::AlignedBox3d box;
  for (const renderer::Instance& inst : model.instances) {
    const Eigen::AlignedBox3f& b =
        model.primitives[static_cast<std::size_t>(inst.primitive)].bounds;
    if (b.isEmpty()) continue;
    for (int k = 0; k < 8; ++k) {
      const Eigen::Vector3f corner = b.corner(static_cast<Eigen::AlignedBox3f::CornerType>(k));
      const Eigen::Vector4f g = inst.world * Eigen::Vector4f(corner.x(), corner.y(), corner.z(), 1);
      box.extend(Eigen::Vector3d(g.x(), -g.z(), g.y()));  // glTF y up to storey's z up
    }
  }
  return box;
}

}  // namespace

std::optional<SurveyPlan> plan_survey(const script::Scene& scene, const renderer::Model& model,
                                      const SurveyPlanOptions& options,
                                      DiagnosticList& diagnostics) {
  const std::string world_file =
      scene.scripts().empty() ? std::string() : scene.scripts().front().string();
  std::vector<Level> levels;
  for (const script::Element& e : scene.elements())
    if (e.kind() == "level") levels.push_back({e.id(), e.value("z") ? e.value("z")->number : 0.0});
  if (levels.empty()) levels.push_back({std::string(script::kImplicitLevelId), 0.0});
  const Eigen::AlignedBox3d bounds = model_bounds(model);
  if (bounds.isEmpty()) {
    diagnostics.error({world_file, 0, 0}, "has nothing to drive on: the world is empty");
    return std::nullopt;
  }
  std::string why;
  const std::unique_ptr<World> world = World::create(model, &why, /*with_glass=*/true);
  if (!world) {
    diagnostics.error({world_file, 0, 0}, why);
    return std::nullopt;
  }
  Planner planner(*world, bounds, std::move(levels), options);
  // 64 M cells would take minutes and gigabytes: a world that large wants a coarser grid.
  if (static_cast<double>(planner.cells()) > 64e6) {
    diagnostics.error({world_file, 0, 0},
                      fmt::format("is {:.0f} x {:.0f} m: too large to plan at {:.2f} m cells",
                                  bounds.sizes().x(), bounds.sizes().y(), options.cell));
    return std::nullopt;
  }
  return planner.run(world_file, diagnostics);
}

std::optional<SurveyPlan> plan_survey_of_file(const std::filesystem::path& world,
                                              const SurveyPlanOptions& options,
                                              DiagnosticList& diagnostics) {
  std::optional<script::Scene> scene = script::load_scene(world, {}, diagnostics);
  if (!scene) return std::nullopt;
  std::optional<script::GltfAsset> asset = script::compile_scene(*scene, {}, diagnostics);
  if (!asset) return std::nullopt;
  std::optional<renderer::Model> model = renderer::load_model_from_memory(
      script::encode_glb(*asset), world.parent_path(), world.string(), {}, diagnostics);
  if (!model) return std::nullopt;
  return plan_survey(*scene, *model, options, diagnostics);
}

std::string format_survey_script(const SurveyPlan& plan, const std::string& world_reference,
                                 const std::string& name, std::optional<double> speed) {
  std::string levels;
  for (const std::string& l : plan.levels) levels += (levels.empty() ? "" : " > ") + l;
  std::string out = fmt::format(
      "# A survey of {} planned by `storey plan`: {} viewpoints, {:.0f} m, {:.0f}% of the floor "
      "seen,\n# the levels in turn: {}.\ninclude \"{}\"\n\nnavigate path {} level={}{} points=[\n",
      world_reference, plan.viewpoints, plan.length, 100.0 * plan.coverage, levels, world_reference,
      name, plan.level, speed ? fmt::format(" speed={:.2f}", *speed) : "");
  for (const Eigen::Vector3d& p : plan.points)
    out += fmt::format("  ({:.2f}, {:.2f}),\n", p.x(), p.y());
  out += "]\n";
  return out;
}

}  // namespace storey::sim
