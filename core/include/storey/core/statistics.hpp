// Robust statistics of samples, shared by the stages that measure: quantiles and medians.
#pragma once

#include <vector>

namespace storey {

// The q-quantile (0 <= q <= 1) of the samples: the one at round(q (n - 1)) in sorted order, so
// always one of them; 0 for none.
double quantile(std::vector<double> samples, double q);

// The median: the middle sample, or the mean of the two middle ones for an even count; 0 for
// none. (quantile(samples, 0.5) is the upper of the two instead.)
double median(std::vector<double> samples);

}  // namespace storey
