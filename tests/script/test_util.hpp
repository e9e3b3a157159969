// Helpers shared by the script tests: run a script held in a string.
#pragma once

#include <gtest/gtest.h>

#include <filesystem>
#include <optional>
#include <string>

#include "scratch_path.hpp"
#include "storey/core/file_io.hpp"
#include "storey/script/compile.hpp"
#include "storey/script/scene.hpp"

namespace storey::script::testing {

struct Loaded {
  std::optional<Scene> scene;
  DiagnosticList diagnostics;
  std::string text() const { return diagnostics.to_string(); }
};

inline Loaded load(const std::string& source, const std::string& path = "test.scene") {
  Loaded out;
  out.scene = load_scene_from_string(source, path, LoadOptions{}, out.diagnostics);
  return out;
}

// Compiles to a glTF asset; fails the test on errors.
inline GltfAsset compile(const std::string& source, GltfLayout layout = GltfLayout::kElements) {
  Loaded loaded = load(source);
  EXPECT_TRUE(loaded.scene) << loaded.text();
  if (!loaded.scene) return {};
  CompileOptions options;
  options.layout = layout;
  DiagnosticList diagnostics;
  std::optional<GltfAsset> asset = compile_scene(*loaded.scene, options, diagnostics);
  EXPECT_TRUE(asset) << diagnostics.to_string();
  return asset ? *asset : GltfAsset{};
}

inline std::filesystem::path temp_dir(const std::string& name) {
  auto dir = storey::scratch_path("storey_test_" + name);
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir;
}

inline void write(const std::filesystem::path& path, const std::string& text) {
  std::string error;
  ASSERT_TRUE(write_file_atomically(path, text, &error)) << error;
}

}  // namespace storey::script::testing
