// The 2D SLAM back ends by name (mapping.hpp): a new back end adds its name and its maker here.
#include "storey/slam/mapping.hpp"

namespace storey::slam {

const std::vector<std::string>& slam_backend_names() {
  static const std::vector<std::string> names = {"grid"};
  return names;
}

std::unique_ptr<LevelSlam> make_level_slam(const MappingOptions& options) {
  if (options.backend == "grid") return std::make_unique<Slam2d>(options.slam);
  return nullptr;
}

}  // namespace storey::slam
