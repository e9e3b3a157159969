// An OpenGL 3.3 core context with no window system: EGL on the Mesa surfaceless platform (CPU
// machines, llvmpipe) or on the EGL device platform (GPU machines, e.g. NVIDIA). Rendering goes
// to framebuffer objects, never to a window.
#pragma once

#include <memory>
#include <string>

#include "storey/core/diagnostic.hpp"

namespace storey::renderer {

enum class EglPlatform {
  kAuto,         // a hardware EGL device if one exists, else Mesa surfaceless, else any device
  kSurfaceless,  // EGL_PLATFORM_SURFACELESS_MESA
  kDevice,       // EGL_PLATFORM_DEVICE_EXT, preferring a device that is not software
};

// "auto", "surfaceless" or "device"; false for anything else.
bool parse_egl_platform(const std::string& text, EglPlatform* platform);

struct EglOptions {
  EglPlatform platform = EglPlatform::kAuto;
};

class EglContext {
 public:
  // A context made current, or nullptr with an error (at "egl", of the system: Cause::kIo) saying
  // what failed (no EGL, no device, no OpenGL 3.3). Destroying it releases it from the thread
  // where it is current.
  static std::unique_ptr<EglContext> create(const EglOptions& options, DiagnosticList& diagnostics);
  ~EglContext();
  EglContext(const EglContext&) = delete;
  EglContext& operator=(const EglContext&) = delete;

  // Makes this context current on the calling thread (another context may have been since).
  bool make_current();

  // "surfaceless" or "device", as chosen.
  const std::string& platform() const { return platform_; }
  // GL_RENDERER and GL_VERSION, e.g. "llvmpipe (LLVM 15.0.6, 256 bits) | 4.5 (Core Profile) Mesa".
  const std::string& description() const { return description_; }
  // True for a software rasteriser (llvmpipe, softpipe, swrast).
  bool is_software() const { return software_; }

 private:
  EglContext() = default;
  static std::unique_ptr<EglContext> create(const EglOptions& options, std::string* error);
  void* display_ = nullptr;
  void* context_ = nullptr;
  std::string platform_;
  std::string description_;
  bool software_ = false;
};

}  // namespace storey::renderer
