// The measuring steps of stairs that have logic of their own (private to semantics, tested in
// tests/semantics/flights_test.cpp): the treads' heights, the ladder of risers, the edges' line.
#pragma once

#include <cstddef>
#include <utility>
#include <vector>

namespace storey::semantics::detail {

// A point in a flight's frame: u up along it from the robot's first position, v across, z up
// from the level the robot stood on.
struct FlightPoint {
  double u, v, z;
  std::size_t frame;
};

// The line edge = u0 + n * tread through (n, edge) pairs: of the lines through two of them,
// the one most pairs lie within max(4 cm, a sixth of a tread) of (the smaller sum of their
// distances on a tie), then the least squares of those (a landing's far end, a floor's, an
// edge hidden from the camera fall off); false without two different n.
bool fit_edges(const std::vector<std::pair<double, double>>& edges, double* tread, double* u0);

// The heights at which many points lie (treads and landings), lowest first: the peaks of a
// 1 cm histogram smoothed over 5 cm, the strongest kept where two are within 5 cm, each the
// mean height of the points within 1.5 cm of it. Peaks below `lo` (the floor's own spread) are
// not kept.
struct HeightPeak {
  double height = 0.0;
  int points = 0;
};
std::vector<HeightPeak> height_peaks(const std::vector<FlightPoint>& points, double lo, double hi);

// The treads as a ladder: the rise (within [min_rise, max_rise]) whose multiples 1, 2, 3 ...
// the peaks hold the furthest without a gap but for the first (twice the rise skips every
// other tread, half of it finds none at its first two), then the highest, each next one looked for
// where the least-squares rise of those found so far puts it (within a fifth of a riser).
// Candidates: each peak's height over 1 to 10. rungs 0: no peak at any first tread.
struct Ladder {
  double rise = 0.0;
  int rungs = 0;
};
Ladder riser_ladder(const std::vector<double>& peaks, double min_rise, double max_rise);

}  // namespace storey::semantics::detail
