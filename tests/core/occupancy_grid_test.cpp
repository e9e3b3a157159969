#include "storey/core/occupancy_grid.hpp"

#include <gtest/gtest.h>

#include <sys/stat.h>

#include <cmath>
#include <filesystem>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "scratch_path.hpp"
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
  const fs::path dir = storey::scratch_path("storey_map_test");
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

// A map_server YAML read with its image given as bytes (parse_map), with the diagnostics.
std::optional<OccupancyGrid> parse(const std::string& yaml, const std::string& image,
                                   DiagnosticList& d, const MapReadOptions& options = {}) {
  return parse_map(
      yaml, "map.yaml",
      [&](const fs::path&, std::string*) { return std::optional<std::string>(image); }, d, options);
}

std::string encoded(const cv::Mat& image, const char* extension = ".png") {
  std::vector<unsigned char> bytes;
  EXPECT_TRUE(cv::imencode(extension, image, bytes));
  return {bytes.begin(), bytes.end()};
}

constexpr const char* kMapYaml = "image: map.png\nresolution: 0.1\norigin: [1, 2, 0]\n";

// One row of grey values: black (occupied), white (free), unknown grey, and two between.
cv::Mat grey_row() {
  cv::Mat row(1, 5, CV_8U);
  const unsigned char v[] = {0, 254, 205, 120, 60};
  for (int i = 0; i < 5; ++i) row.at<unsigned char>(0, i) = v[i];
  return row;
}

TEST(MapReader, ReadsAPngAsThePgmWithTheSameValues) {
  const cv::Mat row = grey_row();
  std::string pgm = "P5\n5 1\n255\n";
  for (int i = 0; i < 5; ++i) pgm += static_cast<char>(row.at<unsigned char>(0, i));
  cv::Mat colour;
  cv::cvtColor(row, colour, cv::COLOR_GRAY2BGR);
  DiagnosticList d;
  const std::optional<OccupancyGrid> a = parse(kMapYaml, pgm, d);
  const std::optional<OccupancyGrid> b = parse(kMapYaml, encoded(row), d);
  const std::optional<OccupancyGrid> c = parse(kMapYaml, encoded(colour), d);
  cv::Mat wide;
  row.convertTo(wide, CV_16U, 257.0);
  const std::optional<OccupancyGrid> e = parse(kMapYaml, encoded(wide), d);
  ASSERT_TRUE(a && b && c && e) << d.to_string();
  EXPECT_DOUBLE_EQ(b->resolution(), 0.1);
  EXPECT_DOUBLE_EQ(b->origin().y(), 2.0);
  const float expected[] = {2.0f, -2.0f, 0.0f, 0.0f, 2.0f};  // 60: (255-60)/255 > 0.65
  for (int i = 0; i < 5; ++i) {
    EXPECT_EQ(a->log_odds(i, 0), expected[i]) << i;
    EXPECT_EQ(b->log_odds(i, 0), expected[i]) << i;
    EXPECT_EQ(c->log_odds(i, 0), expected[i]) << i;
    EXPECT_EQ(e->log_odds(i, 0), expected[i]) << i;
  }
}

