// Helpers shared by the renderer tests: one EGL context for the whole test program, models
// from scene scripts held in strings, and image comparison.
#pragma once

#include <gtest/gtest.h>

#include <cmath>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "storey/renderer/egl_context.hpp"
#include "storey/renderer/model.hpp"
#include "storey/script/compile.hpp"
#include "storey/script/scene.hpp"

namespace storey::renderer::testing {

// A current context for the test program (created once; rendering needs one).
inline EglContext* context() {
  static std::unique_ptr<EglContext> context = [] {
    DiagnosticList d;
    auto c = EglContext::create({}, d);
    EXPECT_TRUE(c) << d.to_string();
    return c;
  }();
  if (context) context->make_current();
  return context.get();
}

inline std::optional<Model> model_from_script(
    const std::string& source, script::GltfLayout layout = script::GltfLayout::kElements) {
  DiagnosticList diagnostics;
  std::optional<script::Scene> scene =
      script::load_scene_from_string(source, "test.scene", {}, diagnostics);
  EXPECT_TRUE(scene) << diagnostics.to_string();
  if (!scene) return std::nullopt;
  script::CompileOptions options;
  options.layout = layout;
  std::optional<script::GltfAsset> asset = script::compile_scene(*scene, options, diagnostics);
  EXPECT_TRUE(asset) << diagnostics.to_string();
  if (!asset) return std::nullopt;
  std::optional<Model> model =
      load_model_from_memory(script::encode_glb(*asset), ".", "test.glb", {}, diagnostics);
  EXPECT_TRUE(model) << diagnostics.to_string();
  return model;
}

// PSNR in dB of two RGB(A) images of the same size over their first three channels.
inline double psnr(const std::vector<std::uint8_t>& a, int a_channels,
                   const std::vector<std::uint8_t>& b, int b_channels, std::size_t pixels) {
  double sum = 0.0;
  for (std::size_t p = 0; p < pixels; ++p)
    for (std::size_t c = 0; c < 3; ++c) {
      const double d = static_cast<double>(a[p * static_cast<std::size_t>(a_channels) + c]) -
                       static_cast<double>(b[p * static_cast<std::size_t>(b_channels) + c]);
      sum += d * d;
    }
  const double mse = sum / (static_cast<double>(pixels) * 3.0);
  return mse == 0.0 ? 99.0 : 10.0 * std::log10(255.0 * 255.0 / mse);
}

inline std::string shared_data(const std::string& relative) {
  return std::string(STOREY_SHARED_DATA) + "/" + relative;
}

}  // namespace storey::renderer::testing
