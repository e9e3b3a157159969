#include "storey/core/statistics.hpp"

#include <gtest/gtest.h>

namespace storey {
namespace {

TEST(Statistics, TheMedianAveragesTheTwoMiddleSamplesOfAnEvenCount) {
  EXPECT_DOUBLE_EQ(median({5.0, 1.0, 3.0}), 3.0);
  EXPECT_DOUBLE_EQ(median({4.0, 1.0, 3.0, 2.0}), 2.5);
  EXPECT_DOUBLE_EQ(median({}), 0.0);
}

TEST(Statistics, AQuantileIsOneOfTheSamples) {
  const std::vector<double> v = {9.0, 1.0, 5.0, 3.0, 7.0, 2.0};
  EXPECT_DOUBLE_EQ(quantile(v, 0.0), 1.0);
  EXPECT_DOUBLE_EQ(quantile(v, 1.0), 9.0);
  EXPECT_DOUBLE_EQ(quantile(v, 0.5), 5.0);  // the upper of the two middle ones (3 and 5)
  EXPECT_DOUBLE_EQ(quantile(v, 0.2), 2.0);  // round(0.2 * 5) = 1
  EXPECT_DOUBLE_EQ(quantile({}, 0.5), 0.0);
}

}  // namespace
}  // namespace storey
