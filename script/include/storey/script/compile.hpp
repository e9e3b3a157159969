// The scene compiler: a checked Scene to glTF 2.0 (.glb, or .gltf with a .bin), textures
// embedded; one node per element named by its id with its kind, level and parameters in
// `extras`; views as cameras and paths as camera animations. Same scene, same bytes.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <filesystem>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "storey/core/diagnostic.hpp"
#include "storey/script/scene.hpp"

namespace storey::script {

enum class GltfLayout {
  kElements,  // each element node has its own mesh (identical meshes are shared)
  kMerged,    // one mesh per level with a primitive per material; element nodes keep their
              // extras and index ranges into it (fewest draw calls, for large scenes)
};

struct CompileOptions {
  GltfLayout layout = GltfLayout::kElements;
  std::string generator = "storey " STOREY_VERSION;
  // Called now and then with the part of the elements built so far (0..1), for a progress bar.
  std::function<void(double)> progress;
};

// The two parts of a glTF asset: the JSON document and its binary buffer.
struct GltfAsset {
  std::string json;
  std::string bin;
};

// Builds meshes and materials and encodes them. std::nullopt with diagnostics on failure
// (an unreadable model or texture file, a polygon that cannot be triangulated).
std::optional<GltfAsset> compile_scene(const Scene& scene, const CompileOptions& options,
                                       DiagnosticList& diagnostics);

// The asset as one binary .glb file.
std::string encode_glb(const GltfAsset& asset);

// Writes `.glb` as one file, or `.gltf` with a `.bin` beside it, atomically (no partial output
// on failure). Other extensions are an error (of the input); a file that cannot be written is
// one of the system (Cause::kIo).
bool write_gltf(const GltfAsset& asset, const std::filesystem::path& path,
                DiagnosticList& diagnostics);

// What a path of the scene means for a renderer: camera keyframes in world coordinates (z up).
struct CameraKey {
  double time = 0.0;  // s
  Eigen::Vector3d position = Eigen::Vector3d::Zero();
  Eigen::Quaterniond orientation = Eigen::Quaterniond::Identity();  // camera looks along -z, y up
};
std::vector<CameraKey> camera_keys(const Scene& scene, const Element& view_or_path);
// The camera orientation of a robot pose in a z-up world (radians; REP-103: pitch positive
// nose down, roll about the viewing direction); the camera looks along the robot's x axis.
// Trajectory poses become camera keys through this.
Eigen::Quaterniond robot_camera_orientation(double yaw, double pitch, double roll);

}  // namespace storey::script