TEST(MapReader, ScaleRawNegateAndAlphaAsMapServer) {
  const cv::Mat row = grey_row();
  DiagnosticList d;
  // scale: 120 is occupancy 0.529, (0.529 - 0.196) / (0.65 - 0.196) of the way: value 72.
  const std::optional<OccupancyGrid> scale =
      parse(std::string(kMapYaml) + "mode: scale\n", encoded(row), d);
  ASSERT_TRUE(scale) << d.to_string();
  EXPECT_NEAR(scale->log_odds(3, 0), std::log(0.72 / 0.28), 1e-6);
  EXPECT_EQ(scale->log_odds(0, 0), 2.0f);
  // negate: black is free, white occupied.
  const std::optional<OccupancyGrid> negated =
      parse(std::string(kMapYaml) + "negate: 1\n", encoded(row), d);
  ASSERT_TRUE(negated) << d.to_string();
  EXPECT_EQ(negated->log_odds(0, 0), -2.0f);
  EXPECT_EQ(negated->log_odds(1, 0), 2.0f);
  // raw: the value itself, 0..100 a percentage, the rest unknown.
  cv::Mat raw(1, 3, CV_8U);
  raw.at<unsigned char>(0, 0) = 0;
  raw.at<unsigned char>(0, 1) = 100;
  raw.at<unsigned char>(0, 2) = 255;
  const std::optional<OccupancyGrid> r =
      parse(std::string(kMapYaml) + "mode: raw\n", encoded(raw), d);
  ASSERT_TRUE(r) << d.to_string();
  EXPECT_EQ(r->log_odds(0, 0), -2.0f);
  EXPECT_EQ(r->log_odds(1, 0), 2.0f);
  EXPECT_EQ(r->log_odds(2, 0), 0.0f);
  // alpha: in scale mode a transparent pixel between the thresholds is unknown; trinary mode
  // averages alpha in with the colours, as map_server does.
  cv::Mat rgba(1, 3, CV_8UC4, cv::Scalar(120, 120, 120, 0));
  rgba.at<cv::Vec4b>(0, 1) = cv::Vec4b(120, 120, 120, 255);
  rgba.at<cv::Vec4b>(0, 2) = cv::Vec4b(100, 100, 100, 0);
  const std::optional<OccupancyGrid> alpha =
      parse(std::string(kMapYaml) + "mode: scale\n", encoded(rgba), d);
  ASSERT_TRUE(alpha) << d.to_string();
  EXPECT_EQ(alpha->log_odds(0, 0), 0.0f);
  EXPECT_NEAR(alpha->log_odds(1, 0), std::log(0.72 / 0.28), 1e-6);
  EXPECT_EQ(alpha->log_odds(2, 0), 0.0f);
  const std::optional<OccupancyGrid> trinary = parse(kMapYaml, encoded(rgba), d);
  ASSERT_TRUE(trinary) << d.to_string();
  EXPECT_EQ(trinary->log_odds(0, 0), 0.0f);  // mean 90: occupancy 0.647, between
  EXPECT_EQ(trinary->log_odds(1, 0), 0.0f);  // mean 153.75: between
  EXPECT_EQ(trinary->log_odds(2, 0), 2.0f);  // mean 75: occupied
  EXPECT_FALSE(d.has_errors());
}

TEST(MapReader, APgmDeclaringMoreThanItsBytesIsRefusedBeforeAllocating) {
  DiagnosticList d;
  const std::string pgm = "P5\n20000 20000\n255\n" + std::string(1024, '\0');
  MapReadOptions big;
  big.max_pixels = 1ULL << 32;
  EXPECT_FALSE(parse(kMapYaml, pgm, d, big));
  EXPECT_NE(d.to_string().find("map.png: error: the image is truncated (20000 x 20000 pixels need "
                               "400000000 bytes of data, not 1024)"),
            std::string::npos)
      << d.to_string();
  DiagnosticList plain;
  EXPECT_FALSE(parse(kMapYaml, "P2\n3000 3000\n255\n0 0 0\n", plain));
  EXPECT_NE(plain.to_string().find("truncated"), std::string::npos) << plain.to_string();
}

TEST(MapReader, AnImageOverThePixelLimitIsRefusedFromItsHeader) {
  // A PNG header claiming 100000 x 100000 pixels, and nothing after it.
  std::string png = "\x89PNG\r\n\x1a\n";
  png += std::string("\0\0\0\x0dIHDR", 8);
  png += std::string("\x00\x01\x86\xa0\x00\x01\x86\xa0\x08\x00\x00\x00\x00", 13);
  DiagnosticList d;
  EXPECT_FALSE(parse(kMapYaml, png, d));
  EXPECT_EQ(d.to_string(),
            "map.png: error: the image declares 100000 x 100000 pixels, more than the limit of "
            "100000000 (storey extract's setting maps.max_megapixels)\n");
  // The limit is a setting: a 5-pixel image over a limit of 4.
  MapReadOptions small;
  small.max_pixels = 4;
  DiagnosticList s;
  EXPECT_FALSE(parse(kMapYaml, encoded(grey_row()), s, small));
  EXPECT_NE(s.to_string().find("5 x 1 pixels, more than the limit of 4"), std::string::npos)
      << s.to_string();
  // Garbage after a valid header is an error of ours, not OpenCV's text.
  DiagnosticList g;
  png.replace(16, 8, std::string("\0\0\0\x05\0\0\0\x01", 8));
  EXPECT_FALSE(parse(kMapYaml, png + "garbage", g));
  EXPECT_EQ(g.to_string(),
            "map.png: error: the image (5 x 1 pixels by its header) does not decode\n");
  DiagnosticList t;
  EXPECT_FALSE(parse(kMapYaml, "GIF89a....", t));
  EXPECT_NE(t.to_string().find("not an image"), std::string::npos) << t.to_string();
}

