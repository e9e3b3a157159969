#include "storey/core/occupancy_grid.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>

#include "storey/core/file_io.hpp"

namespace storey {
namespace {

namespace fs = std::filesystem;

// 181 readings over 180 degrees of a wall 2 m ahead (x = 2), seen from the origin.
LaserScan wall_scan() {
  LaserScan s;
  const int n = 180;
  for (int i = 0; i < n; ++i) {
    const double a = -1.5707963267948966 + i * 3.14159265358979 / n;
    s.ranges.push_back(std::abs(std::cos(a)) > 0.3 ? 2.0 / std::cos(a) : 0.0);
  }
  return s;
}

TEST(OccupancyGrid, RaysClearTheWayAndMarkTheirEnds) {
  OccupancyGrid g(0.05, {-1, -5}, 80, 200);
  for (int k = 0; k < 3; ++k) g.add_scan(wall_scan(), {0, 0, 0}, 30.0);
  const Eigen::Vector2i wall = g.cell({2.01, 0.0}), path = g.cell({1.0, 0.0}),
                        behind = g.cell({2.5, 0.0});
  EXPECT_GT(g.probability(wall.x(), wall.y()), 0.9);
  EXPECT_LT(g.probability(path.x(), path.y()), 0.3);
  EXPECT_EQ(g.log_odds(behind.x(), behind.y()), 0.0f);  // never seen
}

TEST(OccupancyGrid, MapServerFilesRoundTrip) {
  OccupancyGrid g(0.05, {-1, -5}, 80, 200);
  for (int k = 0; k < 3; ++k) g.add_scan(wall_scan(), {0, 0, 0}, 30.0);
  const fs::path dir = fs::temp_directory_path() / "storey_map_test";
  fs::create_directories(dir);
  std::string why;
  ASSERT_TRUE(write_map(g, dir / "level.yaml", &why)) << why;
  ASSERT_TRUE(fs::exists(dir / "level.pgm"));
  DiagnosticList d;
  std::optional<OccupancyGrid> back = read_map(dir / "level.yaml", d);
  ASSERT_TRUE(back) << d.to_string();
  EXPECT_EQ(back->width(), 80);
  EXPECT_EQ(back->height(), 200);
  EXPECT_NEAR(back->origin().y(), -5.0, 1e-9);
  const Eigen::Vector2i wall = g.cell({2.01, 0.0}), path = g.cell({1.0, 0.0});
  EXPECT_GT(back->log_odds(wall.x(), wall.y()), 0.0f);
  EXPECT_LT(back->log_odds(path.x(), path.y()), 0.0f);
  // The PGM is written top row first: the grid's last row is the image's first.
  const std::optional<std::string> pgm = read_file(dir / "level.pgm", &why);
  ASSERT_TRUE(pgm);
  EXPECT_EQ(pgm->substr(0, 2), "P5");
  ASSERT_TRUE(write_file_atomically(dir / "bad.yaml",
                                    "image: missing.pgm\nresolution: 0.05\n"
                                    "origin: [0, 0, 0]\n",
                                    &why));
  DiagnosticList bad;
  EXPECT_FALSE(read_map(dir / "bad.yaml", bad));
  EXPECT_NE(bad.to_string().find("missing.pgm: error:"), std::string::npos) << bad.to_string();
}

TEST(OccupancyGrid, TheIntelLogByOdometryMakesAMap) {
  const fs::path log = fs::path(STOREY_SHARED_DATA) / "carmen/intel-raw.clf";
  if (!fs::exists(log)) GTEST_SKIP() << log << " is missing (../shared/data is needed)";
  Dataset d;
  DiagnosticList diagnostics;
  ASSERT_TRUE(read_carmen_log(log, &d, diagnostics));
  std::vector<Pose2> poses;
  for (const LaserScan& s : d.laser) poses.push_back(s.laser);
  OccupancyGrid g = OccupancyGrid::covering(d.laser, poses, 0.05, 81.0);
  for (std::size_t k = 0; k < d.laser.size(); ++k) g.add_scan(d.laser[k], poses[k], 81.0);
  std::size_t occupied = 0;
  for (int r = 0; r < g.height(); ++r)
    for (int c = 0; c < g.width(); ++c) occupied += g.probability(c, r) > 0.65;
  EXPECT_GT(occupied, 1000u);
}

}  // namespace
}  // namespace storey
