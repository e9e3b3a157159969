#include "storey/core/level_maps.hpp"

#include <gtest/gtest.h>

#include <filesystem>

#include "scratch_path.hpp"
#include "storey/core/file_io.hpp"

namespace storey {
namespace {

namespace fs = std::filesystem;

TEST(LevelMaps, WrittenMapsReadBack) {
  const fs::path dir = storey::scratch_path("storey_level_maps_test");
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
  const fs::path other = storey::scratch_path("storey_level_maps_other");
  fs::create_directories(other);
  std::FILE* f = std::fopen((other / "mine.txt").c_str(), "w");
  std::fclose(f);
  DiagnosticList d2;
  EXPECT_FALSE(write_multi_level_map(map, other, d2));
  EXPECT_TRUE(fs::exists(other / "mine.txt"));
}

// A maps directory whose levels.yaml is `levels`, with one good map level_0.yaml beside it.
std::string read_error(const std::string& name, const std::string& levels) {
  const fs::path dir = storey::scratch_path("storey_level_maps_" + name);
  fs::remove_all(dir);
  fs::create_directories(dir);
  std::string why;
  EXPECT_TRUE(write_file_atomically(dir / "levels.yaml", levels, &why));
  EXPECT_TRUE(write_map(OccupancyGrid(0.05, {0, 0}, 4, 4), dir / "level_0.yaml", &why));
  EXPECT_TRUE(write_file_atomically(dir / "trajectory.txt", "0 0 0 0 0\n", &why));
  DiagnosticList d;
  EXPECT_FALSE(read_multi_level_map(dir, d)) << levels;
  std::string text = d.to_string();
  for (std::size_t at; (at = text.find(dir.string() + "/")) != std::string::npos;)
    text.erase(at, dir.string().size() + 1);
  fs::remove_all(dir);
  return text;
}

constexpr const char* kLevel =
    "  - id: \"0\"\n    z: 0\n    transform: {dx: 0, dy: 0, dz: 0, dtheta: 0}\n"
    "    map: level_0.yaml\n    scans: 1\n";

TEST(LevelMaps, ADuplicatedLevelIdIsAnErrorAtIt) {
  EXPECT_EQ(read_error("twice", std::string("levels:\n") + kLevel + kLevel),
            "levels.yaml:7:9: error: level '0' is listed twice\n");
}

TEST(LevelMaps, NumbersMustBeFiniteAndIdsPlain) {
  std::string level = kLevel;
  level.replace(level.find("z: 0"), 4, "z: .nan");
  EXPECT_EQ(read_error("nan", "levels:\n" + level),
            "levels.yaml:3:8: error: a level's z must be a number in -3000 .. 3000\n");
  level = kLevel;
  level.replace(level.find("dtheta: 0"), 9, "dtheta: .inf");
  EXPECT_EQ(read_error("inf", "levels:\n" + level),
            "levels.yaml:4:46: error: a level's dtheta must be a number in -1000 .. 1000\n");
  level = kLevel;
  level.replace(level.find("\"0\""), 3, "\"a b\"");
  EXPECT_EQ(read_error("id", "levels:\n" + level),
            "levels.yaml:2:9: error: a level's id must be 1 to 64 letters, digits or '_'\n");
  EXPECT_EQ(read_error("list", "levels: 3\n"),
            "levels.yaml:1:9: error: expected levels: a list of {id, z, transform, map, scans}\n");
}

TEST(LevelMaps, AMapOutsideTheDirectoryIsRefused) {
  for (const char* name : {"../level_0.yaml", "/etc/passwd"}) {
    std::string level = kLevel;
    level.replace(level.find("level_0.yaml"), 12, name);
    EXPECT_EQ(read_error("outside", "levels:\n" + level),
              "levels.yaml:5:10: error: a level's map must be a file in the maps directory "
              "(level_ID.yaml)\n");
  }
}

TEST(LevelMaps, AHugeLevelCountIsRefusedBeforeReadingMaps) {
  std::string levels = "levels:\n";
  for (int i = 0; i < 1001; ++i) levels += "  - {}\n";
  EXPECT_EQ(read_error("many", levels),
            "levels.yaml:2:3: error: 1001 levels, more than the limit of 1000\n");
}

}  // namespace
}  // namespace storey
