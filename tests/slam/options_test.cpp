#include "storey/slam/options.hpp"

#include <gtest/gtest.h>

#include <filesystem>

#include "scratch_path.hpp"
#include "storey/core/file_io.hpp"

namespace storey::slam {
namespace {

namespace fs = std::filesystem;

fs::path write_yaml(const std::string& name, const std::string& text) {
  const fs::path dir = storey::scratch_path("storey_slam_options_test");
  fs::create_directories(dir);
  std::string why;
  EXPECT_TRUE(write_file_atomically(dir / name, text, &why)) << why;
  return dir / name;
}

// The test site's settings are an example of tuning (docs/slam.md): they read, and they change
// what the defaults would be.
TEST(SlamOptions, TheTestSitesTuningReadsAndDiffersFromTheDefaults) {
  MappingOptions tuned;
  DiagnosticList d;
  ASSERT_TRUE(read_mapping_options(
      fs::path(STOREY_SOURCE_DIR) / "examples" / "test-site" / "slam.yaml", &tuned, d))
      << d.to_string();
  EXPECT_FALSE(d.has_errors()) << d.to_string();
  const MappingOptions defaults;
  EXPECT_LT(tuned.slam.graph.submap_translation_sigma,
            defaults.slam.graph.submap_translation_sigma);
}

TEST(SlamOptions, PrintedSettingsReadBackToTheSameValues) {
  MappingOptions changed;
  changed.slam.local.scans_per_submap = 12;
  changed.slam.local.search.angular_window = 0.4;
  changed.slam.loop.require_free_space = false;
  changed.slam.graph.loop_rotation_sigma = 0.02;
  changed.transitions.pitch_threshold = 0.05;
  changed.levels.merge_distance = 0.04;
  changed.visual_odometry.max_features = 150;
  changed.map_resolution = 0.1;
  changed.imu_heading = false;
  const std::string text = format_mapping_options(changed);
  MappingOptions read;
  DiagnosticList d;
  ASSERT_TRUE(read_mapping_options(write_yaml("all.yaml", text), &read, d)) << d.to_string();
  EXPECT_EQ(read.slam.local.scans_per_submap, 12);
  EXPECT_NEAR(read.slam.local.search.angular_window, 0.4, 1e-6);
  EXPECT_FALSE(read.slam.loop.require_free_space);
  EXPECT_NEAR(read.slam.graph.loop_rotation_sigma, 0.02, 1e-6);
  EXPECT_NEAR(read.transitions.pitch_threshold, 0.05, 1e-6);
  EXPECT_DOUBLE_EQ(read.levels.merge_distance, 0.04);
  EXPECT_EQ(read.visual_odometry.max_features, 150);
  EXPECT_DOUBLE_EQ(read.map_resolution, 0.1);
  EXPECT_FALSE(read.imu_heading);
  EXPECT_EQ(format_mapping_options(read), text);
  // Every section is printed, each once.
  for (const char* section :
       {"filter:", "submaps:", "local_matching:", "loop_closure:", "pose_graph:", "transitions:",
        "levels:", "visual_odometry:", "mapping:"}) {
    const std::size_t at = text.find(std::string("\n") + section + "\n");
    EXPECT_NE(at, std::string::npos) << section;
    EXPECT_EQ(text.find(std::string("\n") + section + "\n", at + 1), std::string::npos) << section;
  }
}

TEST(SlamOptions, AFileNamesOnlyWhatItChanges) {
  Slam2dOptions o;
  DiagnosticList d;
  ASSERT_TRUE(
      read_slam_options(write_yaml("some.yaml", "loop_closure:\n  min_score: 0.6\n"), &o, d));
  EXPECT_DOUBLE_EQ(o.loop.search.min_score, 0.6);
  EXPECT_EQ(o.local.scans_per_submap, Slam2dOptions{}.local.scans_per_submap);
}

TEST(SlamOptions, UnknownNamesAndBadValuesHaveTheirLineAndColumn) {
  Slam2dOptions o;
  DiagnosticList d;
  EXPECT_FALSE(read_slam_options(
      write_yaml("bad.yaml",
                 "submaps:\n  scans_per_submap: 2.5\n  resolutoin: 0.05\nloop_closure:\n"
                 "  require_free_space: maybe\n  min_score: 2\n"),
      &o, d));
  const std::string text = d.to_string();
  EXPECT_NE(text.find("bad.yaml:2:21: error: 'submaps.scans_per_submap' must be a whole number"),
            std::string::npos)
      << text;
  EXPECT_NE(text.find("bad.yaml:3:3: error: unknown setting 'submaps.resolutoin'"),
            std::string::npos)
      << text;
  EXPECT_NE(text.find("bad.yaml:5:23: error: 'loop_closure.require_free_space' must be true or "
                      "false"),
            std::string::npos)
      << text;
  EXPECT_NE(text.find("bad.yaml:6:14: error: 'loop_closure.min_score' must be a number in 0 .. 1"),
            std::string::npos)
      << text;
  DiagnosticList d2;
  EXPECT_FALSE(read_slam_options("/nonexistent/slam.yaml", &o, d2));
  EXPECT_NE(d2.to_string().find("/nonexistent/slam.yaml: error: cannot open"), std::string::npos);
}

TEST(SlamOptions, TheBackEndIsANameOfTheKnownOnes) {
  MappingOptions o;
  DiagnosticList d;
  ASSERT_TRUE(read_mapping_options(write_yaml("grid.yaml", "mapping:\n  backend: grid\n"), &o, d))
      << d.to_string();
  EXPECT_EQ(o.backend, "grid");
  EXPECT_NE(format_mapping_options(o).find("\n  backend: grid  # "), std::string::npos);
  DiagnosticList bad;
  EXPECT_FALSE(read_mapping_options(write_yaml("backend.yaml", "mapping:\n  backend: orthoslam\n"),
                                    &o, bad));
  EXPECT_NE(bad.to_string().find("backend.yaml:2:12: error: 'mapping.backend' must be one of grid"),
            std::string::npos)
      << bad.to_string();
}

}  // namespace
}  // namespace storey::slam
