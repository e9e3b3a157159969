// Compile benchmark: generated scene scripts of 1k, 10k and 100k elements (walls, boxes,
// furniture) to .glb, in both layouts. Each size runs in a child process so that its peak
// memory (wait4's ru_maxrss) is its own. Prints a table; never fails on time.
//   compile_bench            all sizes
//   compile_bench N [N...]   chosen sizes
//   compile_bench --layout elements|merged ...   one layout only
#include <fmt/format.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "bench_scenes.hpp"
#include "storey/script/compile.hpp"
#include "storey/script/scene.hpp"

namespace {

using Clock = std::chrono::steady_clock;

double seconds(Clock::time_point a, Clock::time_point b) {
  return std::chrono::duration<double>(b - a).count();
}

// Runs one size and layout in this process; writes its timings (s) and .glb size (bytes) to `out`.
int run_one(int elements, storey::script::GltfLayout layout, int out) {
  const auto t0 = Clock::now();
  const std::string script = storey::bench::generated_building(elements);
  const auto t1 = Clock::now();
  storey::DiagnosticList diagnostics;
  auto scene = storey::script::load_scene_from_string(script, "bench.scene",
                                                      storey::script::LoadOptions{}, diagnostics);
  if (!scene) {
    std::fputs(diagnostics.to_string().c_str(), stderr);
    return 1;
  }
  const auto t2 = Clock::now();
  storey::script::CompileOptions options;
  options.layout = layout;
  auto asset = storey::script::compile_scene(*scene, options, diagnostics);
  if (!asset) return 1;
  const auto t3 = Clock::now();
  const std::string glb = storey::script::encode_glb(*asset);
  const auto t4 = Clock::now();
  (void)t0;
  const std::string row = fmt::format("{} {} {} {} {}", seconds(t1, t2), seconds(t2, t3),
                                      seconds(t3, t4), seconds(t1, t4), glb.size());
  return ::write(out, row.data(), row.size()) == static_cast<ssize_t>(row.size()) ? 0 : 1;
}

}  // namespace

int main(int argc, char** argv) {
  std::vector<int> sizes;
  std::vector<storey::script::GltfLayout> layouts = {storey::script::GltfLayout::kElements,
                                                     storey::script::GltfLayout::kMerged};
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    if (arg == "--layout" && i + 1 < argc) {
      const std::string name = argv[++i];
      layouts = {name == "merged" ? storey::script::GltfLayout::kMerged
                                  : storey::script::GltfLayout::kElements};
    } else {
      sizes.push_back(std::atoi(argv[i]));
    }
  }
  if (sizes.empty()) sizes = {1000, 10000, 100000};
  std::printf(
      "storey compile benchmark: generated scripts to .glb (script generation not timed)\n");
  std::printf("%8s %8s %9s %9s %9s %10s %9s %10s %12s\n", "elements", "layout", "load_s", "build_s",
              "glb_s", "total_s", "glb_MB", "peak_MB", "us/element");
  for (int n : sizes) {
    for (auto layout : layouts) {
      int pipe_fd[2];
      if (::pipe(pipe_fd) != 0) return 1;
      const pid_t child = ::fork();
      if (child == 0) {
        ::close(pipe_fd[0]);
        std::_Exit(run_one(n, layout, pipe_fd[1]));
      }
      ::close(pipe_fd[1]);
      char buffer[512];
      const ssize_t got = ::read(pipe_fd[0], buffer, sizeof buffer - 1);
      ::close(pipe_fd[0]);
      int status = 0;
      rusage usage{};
      ::wait4(child, &status, 0, &usage);
      if (got <= 0 || !WIFEXITED(status) || WEXITSTATUS(status) != 0) {
        std::printf("%8d failed\n", n);
        continue;
      }
      buffer[got] = '\0';
      double load = 0, build = 0, glb = 0, total = 0, bytes = 0;
      if (std::sscanf(buffer, "%lf %lf %lf %lf %lf", &load, &build, &glb, &total, &bytes) != 5)
        return 1;
      std::printf("%8d %8s %9.3f %9.3f %9.3f %10.3f %9.1f %10.1f %12.2f\n", n,
                  layout == storey::script::GltfLayout::kMerged ? "merged" : "elements", load,
                  build, glb, total, bytes / 1e6, usage.ru_maxrss / 1024.0, total * 1e6 / n);
    }
  }
  return 0;
}
