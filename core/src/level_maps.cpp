// The level maps format (level_maps.hpp): levels.yaml, map_server maps, the trajectory.
#include "storey/core/level_maps.hpp"

#include <fmt/format.h>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <sstream>

#include "storey/core/file_io.hpp"
#include "storey/core/yaml_file.hpp"

namespace storey {
namespace fs = std::filesystem;

std::vector<unsigned char> trajectory_png(const OccupancyGrid& g,
                                          const std::vector<TimedPose>& poses) {
  cv::Mat image(g.height(), g.width(), CV_8UC3);
  for (int row = 0; row < g.height(); ++row)
    for (int col = 0; col < g.width(); ++col) {
      const float l = g.log_odds(col, row);
      const unsigned char v = l == 0.0f ? 205 : (l > 0.0f ? 0 : 254);
      image.at<cv::Vec3b>(g.height() - 1 - row, col) = cv::Vec3b(v, v, v);
    }
  const int scale = std::max(1, 800 / std::max(1, std::max(g.width(), g.height())));
  if (scale > 1) cv::resize(image, image, cv::Size(), scale, scale, cv::INTER_NEAREST);
  const auto pixel = [&](const Pose2& p) {
    return cv::Point(
        static_cast<int>((p.x - g.origin().x()) / g.resolution() * scale),
        static_cast<int>((g.height() - (p.y - g.origin().y()) / g.resolution()) * scale));
  };
  for (std::size_t i = 1; i < poses.size(); ++i)
    cv::line(image, pixel(poses[i - 1].pose), pixel(poses[i].pose), cv::Scalar(0, 0, 220),
             std::max(1, scale), cv::LINE_AA);
  if (!poses.empty()) {
    cv::circle(image, pixel(poses.front().pose), 4 * std::max(1, scale), cv::Scalar(0, 180, 0),
               cv::FILLED, cv::LINE_AA);
    cv::circle(image, pixel(poses.back().pose), 4 * std::max(1, scale), cv::Scalar(220, 0, 0),
               cv::FILLED, cv::LINE_AA);
  }
  std::vector<unsigned char> png;
  cv::imencode(".png", image, png);
  return png;
}

namespace {

// More levels than a building has: each level's map is read whole.
constexpr std::size_t kMaxLevels = 1000;

std::string num(double v) {
  return fmt::format("{:.6f}", v);
}

}  // namespace

bool write_multi_level_map(const MultiLevelMap& map, const fs::path& directory,
                           DiagnosticList& diagnostics) {
  const std::string where = directory.string();
  std::error_code ec;
  if (fs::exists(directory, ec) &&
      (!fs::is_directory(directory, ec) ||
       (!fs::is_empty(directory, ec) && !fs::exists(directory / "levels.yaml", ec)))) {
    diagnostics.error({where, 0, 0},
                      "exists and is not a storey map directory; choose another directory");
    return false;
  }
  StagingDirectory stage(directory);
  std::string why;
  if (!stage.open(&why)) {
    diagnostics.error({where, 0, 0}, why);
    return false;
  }
  const auto fail = [&](const std::string& message) {
    diagnostics.error({where, 0, 0}, message);
    return false;
  };
  std::string levels =
      "# storey levels: each level's floor height and its 4-DOF alignment\n"
      "levels:\n";
  for (std::size_t i = 0; i < map.levels.size(); ++i) {
    const LevelMap& l = map.levels[i];
    const std::string name = "level_" + l.id;
    if (!write_map(l.grid, stage.path() / (name + ".yaml"), &why)) return fail(why);
    std::vector<TimedPose> poses;
    for (std::size_t k = 0; k < map.trajectory.size(); ++k)
      if (map.level_of[k] == i) poses.push_back(map.trajectory[k]);
    const std::vector<unsigned char> png = trajectory_png(l.grid, poses);
    if (!write_file_atomically(
            stage.path() / (name + "_trajectory.png"),
            std::string_view(reinterpret_cast<const char*>(png.data()), png.size()), &why))
      return fail(why);
    levels += fmt::format(
        "  - id: \"{}\"\n    z: {}\n    transform: {{dx: {}, dy: {}, dz: {}, dtheta: {}}}\n"
        "    map: {}.yaml\n    scans: {}\n",
        l.id, num(l.z), num(l.transform.dx), num(l.transform.dy), num(l.transform.dz),
        num(l.transform.dtheta), name, poses.size());
  }
  if (!write_file_atomically(stage.path() / "levels.yaml", levels, &why)) return fail(why);
  std::string trajectory = "# timestamp x y theta level (s, m, rad; in the level's frame)\n";
  for (std::size_t k = 0; k < map.trajectory.size(); ++k) {
    const TimedPose& p = map.trajectory[k];
    trajectory += fmt::format("{:.6f} {:.6f} {:.6f} {:.6f} {}\n", p.timestamp, p.pose.x, p.pose.y,
                              p.pose.theta, map.levels[map.level_of[k]].id);
  }
  if (!write_file_atomically(stage.path() / "trajectory.txt", trajectory, &why)) return fail(why);
  if (!stage.commit(&why)) return fail(why);
  return true;
}

std::optional<MultiLevelMap> read_multi_level_map(const fs::path& directory,
                                                  DiagnosticList& diagnostics,
                                                  const MapReadOptions& options) {
  const fs::path file = directory / "levels.yaml";
  const std::string where = file.string();
  const std::optional<YAML::Node> loaded =
      detail::load_yaml(file, diagnostics, "cannot open: No such file or directory");
  if (!loaded) return std::nullopt;
  const YAML::Node& root = *loaded;
  const auto at = [&](const YAML::Node& n) { return detail::yaml_location(where, n); };
  const YAML::Node list = root.IsMap() ? root["levels"] : YAML::Node(YAML::NodeType::Undefined);
  if (!list.IsDefined() || !list.IsSequence()) {
    diagnostics.error(at(list.IsDefined() ? list : root),
                      "expected levels: a list of {id, z, transform, map, scans}");
    return std::nullopt;
  }
  if (list.size() > kMaxLevels) {
    diagnostics.error(at(list),
                      fmt::format("{} levels, more than the limit of {}", list.size(), kMaxLevels));
    return std::nullopt;
  }
  MultiLevelMap out;
  const std::size_t errors = diagnostics.error_count();
  // A number of a level: finite and within 3 km (a map's own extent, occupancy_grid.cpp), or a
  // thousand radians for an angle.
  const auto number = [&](const YAML::Node& n, const char* name, double limit, double* value) {
    bool ok = n.IsDefined() && n.IsScalar();
    if (ok) {
      try {
        *value = n.as<double>();
      } catch (const YAML::Exception&) {
        ok = false;
      }
    }
    if (!ok || !std::isfinite(*value) || std::abs(*value) > limit)
      diagnostics.error(n.IsDefined() ? at(n) : at(list),
                        fmt::format("a level's {} must be a number in -{} .. {}", name,
                                    detail::yaml_number(limit), detail::yaml_number(limit)));
  };
  for (const YAML::Node& n : list) {
    if (!n.IsMap()) {
      diagnostics.error(at(n), "expected a level: {id, z, transform, map, scans}");
      continue;
    }
    LevelMap l;
    const YAML::Node id = n["id"];
    // The id names the level's files and is written into the scene script.
    l.id = id.IsDefined() && id.IsScalar() ? id.Scalar() : "";
    if (l.id.empty() || l.id.size() > 64 ||
        l.id.find_first_not_of("abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ0123456789_") !=
            std::string::npos) {
      diagnostics.error(id.IsDefined() ? at(id) : at(n),
                        "a level's id must be 1 to 64 letters, digits or '_'");
      continue;
    }
    if (std::any_of(out.levels.begin(), out.levels.end(),
                    [&](const LevelMap& o) { return o.id == l.id; })) {
      diagnostics.error(at(id), fmt::format("level '{}' is listed twice", l.id));
      continue;
    }
    number(n["z"], "z", 3000, &l.z);
    const YAML::Node t = n["transform"];
    if (!t.IsDefined() || !t.IsMap()) {
      diagnostics.error(t.IsDefined() ? at(t) : at(n),
                        "a level's transform must be {dx, dy, dz, dtheta}");
    } else {
      number(t["dx"], "dx", 3000, &l.transform.dx);
      number(t["dy"], "dy", 3000, &l.transform.dy);
      number(t["dz"], "dz", 3000, &l.transform.dz);
      number(t["dtheta"], "dtheta", 1e3, &l.transform.dtheta);
    }
    double scans = 0;
    number(n["scans"], "scans", 1e12, &scans);
    if (scans < 0 || scans != std::floor(scans))
      diagnostics.error(at(n["scans"]), "a level's scans must be a whole number");
    l.scans = static_cast<std::size_t>(std::max(scans, 0.0));
    // The level's map: a file in the directory, named without a folder above it.
    const YAML::Node map = n["map"];
    const fs::path name = map.IsDefined() && map.IsScalar() ? fs::path(map.Scalar()) : fs::path();
    const bool inside =
        !name.empty() && name.is_relative() && !name.has_root_name() &&
        std::none_of(name.begin(), name.end(), [](const fs::path& part) { return part == ".."; });
    if (!inside) {
      diagnostics.error(map.IsDefined() ? at(map) : at(n),
                        "a level's map must be a file in the maps directory (level_ID.yaml)");
      continue;
    }
    if (diagnostics.error_count() > errors) continue;
    const std::optional<OccupancyGrid> grid = read_map(directory / name, diagnostics, options);
    if (!grid) continue;
    l.grid = *grid;
    out.levels.push_back(std::move(l));
  }
  if (diagnostics.error_count() > errors) return std::nullopt;
  if (!read_trajectory_2d(directory / "trajectory.txt", &out.trajectory, diagnostics))
    return std::nullopt;
  // The level column.
  bool ok = true;
  for_each_line(directory / "trajectory.txt", diagnostics,
                [&](std::uint32_t number, const std::string& text) {
                  std::istringstream in(text.substr(0, text.find('#')));
                  double v[4];
                  std::string level;
                  if (!(in >> v[0] >> v[1] >> v[2] >> v[3])) return true;
                  in >> level;
                  const auto it = std::find_if(out.levels.begin(), out.levels.end(),
                                               [&](const LevelMap& l) { return l.id == level; });
                  if (it == out.levels.end()) {
                    diagnostics.error({(directory / "trajectory.txt").string(), number, 1},
                                      fmt::format("unknown level '{}'", level));
                    ok = false;
                    return false;
                  }
                  out.level_of.push_back(static_cast<std::size_t>(it - out.levels.begin()));
                  return true;
                });
  if (!ok) return std::nullopt;
  return out;
}

}  // namespace storey
