#include "storey/core/level_maps.hpp"

#include <gtest/gtest.h>

#include <filesystem>

namespace storey {
namespace {

namespace fs = std::filesystem;

TEST(LevelMaps, WrittenMapsReadBack) {
  const fs::path dir = fs::temp_directory_path() / "storey_level_maps_test";
  fs::remove_all(dir);
  MultiLevelMap map;
  for (int i = 0; i < 2; ++i) {
    LevelMap l;
    l.id = std::to_string(i);
    l.z = 3.0 * i;
    l.transform = {0.5 * i, -0.25 * i, 3.0 * i, 0.1 * i};
    l.grid = OccupancyGrid(0.05, {-1.0, -2.0}, 40, 60);
    l.grid.add_ray({0.0, 0.0}, {0.9, 0.5}, true);
    map.levels.push_back(l);
  }
  for (int k = 0; k < 6; ++k) {
    map.trajectory.push_back({10.0 + k, {0.1 * k, 0.0, 0.01 * k}});
    map.level_of.push_back(k < 4 ? 0 : 1);
  }
  DiagnosticList d;
  ASSERT_TRUE(write_multi_level_map(map, dir, d)) << d.to_string();
  const std::optional<MultiLevelMap> back = read_multi_level_map(dir, d);
  ASSERT_TRUE(back) << d.to_string();
  ASSERT_EQ(back->levels.size(), 2u);
  EXPECT_EQ(back->levels[1].id, "1");
  EXPECT_DOUBLE_EQ(back->levels[1].z, 3.0);
  EXPECT_DOUBLE_EQ(back->levels[1].transform.dtheta, 0.1);
  EXPECT_EQ(back->levels[0].scans, 4u);
  EXPECT_EQ(back->levels[1].scans, 2u);
  EXPECT_EQ(back->levels[0].grid.width(), 40);
  const Eigen::Vector2i hit = back->levels[0].grid.cell({0.9, 0.5});
  EXPECT_GT(back->levels[0].grid.log_odds(hit.x(), hit.y()), 0.0f);
  ASSERT_EQ(back->trajectory.size(), 6u);
  EXPECT_EQ(back->level_of[5], 1u);
  EXPECT_DOUBLE_EQ(back->trajectory[3].pose.x, 0.3);
  EXPECT_TRUE(fs::exists(dir / "level_1_trajectory.png"));
  // A directory that is not a map is never replaced.
  const fs::path other = fs::temp_directory_path() / "storey_level_maps_other";
  fs::create_directories(other);
  std::FILE* f = std::fopen((other / "mine.txt").c_str(), "w");
  std::fclose(f);
  DiagnosticList d2;
  EXPECT_FALSE(write_multi_level_map(map, other, d2));
  EXPECT_TRUE(fs::exists(other / "mine.txt"));
}

}  // namespace
}  // namespace storey
