#include "storey/core/trajectory.hpp"

#include <gtest/gtest.h>

#include <filesystem>

#include "scratch_path.hpp"
#include "storey/core/file_io.hpp"

namespace storey {
namespace {

namespace fs = std::filesystem;

TEST(Trajectory, AWrittenTrajectoryReadsBack) {
  const fs::path file = storey::scratch_path("storey_trajectory_test.txt");
  const std::vector<TimedPose> trajectory = {{0.5, {1.0, 2.0, 0.25}}, {1.5, {-1.0, 0.5, -3.0}}};
  std::string why;
  ASSERT_TRUE(write_file_atomically(file, format_trajectory_2d(trajectory), &why)) << why;
  std::vector<TimedPose> read;
  DiagnosticList d;
  ASSERT_TRUE(read_trajectory_2d(file, &read, d)) << d.to_string();
  ASSERT_EQ(read.size(), 2u);
  EXPECT_DOUBLE_EQ(read[1].timestamp, 1.5);
  EXPECT_DOUBLE_EQ(read[1].pose.y, 0.5);
  EXPECT_DOUBLE_EQ(read[1].pose.theta, -3.0);
}

TEST(Trajectory, ALineShortOfNumbersIsAnErrorAtItsLine) {
  const fs::path file = storey::scratch_path("storey_trajectory_bad.txt");
  std::string why;
  ASSERT_TRUE(write_file_atomically(file, "# t x y theta\n0 1 2 3\n1 2 nan 3\n", &why)) << why;
  std::vector<TimedPose> read;
  DiagnosticList d;
  EXPECT_FALSE(read_trajectory_2d(file, &read, d));
  EXPECT_NE(d.to_string().find(file.string() + ":3:1: error: expected 'timestamp x y theta'"),
            std::string::npos)
      << d.to_string();
}

}  // namespace
}  // namespace storey
