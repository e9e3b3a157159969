// Render benchmark: frames per second of storey's off-screen renderer on the example building
// and on the 100k-element generated building, with read-back through 1 or 3 pixel buffers,
// with and without multisampling, and with PNGs written by the threaded frame writer.
// Prints a table; never fails on time. bench/render_bench.sh runs three.js beside it.
//   render_bench [--size WxH] [--frames N] [--elements N]
//   render_bench --write-generated FILE.scene [--elements N]   writes the generated script
#include <fmt/format.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <vector>

#include "bench_scenes.hpp"
#include "storey/core/angles.hpp"
#include "storey/core/file_io.hpp"
#include "storey/renderer/walkthrough.hpp"

namespace {

namespace fs = std::filesystem;
namespace r = storey::renderer;
using Clock = std::chrono::steady_clock;

// The camera turned by a fifth of a degree per frame about the vertical, so that no two frames
// are the same.
std::vector<r::Camera> turning(const r::Camera& start, int frames) {
  std::vector<r::Camera> cameras;
  for (int i = 0; i < frames; ++i) {
    r::Camera c = start;
    const Eigen::Matrix3d turn =
        Eigen::AngleAxisd(i * 0.2 * storey::kRadiansPerDegree, Eigen::Vector3d::UnitY())
            .toRotationMatrix();
    c.world.block<3, 3>(0, 0) = turn * start.world.block<3, 3>(0, 0);
    cameras.push_back(c);
  }
  return cameras;
}

struct Config {
  const char* name;
  int msaa;
  int ring;
  bool png;
};

}  // namespace

int main(int argc, char** argv) {
  int width = 1280, height = 720, frames = 60, elements = 100000;
  std::string write_generated;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--size" && i + 1 < argc)
      std::sscanf(argv[++i], "%dx%d", &width, &height);
    else if (a == "--frames" && i + 1 < argc)
      frames = std::atoi(argv[++i]);
    else if (a == "--elements" && i + 1 < argc)
      elements = std::atoi(argv[++i]);
    else if (a == "--write-generated" && i + 1 < argc)
      write_generated = argv[++i];
    else {
      std::fprintf(stderr,
                   "usage: render_bench [--size WxH] [--frames N] [--elements N] "
                   "[--write-generated FILE.scene]\n");
      return 2;
    }
  }
  const fs::path dir = fs::temp_directory_path() / "storey_render_bench";
  fs::create_directories(dir);
  const fs::path generated =
      write_generated.empty() ? dir / "generated.scene" : fs::path(write_generated);
  std::string why;
  if (!storey::write_file_atomically(generated, storey::bench::generated_building(elements),
                                     &why)) {
    std::fprintf(stderr, "%s: error: %s\n", generated.c_str(), why.c_str());
    return 2;
  }
  if (!write_generated.empty()) return 0;

  storey::DiagnosticList made;
  auto context = r::EglContext::create({}, made);
  if (!context) {
    std::fputs(made.to_string().c_str(), stderr);
    return 2;
  }
  std::printf("storey render benchmark, %dx%d, %d frames per row, on %s (EGL %s)\n", width, height,
              frames, context->description().c_str(), context->platform().c_str());
  std::printf("%-22s %-26s %9s %10s %7s %11s\n", "scene", "configuration", "frames/s", "ms/frame",
              "draws", "triangles");

  struct Scene {
    std::string name;
    fs::path file;
    std::string view;
  };
  const std::vector<Scene> scenes = {
      {"example building", fs::path(STOREY_SOURCE_DIR) / "examples/test-site/test-site.scene",
       "lab_entrance"},
      {fmt::format("generated {}k", elements / 1000), generated, ""},
  };
  const std::vector<Config> configs = {
      {"read back, 1 buffer", 1, 1, false},      {"read back, 3 buffers", 1, 3, false},
      {"read back, 3 buffers, 4x", 4, 3, false}, {"PNG files, 1 buffer", 1, 1, true},
      {"PNG files, 3 buffers", 1, 3, true},
  };
  std::vector<std::pair<std::string, double>> summary;  // read back, 3 buffers, no MSAA
  for (const Scene& s : scenes) {
    storey::DiagnosticList diagnostics;
    const auto load_start = Clock::now();
    std::optional<r::Model> model = r::load_input(s.file, diagnostics);
    if (!model) {
      std::fputs(diagnostics.to_string().c_str(), stderr);
      return 2;
    }
    const double load_s = std::chrono::duration<double>(Clock::now() - load_start).count();
    r::Camera camera = r::fit_camera(*model);
    if (!s.view.empty()) camera = *r::view_camera(*model, s.view, diagnostics);
    const std::vector<r::Camera> cameras = turning(camera, frames);
    for (const Config& c : configs) {
      r::RenderOptions o;
      o.width = width;
      o.height = height;
      o.msaa = c.msaa;
      o.frames_in_flight = c.ring;
      auto renderer = r::Renderer::create(*model, o, {s.name, 0, 0}, made);
      if (!renderer) {
        std::fputs(made.to_string().c_str(), stderr);
        return 2;
      }
      renderer->render_one(cameras.front());  // warm up
      std::unique_ptr<r::FrameWriter> writer;
      if (c.png) {
        r::FrameOutputOptions out;
        out.directory = dir / "frames";
        storey::Diagnostic write_error;
        writer = r::FrameWriter::create(out, width, height, &write_error);
        if (!writer) return 2;
      }
      const auto start = Clock::now();
      std::size_t bytes = 0;
      renderer->render(cameras, 0, [&](r::Frame&& f) {
        bytes += f.color.size();
        if (writer) writer->write(std::move(f));
      });
      storey::Diagnostic write_error;
      if (writer && !writer->finish(&write_error)) return 2;
      const double seconds = std::chrono::duration<double>(Clock::now() - start).count();
      std::printf("%-22s %-26s %9.1f %10.2f %7zu %11zu\n", s.name.c_str(), c.name, frames / seconds,
                  1000.0 * seconds / frames, renderer->draw_calls_per_frame(),
                  model->triangle_count());
      if (bytes == 0) return 1;
      if (c.ring == 3 && c.msaa == 1 && !c.png) summary.push_back({s.name, frames / seconds});
    }
    std::printf("%-22s %-26s %9.2f s to load and build\n", s.name.c_str(), "", load_s);
  }
  fs::remove_all(dir / "frames");
  // For bench/render_bench.sh: the row compared with three.js.
  for (const auto& [name, fps] : summary) std::printf("summary\t%s\t%.2f\n", name.c_str(), fps);
  return 0;
}
