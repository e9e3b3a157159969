#include "storey/renderer/egl_context.hpp"

#include <EGL/egl.h>
#include <EGL/eglext.h>
#define GL_GLEXT_PROTOTYPES
#include <GL/glcorearb.h>
#include <fmt/format.h>

#include <cstring>
#include <string_view>
#include <vector>

namespace storey::renderer {
namespace {

bool has_extension(const char* list, std::string_view name) {
  if (list == nullptr) return false;
  std::string_view all(list);
  std::size_t pos = 0;
  while (pos < all.size()) {
    const std::size_t end = std::min(all.find(' ', pos), all.size());
    if (all.substr(pos, end - pos) == name) return true;
    pos = end + 1;
  }
  return false;
}

std::string egl_error_text(EGLint code) {
  switch (code) {
    case EGL_NOT_INITIALIZED:
      return "EGL_NOT_INITIALIZED";
    case EGL_BAD_ACCESS:
      return "EGL_BAD_ACCESS";
    case EGL_BAD_ALLOC:
      return "EGL_BAD_ALLOC";
    case EGL_BAD_ATTRIBUTE:
      return "EGL_BAD_ATTRIBUTE";
    case EGL_BAD_CONFIG:
      return "EGL_BAD_CONFIG";
    case EGL_BAD_CONTEXT:
      return "EGL_BAD_CONTEXT";
    case EGL_BAD_DISPLAY:
      return "EGL_BAD_DISPLAY";
    case EGL_BAD_MATCH:
      return "EGL_BAD_MATCH";
    case EGL_BAD_PARAMETER:
      return "EGL_BAD_PARAMETER";
    default:
      return fmt::format("EGL error 0x{:x}", code);
  }
}

struct Candidate {
  std::string platform;
  EGLDisplay display = EGL_NO_DISPLAY;
  bool software = false;
};

// Device displays, hardware devices first (a device listing EGL_MESA_device_software is not).
std::vector<Candidate> device_displays(const char* client_extensions) {
  std::vector<Candidate> hardware, software;
  if (!has_extension(client_extensions, "EGL_EXT_device_enumeration") &&
      !has_extension(client_extensions, "EGL_EXT_device_base"))
    return {};
  auto query_devices =
      reinterpret_cast<PFNEGLQUERYDEVICESEXTPROC>(eglGetProcAddress("eglQueryDevicesEXT"));
  auto query_string = reinterpret_cast<PFNEGLQUERYDEVICESTRINGEXTPROC>(
      eglGetProcAddress("eglQueryDeviceStringEXT"));
  auto get_display = reinterpret_cast<PFNEGLGETPLATFORMDISPLAYEXTPROC>(
      eglGetProcAddress("eglGetPlatformDisplayEXT"));
  if (query_devices == nullptr || get_display == nullptr) return {};
  EGLint count = 0;
  if (!query_devices(0, nullptr, &count) || count <= 0) return {};
  std::vector<EGLDeviceEXT> devices(static_cast<std::size_t>(count));
  if (!query_devices(count, devices.data(), &count)) return {};
  for (EGLint i = 0; i < count; ++i) {
    const char* ext = query_string ? query_string(devices[i], EGL_EXTENSIONS) : nullptr;
    EGLDisplay display = get_display(EGL_PLATFORM_DEVICE_EXT, devices[i], nullptr);
    if (display == EGL_NO_DISPLAY) continue;
    (has_extension(ext, "EGL_MESA_device_software") ? software : hardware)
        .push_back({"device", display, has_extension(ext, "EGL_MESA_device_software")});
  }
  hardware.insert(hardware.end(), software.begin(), software.end());
  return hardware;
}

bool is_software_renderer(std::string_view renderer) {
  for (std::string_view name : {"llvmpipe", "softpipe", "swrast", "SwiftShader"})
    if (renderer.find(name) != std::string_view::npos) return true;
  return false;
}

}  // namespace

bool parse_egl_platform(const std::string& text, EglPlatform* platform) {
  if (text == "auto")
    *platform = EglPlatform::kAuto;
  else if (text == "surfaceless")
    *platform = EglPlatform::kSurfaceless;
  else if (text == "device")
    *platform = EglPlatform::kDevice;
  else
    return false;
  return true;
}

std::unique_ptr<EglContext> EglContext::create(const EglOptions& options,
                                               DiagnosticList& diagnostics) {
  std::string why;
  std::unique_ptr<EglContext> context = create(options, &why);
  if (!context) diagnostics.io_error({"egl", 0, 0}, why);
  return context;
}

std::unique_ptr<EglContext> EglContext::create(const EglOptions& options, std::string* error) {
  const char* client = eglQueryString(EGL_NO_DISPLAY, EGL_EXTENSIONS);
  if (client == nullptr) {
    *error = "no EGL client extensions (is libEGL from Mesa or NVIDIA installed?)";
    return nullptr;
  }
  auto get_display = reinterpret_cast<PFNEGLGETPLATFORMDISPLAYEXTPROC>(
      eglGetProcAddress("eglGetPlatformDisplayEXT"));
  std::vector<Candidate> candidates;
  Candidate surfaceless;
  if (get_display != nullptr && has_extension(client, "EGL_MESA_platform_surfaceless"))
    surfaceless = {"surfaceless",
                   get_display(EGL_PLATFORM_SURFACELESS_MESA, EGL_DEFAULT_DISPLAY, nullptr)};
  const bool want_device = options.platform != EglPlatform::kSurfaceless;
  const bool want_surfaceless = options.platform != EglPlatform::kDevice;
  std::vector<Candidate> devices = want_device ? device_displays(client) : std::vector<Candidate>{};
  if (options.platform == EglPlatform::kAuto) {
    // Hardware devices, then Mesa surfaceless, then software devices.
    for (const Candidate& c : devices)
      if (!c.software) candidates.push_back(c);
    if (surfaceless.display != EGL_NO_DISPLAY) candidates.push_back(surfaceless);
    for (const Candidate& c : devices)
      if (c.software) candidates.push_back(c);
  } else if (want_surfaceless) {
    if (surfaceless.display != EGL_NO_DISPLAY) candidates.push_back(surfaceless);
  } else {
    candidates = devices;
  }
  if (candidates.empty()) {
    *error = options.platform == EglPlatform::kDevice
                 ? "no EGL device (EGL_EXT_device_enumeration gives none)"
             : options.platform == EglPlatform::kSurfaceless
                 ? "no Mesa surfaceless EGL platform (install libegl-mesa0)"
                 : "no EGL device and no Mesa surfaceless platform (install libegl-mesa0)";
    return nullptr;
  }
  std::string failures;
  for (const Candidate& candidate : candidates) {
    EGLint major = 0, minor = 0;
    auto fail = [&](const char* step) {
      failures += fmt::format("{}{}: {} failed ({})", failures.empty() ? "" : "; ",
                              candidate.platform, step, egl_error_text(eglGetError()));
    };
    if (!eglInitialize(candidate.display, &major, &minor)) {
      fail("eglInitialize");
      continue;
    }
    if (!eglBindAPI(EGL_OPENGL_API)) {
      fail("eglBindAPI(OpenGL)");
      continue;
    }
    const EGLint config_attributes[] = {EGL_SURFACE_TYPE,
                                        EGL_PBUFFER_BIT,
                                        EGL_RENDERABLE_TYPE,
                                        EGL_OPENGL_BIT,
                                        EGL_RED_SIZE,
                                        8,
                                        EGL_GREEN_SIZE,
                                        8,
                                        EGL_BLUE_SIZE,
                                        8,
                                        EGL_NONE};
    EGLConfig config = nullptr;
    EGLint configs = 0;
    const char* display_ext = eglQueryString(candidate.display, EGL_EXTENSIONS);
    const bool no_config = has_extension(display_ext, "EGL_KHR_no_config_context") ||
                           has_extension(display_ext, "EGL_MESA_configless_context");
    if (!eglChooseConfig(candidate.display, config_attributes, &config, 1, &configs) ||
        configs < 1) {
      if (!no_config) {
        fail("eglChooseConfig");
        continue;
      }
      config = nullptr;  // EGL_NO_CONFIG_KHR
    }
    const EGLint context_attributes[] = {EGL_CONTEXT_MAJOR_VERSION,
                                         3,
                                         EGL_CONTEXT_MINOR_VERSION,
                                         3,
                                         EGL_CONTEXT_OPENGL_PROFILE_MASK,
                                         EGL_CONTEXT_OPENGL_CORE_PROFILE_BIT,
                                         EGL_NONE};
    EGLContext context =
        eglCreateContext(candidate.display, config, EGL_NO_CONTEXT, context_attributes);
    if (context == EGL_NO_CONTEXT) {
      fail("eglCreateContext(OpenGL 3.3 core)");
      continue;
    }
    if (!eglMakeCurrent(candidate.display, EGL_NO_SURFACE, EGL_NO_SURFACE, context)) {
      fail("eglMakeCurrent without a surface");
      eglDestroyContext(candidate.display, context);
      continue;
    }
    std::unique_ptr<EglContext> result(new EglContext());
    result->display_ = candidate.display;
    result->context_ = context;
    result->platform_ = candidate.platform;
    const char* renderer = reinterpret_cast<const char*>(glGetString(GL_RENDERER));
    const char* version = reinterpret_cast<const char*>(glGetString(GL_VERSION));
    result->description_ =
        fmt::format("{} | OpenGL {}", renderer ? renderer : "?", version ? version : "?");
    result->software_ = renderer != nullptr && is_software_renderer(renderer);
    return result;
  }
  *error = "cannot create an OpenGL 3.3 context: " + failures;
  return nullptr;
}

bool EglContext::make_current() {
  return eglMakeCurrent(display_, EGL_NO_SURFACE, EGL_NO_SURFACE, context_) == EGL_TRUE;
}

EglContext::~EglContext() {
  if (display_ == nullptr) return;
  if (eglGetCurrentContext() == context_)
    eglMakeCurrent(display_, EGL_NO_SURFACE, EGL_NO_SURFACE, EGL_NO_CONTEXT);
  if (context_ != nullptr) eglDestroyContext(display_, context_);
  // No eglTerminate: an EGL display is one per platform and device, shared by every context
  // on it, and terminating it would end the others too.
}

}  // namespace storey::renderer
