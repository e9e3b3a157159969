// Level identity beyond height (issue 20): when the robot arrives on a level after a transition,
// the known levels within the height gate are candidates, and the first scan there is matched
// against each one's map. A level whose map the scan agrees with is the one entered; one whose
// map the scan contradicts (its walls where the map saw free space) is not, so that two levels a
// few centimetres apart with different layouts are not merged.
#pragma once

#include <optional>
#include <vector>

#include "storey/core/dataset.hpp"
#include "storey/core/occupancy_grid.hpp"
#include "storey/slam/rigid2.hpp"

namespace storey::slam {

struct LevelIdentityOptions {
  // The scan is placed about the predicted pose within these windows (0: level identity off,
  // height alone decides), on a grid of the map's cells and heading_step.
  double window = 0.4;              // m, each way
  double heading_window_deg = 8.0;  // each way
  double heading_step_deg = 1.0;
  // Shares of the scan's endpoints that fall on cells the map knows: at least `match` of them
  // on (or next to) an occupied cell is a match; at most `contradiction` is a different
  // layout. Either verdict needs `min_known` of the endpoints on known cells; otherwise
  // height decides.
  double match = 0.6;
  double contradiction = 0.25;
  double min_known = 0.4;
};

struct ScanAgreement {
  Rigid2 pose;                // the robot pose, within the windows, that agrees best
  std::size_t endpoints = 0;  // the scan's endpoints (readings within range)
  std::size_t known = 0;      // of them on a known cell (free or occupied) at `pose`
  std::size_t hits = 0;       // of them on or next to an occupied cell
  double agreement() const { return known ? static_cast<double>(hits) / known : 0.0; }
  double known_share() const { return endpoints ? static_cast<double>(known) / endpoints : 0.0; }
  bool matches(const LevelIdentityOptions& o) const {
    return known_share() >= o.min_known && agreement() >= o.match;
  }
  bool contradicts(const LevelIdentityOptions& o) const {
    return known_share() >= o.min_known && agreement() <= o.contradiction;
  }
};

// The scan (`max_range`: longer readings have no endpoint) placed about `predicted` (the robot's
// pose in the map's frame) against `map`: the pose with the most endpoints on or next to
// occupied cells, and how the scan agrees with the map there.
ScanAgreement scan_agreement(const OccupancyGrid& map, const LaserScan& scan,
                             const Rigid2& predicted, const Rigid2& laser_in_robot,
                             double max_range, const LevelIdentityOptions& options);

// Which of the candidate levels (the known levels within the height gate, nearest in height
// first) a transition entered, from the first scan's agreement with each one's map (nullopt:
// the level has no map yet, and no verdict). The nearest if it matches: a split level beside
// it sees into it through the opening between them, and may know the place better than its
// own map does; else, of the others that match, the one whose map explains most of the scan's
// endpoints; a new level when every mapped candidate contradicts the scan; else the height
// decides (the nearest), and where two or more candidates have maps that is `undecided`: the
// scan told none of them apart.
struct LevelDecision {
  enum class Kind { kHeight, kScanAgreed, kRecognised, kToldApart, kUndecided };
  Kind kind = Kind::kHeight;
  std::size_t candidate = 0;  // the level entered, as an index into the candidates (not kToldApart)
};
LevelDecision decide_level(const std::vector<std::optional<ScanAgreement>>& candidates,
                           const LevelIdentityOptions& options);

}  // namespace storey::slam
