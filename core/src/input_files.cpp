// The files that the map and dataset readers read (level_maps.hpp, dataset.hpp), listed so that
// a command can refuse to write over one of them.
#include <yaml-cpp/yaml.h>

#include <system_error>

#include "storey/core/dataset.hpp"
#include "storey/core/file_io.hpp"
#include "storey/core/level_maps.hpp"

namespace storey {
namespace {

namespace fs = std::filesystem;

// A YAML file's root, or an empty node when it cannot be read: the reader reports that.
YAML::Node root_of(const fs::path& file) {
  std::string why;
  const std::optional<std::string> text = read_file(file, &why);  // regular files only
  if (!text) return YAML::Node();
  try {
    return YAML::Load(*text);
  } catch (const std::exception&) {
    return YAML::Node();
  }
}

std::string text_of(const YAML::Node& node, const char* key) {
  try {
    return node.IsMap() && node[key] && node[key].IsScalar() ? node[key].as<std::string>() : "";
  } catch (const std::exception&) {
    return "";
  }
}

// A map_server map: its YAML and the image it names.
void add_map_server_files(const fs::path& yaml, std::vector<fs::path>* files) {
  files->push_back(yaml);
  const std::string image = text_of(root_of(yaml), "image");
  if (!image.empty())
    files->push_back(fs::path(image).is_absolute() ? fs::path(image) : yaml.parent_path() / image);
}

}  // namespace

std::vector<fs::path> map_input_files(const fs::path& maps) {
  std::vector<fs::path> files;
  std::error_code ec;
  if (!fs::is_directory(maps, ec)) {
    add_map_server_files(maps, &files);
    return files;
  }
  files.push_back(maps / "levels.yaml");
  files.push_back(maps / "trajectory.txt");
  const YAML::Node root = root_of(maps / "levels.yaml");
  if (root.IsMap() && root["levels"] && root["levels"].IsSequence()) {
    for (const YAML::Node& level : root["levels"]) {
      const std::string map = text_of(level, "map");
      if (!map.empty()) add_map_server_files(maps / map, &files);
    }
  }
  return files;
}

std::vector<fs::path> dataset_input_files(const fs::path& directory, const Dataset& dataset) {
  std::vector<fs::path> files = {directory / "dataset.yaml"};
  const YAML::Node root = root_of(directory / "dataset.yaml");
  const auto named = [&](const char* key, const char* fallback) {
    const std::string name = text_of(root, key);
    files.push_back(directory / (name.empty() ? std::string(fallback) : name));
  };
  named("laser", "laser.clf");
  named("imu", "imu.csv");
  named("stereo", "stereo/frames.csv");
  named("calibration", "calib.yaml");
  if (root.IsMap() && root["truth"]) {
    const std::string poses = text_of(root["truth"], "poses");
    if (!poses.empty()) files.push_back(directory / poses);
  }
  for (const StereoFrame& frame : dataset.stereo) {
    files.push_back(directory / frame.left);
    files.push_back(directory / frame.disparity);
  }
  return files;
}

}  // namespace storey
