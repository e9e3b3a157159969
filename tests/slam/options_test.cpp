#include "storey/slam/options.hpp"

#include <gtest/gtest.h>

#include <filesystem>

#include "storey/core/file_io.hpp"

namespace storey::slam {
namespace {

namespace fs = std::filesystem;

fs::path write_yaml(const std::string& name, const std::string& text) {
  const fs::path dir = fs::temp_directory_path() / "storey_slam_options_test";
  fs::create_directories(dir);
  std::string why;
  EXPECT_TRUE(write_file_atomically(dir / name, text, &why)) << why;
  return dir / name;
}

TEST(SlamOptions, PrintedSettingsReadBackToTheSameValues) {
  Slam2dOptions changed;
  changed.local.scans_per_submap = 12;
  changed.local.search.angular_window = 0.4;
  changed.loop.require_free_space = false;
  changed.graph.loop_rotation_sigma = 0.02;
  const std::string text = format_slam_options(changed);
  Slam2dOptions read;
  DiagnosticList d;
  ASSERT_TRUE(read_slam_options(write_yaml("all.yaml", text), &read, d)) << d.to_string();
  EXPECT_EQ(read.local.scans_per_submap, 12);
  EXPECT_NEAR(read.local.search.angular_window, 0.4, 1e-6);
  EXPECT_FALSE(read.loop.require_free_space);
  EXPECT_NEAR(read.graph.loop_rotation_sigma, 0.02, 1e-6);
  EXPECT_EQ(format_slam_options(read), text);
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

}  // namespace
}  // namespace storey::slam
