// The map_server files (a PGM or other image and a YAML file): written and read. Apart from
// the grid itself (occupancy_grid.cpp), so that a program that only builds grids, such as the
// SLAM's benches, does not load OpenCV's image codecs and the libraries they bring.
#include <fmt/format.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdlib>
#include <opencv2/imgcodecs.hpp>

#include "storey/core/file_io.hpp"
#include "storey/core/occupancy_grid.hpp"
#include "storey/core/yaml_file.hpp"

namespace storey {
namespace {

constexpr double kOccupiedThreshold = 0.65, kFreeThreshold = 0.196;
constexpr double kMaxExtent = 3000.0;  // m; see parse_map

}  // namespace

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

namespace {

// An image's samples, row by row from the top, `channels` a pixel (the last the alpha channel
// when there are 2 or 4), each 0..maxval.
struct MapImage {
  int width = 0, height = 0, channels = 1;
  double maxval = 255;
  cv::Mat pixels;  // CV_8U or CV_16U with `channels` channels, or empty for `samples`
  std::vector<std::uint16_t> samples;
  double sample(int row, int col, int channel) const {
    if (pixels.empty())
      return samples[(static_cast<std::size_t>(row) * static_cast<std::size_t>(width) +
                      static_cast<std::size_t>(col)) *
                         static_cast<std::size_t>(channels) +
                     static_cast<std::size_t>(channel)];
    const std::size_t at = static_cast<std::size_t>(col) * static_cast<std::size_t>(channels) +
                           static_cast<std::size_t>(channel);
    return pixels.depth() == CV_16U ? pixels.ptr<std::uint16_t>(row)[at]
                                    : pixels.ptr<unsigned char>(row)[at];
  }
};

std::string pixel_limit_text(long long width, long long height, std::uint64_t limit) {
  return fmt::format(
      "the image declares {} x {} pixels, more than the limit of {} (storey extract's setting "
      "maps.max_megapixels)",
      width, height, limit);
}

// A netpbm grey map or pixmap (P2, P3, P5, P6; maxval up to 65535): the header read and its size
// checked against the limit and against the bytes there before anything is allocated.
bool read_pnm(const std::string& bytes, const MapReadOptions& options, MapImage* out,
              std::string* why) {
  const char type = bytes[1];
  const bool binary = type == '5' || type == '6';
  out->channels = type == '3' || type == '6' ? 3 : 1;
  std::size_t at = 2;
  // Whitespace and '#' comments, then a whole number of at most 9 digits.
  const auto next_number = [&](long long* value) {
    for (;;) {
      while (at < bytes.size() && std::isspace(static_cast<unsigned char>(bytes[at]))) ++at;
      if (at < bytes.size() && bytes[at] == '#') {
        while (at < bytes.size() && bytes[at] != '\n' && bytes[at] != '\r') ++at;
        continue;
      }
      break;
    }
    const std::size_t start = at;
    *value = 0;
    while (at < bytes.size() && at - start < 10 &&
           std::isdigit(static_cast<unsigned char>(bytes[at])))
      *value = *value * 10 + (bytes[at++] - '0');
    return at > start && at - start < 10 &&
           (at == bytes.size() || std::isspace(static_cast<unsigned char>(bytes[at])) ||
            bytes[at] == '#');
  };
  long long width = 0, height = 0, maxval = 0;
  if (!next_number(&width) || !next_number(&height) || !next_number(&maxval) || width <= 0 ||
      height <= 0 || maxval <= 0 || maxval > 65535) {
    *why = "not a PGM or PPM image (P2, P3, P5 or P6 with 1 to 65535 levels)";
    return false;
  }
  const auto pixels = static_cast<std::uint64_t>(width) * static_cast<std::uint64_t>(height);
  if (pixels > options.max_pixels) {
    *why = pixel_limit_text(width, height, options.max_pixels);
    return false;
  }
  const std::uint64_t count = pixels * static_cast<std::uint64_t>(out->channels);
  if (binary) {
    ++at;  // the single whitespace after maxval
    const std::uint64_t need = count * (maxval > 255 ? 2 : 1);
    if (at > bytes.size() || bytes.size() - at < need) {
      *why = fmt::format("the image is truncated ({} x {} pixels need {} bytes of data, not {})",
                         width, height, need, at > bytes.size() ? 0 : bytes.size() - at);
      return false;
    }
  } else if (bytes.size() - at + 1 < 2 * count) {
    // Every value of a plain image takes a digit and a space at least.
    *why =
        fmt::format("the image is truncated ({} x {} pixels need {} values)", width, height, count);
    return false;
  }
  out->width = static_cast<int>(width);
  out->height = static_cast<int>(height);
  out->maxval = static_cast<double>(maxval);
  out->samples.resize(count);
  for (std::uint64_t i = 0; i < count; ++i) {
    long long v = 0;
    if (binary) {
      v = maxval > 255 ? (static_cast<unsigned char>(bytes[at + 2 * i]) << 8) |
                             static_cast<unsigned char>(bytes[at + 2 * i + 1])
                       : static_cast<unsigned char>(bytes[at + i]);
    } else if (!next_number(&v)) {
      *why = "the image is truncated";
      return false;
    }
    if (v > maxval) {
      *why = fmt::format("a value of {} is above the image's maxval {}", v, maxval);
      return false;
    }
    out->samples[i] = static_cast<std::uint16_t>(v);
  }
  return true;
}

std::uint32_t big_endian(const std::string& b, std::size_t at, int n) {
  std::uint32_t v = 0;
  for (int i = 0; i < n; ++i) v = (v << 8) | static_cast<unsigned char>(b[at + i]);
  return v;
}

std::uint32_t little_endian(const std::string& b, std::size_t at, int n) {
  std::uint32_t v = 0;
  for (int i = n - 1; i >= 0; --i) v = (v << 8) | static_cast<unsigned char>(b[at + i]);
  return v;
}

}  // namespace

bool image_header_size(const std::string& b, long long* width, long long* height,
                       std::string* why) {
  if (b.size() >= 24 && b.compare(0, 8, "\x89PNG\r\n\x1a\n") == 0 &&
      b.compare(12, 4, "IHDR") == 0) {
    *width = big_endian(b, 16, 4);
    *height = big_endian(b, 20, 4);
    return true;
  }
  if (b.size() >= 26 && b[0] == 'B' && b[1] == 'M') {
    const std::uint32_t header = little_endian(b, 14, 4);
    if (header == 12) {
      *width = little_endian(b, 18, 2);
      *height = little_endian(b, 20, 2);
    } else {
      *width = static_cast<std::int32_t>(little_endian(b, 18, 4));
      *height = std::llabs(static_cast<std::int32_t>(little_endian(b, 22, 4)));
    }
    return true;
  }
  if (b.size() >= 4 && static_cast<unsigned char>(b[0]) == 0xFF &&
      static_cast<unsigned char>(b[1]) == 0xD8) {
    // Segments up to the first frame header (SOF0..SOF15 but DHT, JPG and DAC).
    std::size_t at = 2;
    while (at + 4 <= b.size()) {
      if (static_cast<unsigned char>(b[at]) != 0xFF) break;
      const unsigned marker = static_cast<unsigned char>(b[at + 1]);
      if (marker == 0xFF) {
        ++at;
        continue;
      }
      if (marker == 0xD8 || (marker >= 0xD0 && marker <= 0xD7) || marker == 0x01) {
        at += 2;
        continue;
      }
      const std::uint32_t length = big_endian(b, at + 2, 2);
      if (marker >= 0xC0 && marker <= 0xCF && marker != 0xC4 && marker != 0xC8 && marker != 0xCC) {
        if (at + 9 > b.size()) break;
        *height = big_endian(b, at + 5, 2);
        *width = big_endian(b, at + 7, 2);
        return true;
      }
      if (marker == 0xDA || marker == 0xD9 || length < 2) break;
      at += 2 + length;
    }
    *why = "a JPEG image without a frame header";
    return false;
  }
  *why = "not an image map_server's maps use here (PGM, PPM, PNG, JPEG or BMP)";
  return false;
}

namespace {

bool read_map_image(const std::string& bytes, const MapReadOptions& options, MapImage* out,
                    std::string* why) {
  if (bytes.size() >= 2 && bytes[0] == 'P' &&
      (bytes[1] == '2' || bytes[1] == '3' || bytes[1] == '5' || bytes[1] == '6'))
    return read_pnm(bytes, options, out, why);
  long long width = 0, height = 0;
  if (!image_header_size(bytes, &width, &height, why)) return false;
  if (width <= 0 || height <= 0) {
    *why = fmt::format("the image declares {} x {} pixels", width, height);
    return false;
  }
  if (static_cast<std::uint64_t>(width) * static_cast<std::uint64_t>(height) > options.max_pixels) {
    *why = pixel_limit_text(width, height, options.max_pixels);
    return false;
  }
  cv::Mat image;
  try {
    image = cv::imdecode(
        cv::Mat(1, static_cast<int>(bytes.size()), CV_8U, const_cast<char*>(bytes.data())),
        cv::IMREAD_UNCHANGED);
  } catch (const cv::Exception&) {
    image.release();
  }
  if (image.empty() || image.cols != width || image.rows != height ||
      (image.depth() != CV_8U && image.depth() != CV_16U) || image.channels() > 4) {
    *why = fmt::format("the image ({} x {} pixels by its header) does not decode", width, height);
    return false;
  }
  out->width = image.cols;
  out->height = image.rows;
  out->channels = image.channels();
  out->maxval = image.depth() == CV_16U ? 65535 : 255;
  out->pixels = std::move(image);
  return true;
}

enum class MapMode { kTrinary, kScale, kRaw };

// Log-odds of an occupancy grid value as map_server gives it: 0 free, 100 occupied, 1..99
// between, anything else (-1) unknown.
float log_odds_of(int value) {
  if (value == 100) return 2.0f;
  if (value == 0) return -2.0f;
  if (value < 0 || value > 100) return 0.0f;
  const double p = value / 100.0;
  return static_cast<float>(std::clamp(std::log(p / (1.0 - p)), -2.0, 2.0));
}

}  // namespace

std::optional<OccupancyGrid> parse_map(const std::string& text, const std::filesystem::path& yaml,
                                       const ReadBytes& read_image, DiagnosticList& diagnostics,
                                       const MapReadOptions& options) {
  const std::string file = yaml.string();
  const std::optional<YAML::Node> loaded = detail::parse_yaml(text, file, diagnostics);
  if (!loaded) return std::nullopt;
  const YAML::Node& root = *loaded;
  if (!root.IsMap()) {
    diagnostics.error(detail::yaml_location(file, root),
                      "a map needs image, resolution and origin [x, y, yaw]");
    return std::nullopt;
  }
  const std::size_t errors = diagnostics.error_count();
  const auto where = [&](const YAML::Node& n) { return detail::yaml_location(file, n); };
  // A number at `node` in [min, max]; an error there when it is missing, not one, not finite or
  // out of range.
  const auto number = [&](const YAML::Node& node, const std::string& name, double min, double max,
                          double* out) {
    double v = 0.0;
    bool ok = node.IsDefined() && node.IsScalar();
    if (ok) {
      try {
        v = node.as<double>();
      } catch (const YAML::Exception&) {
        ok = false;
      }
    }
    if (!node.IsDefined()) {
      diagnostics.error({file, 0, 0}, fmt::format("a map needs {}", name));
      return;
    }
    if (!ok || !std::isfinite(v) || v < min || v > max) {
      diagnostics.error(where(node),
                        fmt::format("{} must be a number in {} .. {}", name,
                                    detail::yaml_number(min), detail::yaml_number(max)));
      return;
    }
    *out = v;
  };
  std::string image;
  const YAML::Node image_node = root["image"];
  if (!image_node.IsDefined()) {
    diagnostics.error({file, 0, 0}, "a map needs image, resolution and origin [x, y, yaw]");
  } else if (!image_node.IsScalar() || image_node.Scalar().empty()) {
    diagnostics.error(where(image_node), "image must be the image's file name");
  } else {
    image = image_node.Scalar();
  }
  // 0.1 mm to 100 m a cell; the map within 3 km of its frame's origin, so that a building made
  // of it, each level moved by its transform (as much again), stays within the 10 km of any
  // point that a scene script holds.
  double resolution = 0.05, ox = 0, oy = 0, yaw = 0, occupied = 0.65, free = 0.196, negate = 0;
  number(root["resolution"], "resolution", 1e-4, 100, &resolution);
  const YAML::Node origin = root["origin"];
  if (!origin.IsDefined()) {
    diagnostics.error({file, 0, 0}, "a map needs origin [x, y, yaw]");
  } else if (!origin.IsSequence() || origin.size() < 2 || origin.size() > 3) {
    diagnostics.error(where(origin), "origin must be [x, y, yaw]");
  } else {
    number(origin[0], "origin's x", -kMaxExtent, kMaxExtent, &ox);
    number(origin[1], "origin's y", -kMaxExtent, kMaxExtent, &oy);
    if (origin.size() == 3) number(origin[2], "origin's yaw", -1e3, 1e3, &yaw);
  }
  if (const YAML::Node n = root["negate"]; n.IsDefined()) {
    // map_server reads negate as a whole number; true and false are 1 and 0.
    bool flag = false;
    const bool is_flag = n.IsScalar() && YAML::convert<bool>::decode(n, flag);
    if (is_flag)
      negate = flag ? 1 : 0;
    else if (!n.IsScalar() || (n.Scalar() != "0" && n.Scalar() != "1"))
      diagnostics.error(where(n), "negate must be 0 or 1");
    else
      negate = n.Scalar() == "1" ? 1 : 0;
  }
  if (root["occupied_thresh"].IsDefined())
    number(root["occupied_thresh"], "occupied_thresh", 0, 1, &occupied);
  if (root["free_thresh"].IsDefined()) number(root["free_thresh"], "free_thresh", 0, 1, &free);
  if (!(free < occupied))
    diagnostics.error(
        where(root["free_thresh"].IsDefined() ? root["free_thresh"] : root["occupied_thresh"]),
        fmt::format("free_thresh ({}) must be below occupied_thresh ({})",
                    detail::yaml_number(free), detail::yaml_number(occupied)));
  MapMode mode = MapMode::kTrinary;
  if (const YAML::Node m = root["mode"]; m.IsDefined()) {
    const std::string name = m.IsScalar() ? m.Scalar() : "";
    if (name == "scale")
      mode = MapMode::kScale;
    else if (name == "raw")
      mode = MapMode::kRaw;
    else if (name != "trinary")
      diagnostics.error(where(m), "mode must be trinary, scale or raw");
  }
  if (diagnostics.error_count() > errors) return std::nullopt;
  if (yaw != 0.0)
    diagnostics.warning(where(origin[2]),
                        "the origin's yaw is not applied: the map is read unrotated");
  std::filesystem::path path = image;
  if (path.is_relative()) path = yaml.parent_path() / path;
  std::string why;
  const std::optional<std::string> bytes = read_image(path, &why);
  if (!bytes) {
    diagnostics.error({path.string(), 0, 0}, why);
    return std::nullopt;
  }
  MapImage picture;
  if (!read_map_image(*bytes, options, &picture, &why)) {
    diagnostics.error({path.string(), 0, 0}, why);
    return std::nullopt;
  }
  const double far_x = ox + resolution * picture.width, far_y = oy + resolution * picture.height;
  if (std::abs(far_x) > kMaxExtent || std::abs(far_y) > kMaxExtent) {
    diagnostics.error({file, 0, 0},
                      fmt::format("the map reaches ({:.1f}, {:.1f}) m, more than {} m from its "
                                  "frame's origin",
                                  far_x, far_y, kMaxExtent));
    return std::nullopt;
  }
  // map_server's image_loader: the channels' mean (with alpha in trinary mode, as it does),
  // negated, then the thresholds on occupancy (maxval - mean) / maxval; in scale mode a
  // transparent pixel is unknown and the others between the thresholds scaled to 1..99; raw
  // takes the mean on 0..255 as the value.
  const int n = picture.channels;
  const bool alpha = n == 2 || n == 4;
  const int averaged = mode == MapMode::kTrinary || !alpha ? n : n - 1;
  const double maxval = picture.maxval;
  OccupancyGrid grid(resolution, {ox, oy}, picture.width, picture.height);
  for (int j = 0; j < picture.height; ++j)
    for (int i = 0; i < picture.width; ++i) {
      double sum = 0.0;
      for (int k = 0; k < averaged; ++k) sum += picture.sample(j, i, k);
      double mean = sum / averaged;
      if (negate == 1) mean = maxval - mean;
      int value = -1;
      if (mode == MapMode::kRaw) {
        value = static_cast<int>(maxval == 255 ? mean : mean * 255.0 / maxval);
      } else {
        const double occ = (maxval - mean) / maxval;
        if (occ > occupied)
          value = 100;
        else if (occ < free)
          value = 0;
        else if (mode == MapMode::kTrinary || (alpha && picture.sample(j, i, n - 1) < 1.0))
          value = -1;
        else
          value = static_cast<int>(1 + 98 * (occ - free) / (occupied - free));
      }
      grid.set_log_odds(i, picture.height - 1 - j, log_odds_of(value));
    }
  return grid;
}

std::optional<OccupancyGrid> read_map(const std::filesystem::path& yaml,
                                      DiagnosticList& diagnostics, const MapReadOptions& options) {
  std::error_code ec;
  std::string why;
  if (!std::filesystem::exists(yaml, ec)) {
    diagnostics.error({yaml.string(), 0, 0}, "cannot open: No such file or directory");
    return std::nullopt;
  }
  const std::optional<std::string> text = read_file(yaml, &why);
  if (!text) {
    diagnostics.error({yaml.string(), 0, 0}, why);
    return std::nullopt;
  }
  return parse_map(*text, yaml, read_file, diagnostics, options);
}

}  // namespace storey
