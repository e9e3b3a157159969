#include "storey/core/time_series.hpp"

#include <gtest/gtest.h>

#include "storey/core/dataset.hpp"

namespace storey {
namespace {

std::vector<ImuReading> readings_at(std::initializer_list<double> times) {
  std::vector<ImuReading> out;
  for (double t : times) {
    ImuReading r;
    r.timestamp = t;
    r.pitch = 10.0 * t;
    out.push_back(r);
  }
  return out;
}

TEST(TimeSeries, FirstAtOrAfterIsTheLowerBoundByTime) {
  const std::vector<ImuReading> imu = readings_at({1.0, 2.0, 2.0, 3.0});
  EXPECT_EQ(first_at_or_after(imu, 0.5), 0u);
  EXPECT_EQ(first_at_or_after(imu, 2.0), 1u);
  EXPECT_EQ(first_at_or_after(imu, 2.5), 3u);
  EXPECT_EQ(first_at_or_after(imu, 3.5), 4u);  // past the end
}

TEST(TimeSeries, TheNearestReadingAndOfTwoAsNearTheLater) {
  const std::vector<ImuReading> imu = readings_at({1.0, 2.0, 3.0});
  EXPECT_EQ(nearest_index(imu, -5.0), 0u);
  EXPECT_EQ(nearest_index(imu, 1.4), 0u);
  EXPECT_EQ(nearest_index(imu, 1.5), 1u);  // a tie: the later
  EXPECT_EQ(nearest_index(imu, 1.5, Tie::kEarlier), 0u);
  EXPECT_EQ(nearest_index(imu, 1.4, Tie::kEarlier), 0u);
  EXPECT_EQ(nearest_index(imu, 1.6, Tie::kEarlier), 1u);
  EXPECT_EQ(nearest_index(imu, 2.6), 2u);
  EXPECT_EQ(nearest_index(imu, 9.0), 2u);
  ASSERT_NE(nearest_reading(imu, 2.2), nullptr);
  EXPECT_DOUBLE_EQ(nearest_reading(imu, 2.2)->pitch, 20.0);
  EXPECT_EQ(nearest_reading(std::vector<ImuReading>{}, 1.0), nullptr);
}

}  // namespace
}  // namespace storey
