// Draws a Model into off-screen framebuffers: colour (metallic-roughness with a sun and
// ambient light, or unlit), linear depth and semantic labels, read back through a ring of
// pixel buffer objects so that frame i is drawn while frame i - 1 is still being read.
// Needs a current EglContext on the calling thread.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "storey/core/diagnostic.hpp"
#include "storey/renderer/camera.hpp"
#include "storey/renderer/model.hpp"

namespace storey::renderer {

enum class Shading {
  kLit,    // metallic-roughness, sun and sky light (KHR_materials_unlit materials stay unlit)
  kUnlit,  // base colour only, for every material
};

struct RenderOptions {
  int width = 1280, height = 720;
  int msaa = 4;  // samples for the colour image; 1 turns multisampling off
  Shading shading = Shading::kLit;
  bool shadows = false;  // sun shadows (a shadow map, made once per model)
  bool color = true, depth = false, labels = false;    // the images each frame gives
  Eigen::Vector3f background = {0.82f, 0.86f, 0.91f};  // sRGB, 0..1
  // Direction towards the sun in storey's world frame (z up): from the south-east, 55 deg up.
  Eigen::Vector3d sun = {0.47, -0.47, 0.75};
  int frames_in_flight = 3;  // size of the read-back ring
};

struct Frame {
  std::size_t index = 0;  // the frame's number in its walkthrough
  int width = 0, height = 0;
  std::vector<std::uint8_t> color;   // RGBA8, sRGB, top row first
  std::vector<float> depth;          // metres along the optical axis, 0 where nothing is seen
  std::vector<std::uint8_t> labels;  // RGBA8: label_color() of the element kind, 0 = nothing
};

// The label colour of an element kind: a fixed colour for each of storey's kinds, "other"
// (geometry without a kind) grey, any other name a colour derived from it. Never black, which
// labels empty space.
Eigen::Matrix<std::uint8_t, 3, 1> label_color(std::string_view kind);

class Renderer {
 public:
  // Uploads the model; nullptr with an error at `where` (the model's file) when the GPU cannot
  // hold it or a size is invalid.
  static std::unique_ptr<Renderer> create(const Model& model, const RenderOptions& options,
                                          const SourceLocation& where, DiagnosticList& diagnostics);
  ~Renderer();
  Renderer(const Renderer&) = delete;
  Renderer& operator=(const Renderer&) = delete;

  // Renders cameras[i] as frame first_index + i and calls sink with each frame, in order.
  // The sink may move the frame to another thread (e.g. an image writer).
  void render(const std::vector<Camera>& cameras, std::size_t first_index,
              const std::function<void(Frame&&)>& sink);
  Frame render_one(const Camera& camera);

  const RenderOptions& options() const { return options_; }
  std::size_t draw_calls_per_frame() const;

 private:
  struct Impl;
  explicit Renderer(const RenderOptions& options);
  static std::unique_ptr<Renderer> create(const Model& model, const RenderOptions& options,
                                          std::string* error);
  RenderOptions options_;
  std::unique_ptr<Impl> impl_;
};

}  // namespace storey::renderer