TEST(MapReader, EveryNumberIsCheckedAtItsLineAndColumn) {
  const std::string pgm = "P5\n1 1\n255\n\xfe";
  const auto error = [&](const std::string& yaml) {
    DiagnosticList d;
    EXPECT_FALSE(parse(yaml, pgm, d)) << yaml;
    return d.to_string();
  };
  EXPECT_EQ(error("image: m.pgm\nresolution: .inf\norigin: [0, 0, 0]\n"),
            "map.yaml:2:13: error: resolution must be a number in 0.0001 .. 100\n");
  EXPECT_EQ(error("image: m.pgm\nresolution: 0.05\norigin: [.nan, 0, 0]\n"),
            "map.yaml:3:10: error: origin's x must be a number in -3000 .. 3000\n");
  EXPECT_EQ(error("image: m.pgm\nresolution: 100\norigin: [2950, 0, 0]\n"),
            "map.yaml: error: the map reaches (3050.0, 100.0) m, more than 3000 m from its "
            "frame's origin\n");
  EXPECT_EQ(error("image: m.pgm\nresolution: 0.05\norigin: [0, 0, 0]\noccupied_thresh: 0.1\n"
                  "free_thresh: 0.6\n"),
            "map.yaml:5:14: error: free_thresh (0.6) must be below occupied_thresh (0.1)\n");
  EXPECT_EQ(error("image: m.pgm\nresolution: 0.05\norigin: [0, 0, 0]\nnegate: 2\n"),
            "map.yaml:4:9: error: negate must be 0 or 1\n");
  EXPECT_EQ(error("image: m.pgm\nresolution: 0.05\norigin: [0, 0, 0]\nmode: fancy\n"),
            "map.yaml:4:7: error: mode must be trinary, scale or raw\n");
  EXPECT_EQ(error("image: m.pgm\nresolution: 0.05\norigin: 3\n"),
            "map.yaml:3:9: error: origin must be [x, y, yaw]\n");
  EXPECT_EQ(error("- a list\n"),
            "map.yaml:1:1: error: a map needs image, resolution and origin [x, y, yaw]\n");
}

TEST(MapReader, AFifoIsRefusedNotWaitedOn) {
  const fs::path dir = storey::scratch_path("storey_map_fifo");
  fs::remove_all(dir);
  fs::create_directories(dir);
  ASSERT_EQ(mkfifo((dir / "map.pgm").c_str(), 0600), 0);
  ASSERT_EQ(mkfifo((dir / "fifo.yaml").c_str(), 0600), 0);
  std::string why;
  ASSERT_TRUE(write_file_atomically(dir / "map.yaml",
                                    "image: map.pgm\nresolution: 0.05\norigin: [0, 0, 0]\n", &why));
  DiagnosticList d;
  EXPECT_FALSE(read_map(dir / "map.yaml", d));
  EXPECT_FALSE(read_map(dir / "fifo.yaml", d));
  EXPECT_NE(d.to_string().find("map.pgm: error: is not a regular file"), std::string::npos)
      << d.to_string();
  EXPECT_NE(d.to_string().find("fifo.yaml: error: is not a regular file"), std::string::npos)
      << d.to_string();
  fs::remove_all(dir);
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
