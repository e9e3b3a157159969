#include "storey/semantics/options.hpp"

#include <gtest/gtest.h>

#include <filesystem>

#include "scratch_path.hpp"
#include "storey/core/file_io.hpp"

namespace storey::semantics {
namespace {

namespace fs = std::filesystem;

fs::path write_yaml(const std::string& name, const std::string& text) {
  const fs::path dir = storey::scratch_path("storey_semantics_options_test");
  fs::create_directories(dir);
  std::string why;
  EXPECT_TRUE(write_file_atomically(dir / name, text, &why)) << why;
  return dir / name;
}

TEST(ExtractionOptions, PrintedSettingsReadBackToTheSameValues) {
  ExtractionOptions changed;
  changed.walls.min_segment_length = 0.7;
  changed.floors.min_area = 2.5;
  changed.flights.min_frames = 5;
  changed.flights.max_ramp_slope_deg = 15.0;
  changed.flights.fusion.stay = 0.9;
  changed.flights.fusion.place = false;
  changed.flights.fusion.view.far = 3.0;
  const std::string text = format_extraction_options(changed);
  ExtractionOptions read;
  DiagnosticList d;
  ASSERT_TRUE(read_extraction_options(write_yaml("all.yaml", text), &read, d)) << d.to_string();
  EXPECT_DOUBLE_EQ(read.walls.min_segment_length, 0.7);
  EXPECT_DOUBLE_EQ(read.floors.min_area, 2.5);
  EXPECT_EQ(read.flights.min_frames, 5);
  EXPECT_DOUBLE_EQ(read.flights.max_ramp_slope_deg, 15.0);
  EXPECT_DOUBLE_EQ(read.flights.fusion.stay, 0.9);
  EXPECT_FALSE(read.flights.fusion.place);
  EXPECT_DOUBLE_EQ(read.flights.fusion.view.far, 3.0);
  EXPECT_EQ(format_extraction_options(read), text);
  for (const char* section : {"walls:", "floors:", "obstacles:", "flights:", "fusion:"})
    EXPECT_NE(text.find(std::string("\n") + section + "\n"), std::string::npos) << section;
}

TEST(ExtractionOptions, BadValuesHaveTheirLineAndColumnAndNothingIsChanged) {
  ExtractionOptions o;
  DiagnosticList d;
  EXPECT_FALSE(read_extraction_options(
      write_yaml("bad.yaml", "flights:\n  min_frames: 2.5\nfusion:\n  stay: 2\n  plcae: true\n"),
      &o, d));
  const std::string text = d.to_string();
  EXPECT_NE(text.find("bad.yaml:2:15: error: 'flights.min_frames' must be a whole number"),
            std::string::npos)
      << text;
  EXPECT_NE(text.find("bad.yaml:4:9: error: 'fusion.stay' must be a number in 0 .. 1"),
            std::string::npos)
      << text;
  EXPECT_NE(text.find("bad.yaml:5:3: error: unknown setting 'fusion.plcae'"), std::string::npos)
      << text;
  EXPECT_EQ(o.flights.min_frames, FlightOptions{}.min_frames);
  DiagnosticList view;
  EXPECT_FALSE(read_extraction_options(
      write_yaml("view.yaml", "fusion:\n  view_near: 3\n  view_far: 2\n"), &o, view));
  EXPECT_NE(view.to_string().find("fusion.view_near must not exceed view_far"), std::string::npos);
}

}  // namespace
}  // namespace storey::semantics
