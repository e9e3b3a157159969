// The measuring steps of stairs (flight_steps.hpp).
#include "flight_steps.hpp"

#include <algorithm>
#include <cmath>

namespace storey::semantics::detail {

bool fit_edges(const std::vector<std::pair<double, double>>& edges, double* tread, double* u0) {
  const auto fit = [&](const std::vector<std::pair<double, double>>& e) {
    if (e.size() < 2) return false;
    double mn = 0, mu = 0;
    for (const auto& [n, u] : e) mn += n, mu += u;
    mn /= static_cast<double>(e.size()), mu /= static_cast<double>(e.size());
    double snn = 0, snu = 0;
    for (const auto& [n, u] : e) snn += (n - mn) * (n - mn), snu += (n - mn) * (u - mu);
    if (snn <= 0.0) return false;
    *tread = snu / snn;
    *u0 = mu - *tread * mn;
    return true;
  };
  std::vector<std::pair<double, double>> best;
  double best_distance = 0.0;
  for (std::size_t i = 0; i < edges.size(); ++i)
    for (std::size_t j = i + 1; j < edges.size(); ++j) {
      const double dn = edges[j].first - edges[i].first;
      if (dn == 0.0) continue;
      const double t = (edges[j].second - edges[i].second) / dn;
      const double tolerance = std::max(0.04, std::abs(t) / 6.0);
      std::vector<std::pair<double, double>> in;
      double distance = 0.0;
      for (const auto& e : edges) {
        const double d = std::abs(e.second - edges[i].second - (e.first - edges[i].first) * t);
        if (d <= tolerance) in.push_back(e), distance += d;
      }
      if (in.size() > best.size() || (in.size() == best.size() && distance < best_distance))
        best = std::move(in), best_distance = distance;
    }
  return fit(best);
}

std::vector<HeightPeak> height_peaks(const std::vector<FlightPoint>& points, double lo, double hi) {
  constexpr double kBin = 0.01;
  const double start = lo - 0.05;
  const int bins = static_cast<int>(std::ceil((hi - start) / kBin)) + 3;
  if (hi <= lo) return {};
  std::vector<int> count(static_cast<std::size_t>(bins), 0);
  std::vector<double> sum(static_cast<std::size_t>(bins), 0.0);
  for (const FlightPoint& p : points) {
    const int b = static_cast<int>(std::floor((p.z - start) / kBin));
    if (b < 0 || b >= bins) continue;
    ++count[static_cast<std::size_t>(b)];
    sum[static_cast<std::size_t>(b)] += p.z;
  }
  const auto at = [&](int b) {
    return b < 0 || b >= bins ? 0 : count[static_cast<std::size_t>(b)];
  };
  std::vector<double> smooth(static_cast<std::size_t>(bins), 0.0);
  for (int b = 0; b < bins; ++b)
    smooth[static_cast<std::size_t>(b)] =
        (at(b - 2) + 2.0 * at(b - 1) + 3.0 * at(b) + 2.0 * at(b + 1) + at(b + 2)) / 9.0;
  // The strongest peak at or above `lo` sets the floor of what counts (not the floor's own).
  const int first = static_cast<int>(std::floor((lo - start) / kBin));
  const double top = *std::max_element(smooth.begin() + first, smooth.end());
  std::vector<int> candidates;
  for (int b = 1; b + 1 < bins; ++b) {
    const double c = smooth[static_cast<std::size_t>(b)];
    if (c >= std::max(10.0, top / 20.0) && c >= smooth[static_cast<std::size_t>(b - 1)] &&
        c > smooth[static_cast<std::size_t>(b + 1)])
      candidates.push_back(b);
  }
  std::stable_sort(candidates.begin(), candidates.end(), [&](int x, int y) {
    return smooth[static_cast<std::size_t>(x)] > smooth[static_cast<std::size_t>(y)];
  });
  std::vector<HeightPeak> peaks;
  std::vector<int> kept;
  for (int b : candidates) {
    if (std::any_of(kept.begin(), kept.end(), [&](int k) { return std::abs(k - b) * kBin < 0.05; }))
      continue;
    kept.push_back(b);
    double s = 0.0;
    int n = 0;
    for (int k = b - 1; k <= b + 1; ++k)
      if (k >= 0 && k < bins) s += sum[static_cast<std::size_t>(k)], n += at(k);
    if (n == 0 || s / n < lo || s / n > hi) continue;
    peaks.push_back({s / n, n});
  }
  std::sort(peaks.begin(), peaks.end(),
            [](const HeightPeak& x, const HeightPeak& y) { return x.height < y.height; });
  return peaks;
}

Ladder riser_ladder(const std::vector<double>& peaks, double min_rise, double max_rise) {
  Ladder best;
  double best_height = 0.0;
  for (double h : peaks)
    for (int n = 1; n <= 10; ++n) {
      double r = h / n;
      if (r < min_rise || r > max_rise) continue;
      int rungs = 0, tread = 1;
      double snh = 0.0, snn = 0.0;
      for (;; ++tread) {
        const double want = tread * r;
        const auto near = std::min_element(peaks.begin(), peaks.end(), [&](double x, double y) {
          return std::abs(x - want) < std::abs(y - want);
        });
        if (std::abs(*near - want) >= 0.2 * r) {
          if (tread == 1) continue;  // the first tread down, hidden behind the edge above it
          break;
        }
        ++rungs;
        snh += tread * *near, snn += double(tread) * tread;
        r = snh / snn;
      }
      const double top = (tread - 1) * r;
      if (rungs > best.rungs || (rungs == best.rungs && rungs > 0 && top > best_height))
        best = {r, rungs}, best_height = top;
    }
  return best;
}

}  // namespace storey::semantics::detail
