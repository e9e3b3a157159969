#include "storey/core/occupancy_grid.hpp"

#include <fmt/format.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <sstream>

#include "storey/core/file_io.hpp"
#include "storey/core/yaml_file.hpp"

namespace storey {
namespace {

constexpr float kFree = -0.4f, kOccupied = 0.85f, kClamp = 8.0f;
constexpr double kOccupiedThreshold = 0.65, kFreeThreshold = 0.196;

}  // namespace

OccupancyGrid::OccupancyGrid(double resolution, Eigen::Vector2d origin, int width, int height)
    : resolution_(resolution),
      origin_(origin),
      width_(std::max(width, 1)),
      height_(std::max(height, 1)),
      log_odds_(static_cast<std::size_t>(width_) * static_cast<std::size_t>(height_), 0.0f) {}

Eigen::Vector2i OccupancyGrid::cell(const Eigen::Vector2d& p) const {
  return {static_cast<int>(std::floor((p.x() - origin_.x()) / resolution_)),
          static_cast<int>(std::floor((p.y() - origin_.y()) / resolution_))};
}

Eigen::Vector2d OccupancyGrid::centre(int col, int row) const {
  return origin_ + resolution_ * Eigen::Vector2d(col + 0.5, row + 0.5);
}

double OccupancyGrid::probability(int col, int row) const {
  return 1.0 - 1.0 / (1.0 + std::exp(static_cast<double>(log_odds(col, row))));
}

void OccupancyGrid::add_ray(const Eigen::Vector2d& from, const Eigen::Vector2d& to, bool hit) {
  // Bresenham between the two cells.
  const Eigen::Vector2i a = cell(from), b = cell(to);
  int x = a.x(), y = a.y();
  const int dx = std::abs(b.x() - x), dy = -std::abs(b.y() - y);
  const int sx = x < b.x() ? 1 : -1, sy = y < b.y() ? 1 : -1;
  int err = dx + dy;
  while (x != b.x() || y != b.y()) {
    if (contains(x, y)) set_log_odds(x, y, std::max(log_odds(x, y) + kFree, -kClamp));
    const int e2 = 2 * err;
    if (e2 >= dy) {
      err += dy;
      x += sx;
    }
    if (e2 <= dx) {
      err += dx;
      y += sy;
    }
  }
  if (contains(x, y))
    set_log_odds(x, y,
                 hit ? std::min(log_odds(x, y) + kOccupied, kClamp)
                     : std::max(log_odds(x, y) + kFree, -kClamp));
}

void OccupancyGrid::add_scan(const LaserScan& scan, const Pose2& laser, double max_range) {
  const Eigen::Vector2d from(laser.x, laser.y);
  for (std::size_t i = 0; i < scan.ranges.size(); ++i) {
    const double r = scan.ranges[i];
    if (!(r > 0.0)) continue;
    const bool hit = r < max_range;
    const double range = std::min(r, max_range);
    const double a = laser.theta + scan.angle(i);
    add_ray(from, from + range * Eigen::Vector2d(std::cos(a), std::sin(a)), hit);
  }
}

OccupancyGrid OccupancyGrid::covering(const std::vector<LaserScan>& scans,
                                      const std::vector<Pose2>& poses, double resolution,
                                      double max_range) {
  Eigen::AlignedBox2d box;
  for (std::size_t k = 0; k < scans.size() && k < poses.size(); ++k) {
    const Pose2& p = poses[k];
    box.extend(Eigen::Vector2d(p.x, p.y));
    for (std::size_t i = 0; i < scans[k].ranges.size(); ++i) {
      const double r = scans[k].ranges[i];
      if (!(r > 0.0) || r >= max_range) continue;
      const double a = p.theta + scans[k].angle(i);
      box.extend(Eigen::Vector2d(p.x + r * std::cos(a), p.y + r * std::sin(a)));
    }
  }
  if (box.isEmpty()) box = Eigen::AlignedBox2d(Eigen::Vector2d(-1, -1), Eigen::Vector2d(1, 1));
  const Eigen::Vector2d margin(1.0, 1.0);
  const Eigen::Vector2d origin = box.min() - margin;
  const Eigen::Vector2d size = box.sizes() + 2 * margin;
  return OccupancyGrid(resolution, origin, static_cast<int>(std::ceil(size.x() / resolution)),
                       static_cast<int>(std::ceil(size.y() / resolution)));
}

bool write_map(const OccupancyGrid& grid, const std::filesystem::path& yaml, std::string* error) {
  std::filesystem::path pgm = yaml;
  pgm.replace_extension(".pgm");
  std::string image =
      fmt::format("P5\n# storey occupancy grid\n{} {}\n255\n", grid.width(), grid.height());
  const std::size_t header = image.size();
  image.resize(header +
               static_cast<std::size_t>(grid.width()) * static_cast<std::size_t>(grid.height()));
  for (int row = 0; row < grid.height(); ++row)
    for (int col = 0; col < grid.width(); ++col) {
      const double p = grid.log_odds(col, row) == 0.0f ? 0.5 : grid.probability(col, row);
      const unsigned char value = p > kOccupiedThreshold ? 0 : p < kFreeThreshold ? 254 : 205;
      image[header +
            static_cast<std::size_t>(grid.height() - 1 - row) *
                static_cast<std::size_t>(grid.width()) +
            static_cast<std::size_t>(col)] = static_cast<char>(value);
    }
  const std::string text = fmt::format(
      "image: {}\nresolution: {:.6f}\norigin: [{:.6f}, {:.6f}, 0.0]\nnegate: 0\n"
      "occupied_thresh: {}\nfree_thresh: {}\n",
      pgm.filename().string(), grid.resolution(), grid.origin().x(), grid.origin().y(),
      kOccupiedThreshold, kFreeThreshold);
  return write_file_atomically(pgm, image, error) && write_file_atomically(yaml, text, error);
}

std::optional<OccupancyGrid> read_map(const std::filesystem::path& yaml,
                                      DiagnosticList& diagnostics) {
  const std::optional<YAML::Node> loaded =
      detail::load_yaml(yaml, diagnostics, "cannot open: No such file or directory");
  if (!loaded) return std::nullopt;
  const YAML::Node& root = *loaded;
  double resolution = 0, ox = 0, oy = 0, occupied = kOccupiedThreshold, free = kFreeThreshold;
  std::string image;
  int negate = 0;
  try {
    image = root["image"].as<std::string>();
    resolution = root["resolution"].as<double>();
    ox = root["origin"][0].as<double>();
    oy = root["origin"][1].as<double>();
    negate = root["negate"].as<int>(0);
    occupied = root["occupied_thresh"].as<double>(occupied);
    free = root["free_thresh"].as<double>(free);
  } catch (const YAML::Exception&) {
    diagnostics.error({yaml.string(), 0, 0},
                      "a map needs image, resolution and origin [x, y, yaw]");
    return std::nullopt;
  }
  if (!(resolution > 0)) {
    diagnostics.error({yaml.string(), 0, 0}, "resolution must be positive");
    return std::nullopt;
  }
  std::filesystem::path pgm = image;
  if (pgm.is_relative()) pgm = yaml.parent_path() / pgm;
  std::string why;
  const std::optional<std::string> bytes = read_file(pgm, &why);
  if (!bytes) {
    diagnostics.error({pgm.string(), 0, 0}, why);
    return std::nullopt;
  }
  // Header: magic, width, height, maxval, with '#' comments between.
  std::istringstream in(*bytes);
  std::string magic;
  in >> magic;
  auto next_number = [&](int* value) {
    while (in >> std::ws && in.peek() == '#') {
      std::string comment;
      std::getline(in, comment);
    }
    return static_cast<bool>(in >> *value);
  };
  int width = 0, height = 0, maxval = 0;
  if ((magic != "P5" && magic != "P2") || !next_number(&width) || !next_number(&height) ||
      !next_number(&maxval) || width <= 0 || height <= 0 || maxval <= 0 || maxval > 255 ||
      static_cast<long long>(width) * height > (1LL << 30)) {
    diagnostics.error({pgm.string(), 0, 0}, "not an 8-bit PGM (P5 or P2)");
    return std::nullopt;
  }
  OccupancyGrid grid(resolution, {ox, oy}, width, height);
  std::vector<int> values(static_cast<std::size_t>(width) * static_cast<std::size_t>(height));
  if (magic == "P5") {
    in.get();  // the single whitespace after maxval
    const auto start = static_cast<std::size_t>(in.tellg());
    if (start + values.size() > bytes->size()) {
      diagnostics.error({pgm.string(), 0, 0}, "the image is truncated");
      return std::nullopt;
    }
    for (std::size_t i = 0; i < values.size(); ++i)
      values[i] = static_cast<unsigned char>((*bytes)[start + i]);
  } else {
    for (int& v : values)
      if (!(in >> v)) {
        diagnostics.error({pgm.string(), 0, 0}, "the image is truncated");
        return std::nullopt;
      }
  }
  for (int row = 0; row < height; ++row)
    for (int col = 0; col < width; ++col) {
      const int v =
          values[static_cast<std::size_t>(height - 1 - row) * static_cast<std::size_t>(width) +
                 static_cast<std::size_t>(col)];
      const double p =
          negate ? v / static_cast<double>(maxval) : (maxval - v) / static_cast<double>(maxval);
      grid.set_log_odds(col, row, p > occupied ? 2.0f : p < free ? -2.0f : 0.0f);
    }
  return grid;
}

}  // namespace storey
