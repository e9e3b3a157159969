// Quantiles and medians (statistics.hpp).
#include "storey/core/statistics.hpp"

#include <algorithm>
#include <cstddef>

namespace storey {

double quantile(std::vector<double> samples, double q) {
  if (samples.empty()) return 0.0;
  const std::size_t k =
      std::min(samples.size() - 1,
               static_cast<std::size_t>(q * static_cast<double>(samples.size() - 1) + 0.5));
  std::nth_element(samples.begin(), samples.begin() + static_cast<std::ptrdiff_t>(k),
                   samples.end());
  return samples[k];
}

double median(std::vector<double> samples) {
  if (samples.empty()) return 0.0;
  const std::size_t mid = samples.size() / 2;
  std::nth_element(samples.begin(), samples.begin() + static_cast<std::ptrdiff_t>(mid),
                   samples.end());
  if (samples.size() % 2 == 1) return samples[mid];
  const double upper = samples[mid];
  return (upper +
          *std::max_element(samples.begin(), samples.begin() + static_cast<std::ptrdiff_t>(mid))) /
         2;
}

}  // namespace storey
