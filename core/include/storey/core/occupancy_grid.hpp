// An occupancy grid: log-odds per cell, filled by laser rays, read and written in the ROS
// map_server format (a PGM image and a YAML file), which slam_toolbox, Cartographer and GMapping
// maps also use.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "storey/core/dataset.hpp"
#include "storey/core/diagnostic.hpp"

namespace storey {

class OccupancyGrid {
 public:
  // Cell (0, 0) has its lower-left corner at origin (metres); x grows with the column, y with
  // the row (so the PGM, written top row first, shows y up).
  OccupancyGrid(double resolution, Eigen::Vector2d origin, int width, int height);

  double resolution() const { return resolution_; }
  const Eigen::Vector2d& origin() const { return origin_; }
  int width() const { return width_; }
  int height() const { return height_; }

  bool contains(int col, int row) const {
    return col >= 0 && row >= 0 && col < width_ && row < height_;
  }
  Eigen::Vector2i cell(const Eigen::Vector2d& p) const;
  Eigen::Vector2d centre(int col, int row) const;
  // Log-odds of occupancy; 0 is unknown.
  float log_odds(int col, int row) const {
    return log_odds_[static_cast<std::size_t>(row) * static_cast<std::size_t>(width_) +
                     static_cast<std::size_t>(col)];
  }
  void set_log_odds(int col, int row, float value) {
    log_odds_[static_cast<std::size_t>(row) * static_cast<std::size_t>(width_) +
              static_cast<std::size_t>(col)] = value;
  }
  double probability(int col, int row) const;

  // A laser ray from `from` to `to`: cells crossed become more likely free, the end cell more
  // likely occupied when `hit` (a reading below the maximum range). Cells outside are ignored.
  void add_ray(const Eigen::Vector2d& from, const Eigen::Vector2d& to, bool hit);
  // Every reading of a scan taken at the laser pose `laser` (readings of 0 are skipped; those at
  // or beyond max_range clear the cells up to max_range but mark nothing).
  void add_scan(const LaserScan& scan, const Pose2& laser, double max_range);

  // The grid that holds every scan of a trajectory (laser poses), with a margin.
  static OccupancyGrid covering(const std::vector<LaserScan>& scans,
                                const std::vector<Pose2>& poses, double resolution,
                                double max_range);

 private:
  double resolution_;
  Eigen::Vector2d origin_;
  int width_, height_;
  std::vector<float> log_odds_;
};

// map_server: NAME.yaml with "image: NAME.pgm", resolution, origin [x, y, yaw], negate,
// occupied_thresh and free_thresh; the PGM (P5) has 0 for occupied, 254 free, 205 unknown.
// Both files are written atomically.
bool write_map(const OccupancyGrid& grid, const std::filesystem::path& yaml, std::string* error);

// Limits on a map read (docs/semantics.md, "Limits on input").
struct MapReadOptions {
  // width x height of the image; a larger one is refused from its header, before its pixels are
  // read (a grid takes 4 bytes a pixel, so the default is at most about 400 MB)
  std::uint64_t max_pixels = 100'000'000;
};

// Reads a map_server map as map_server does: the image a PGM or PPM (P2, P3, P5, P6, 8 or 16
// bits), PNG, JPEG or BMP, colours averaged, with its mode (trinary, scale or raw), negate,
// occupied_thresh and free_thresh. Occupied cells get log-odds 2, free ones -2, unknown 0, and
// the scale and raw modes' values between them the log-odds of their probability.
std::optional<OccupancyGrid> read_map(const std::filesystem::path& yaml,
                                      DiagnosticList& diagnostics,
                                      const MapReadOptions& options = {});

// The same from the YAML's text (named `yaml` in diagnostics) and a reader of the image's bytes
// (given the image's path as the YAML names it, made relative to the YAML's folder).
using ReadBytes =
    std::function<std::optional<std::string>(const std::filesystem::path& path, std::string* why)>;
std::optional<OccupancyGrid> parse_map(const std::string& text, const std::filesystem::path& yaml,
                                       const ReadBytes& read_image, DiagnosticList& diagnostics,
                                       const MapReadOptions& options = {});

// The width and height a PNG, JPEG or BMP declares in its header, read before any pixel is
// decoded (so that a header claiming 10^10 pixels is refused without allocating them); false
// with *why when the bytes are none of these or the header is cut short.
bool image_header_size(const std::string& bytes, long long* width, long long* height,
                       std::string* why);

}  // namespace storey
