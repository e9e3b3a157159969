// 2D SLAM on every shared SLAM-corrected log (shared/data/carmen/*-corrected.log.gz), their
// poses taken as the truth, at four odometries: exact (the truth itself), the simulator's noise
// model (storey/core/odometry_noise.hpp), and issue 19's step model at its moderate and harsh
// levels, each with seeds 1 .. N and the default settings. One line a run (ATE rms and max after
// a rigid fit, RPE over 1 m, wall time, times real time where the log's clock allows, peak
// memory, the time per scan over the first and the last tenth of the log), then per log and
// noise the median and the worst, against issue 19's bound (max(2 x the exact ATE, 0.10 m)) and
// GMapping's figure. Each run is a child process, so that its peak memory is its own. Prints
// figures; never fails on them.
#include <fmt/format.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <chrono>
#include <cstring>
#include <filesystem>
#include <map>
#include <optional>

#include "storey/core/angles.hpp"
#include "storey/core/dataset.hpp"
#include "storey/core/file_io.hpp"
#include "storey/core/level_maps.hpp"
#include "storey/core/odometry_noise.hpp"
#include "storey/core/statistics.hpp"
#include "storey/slam/evaluation.hpp"
#include "storey/slam/options.hpp"
#include "storey/slam/slam_2d.hpp"

namespace fs = std::filesystem;
using namespace storey;

namespace {

// GMapping (30 particles) on the same logs and the moderate noise, seed 1, as issue 19 measured
// it back to back: ATE rms, m.
const std::map<std::string, double> kGmappingModerate = {
    {"aces", 1.65},         {"freiburg-079", 3.38}, {"seattle", 0.12}, {"fhw", 0.55},
    {"freiburg-101", 1.76}, {"edmonton", 1.58},     {"orebro", 0.40}};

struct RunResult {
  bool ok = false;
  std::size_t scans = 0;
  double odometry_ate = 0, ate = 0, ate_max = 0, rpe = 0, rpe_deg = 0, seconds = 0;
  double data_seconds = 0;           // 0: the log has no usable clock
  double first_ms = 0, last_ms = 0;  // per scan, over the first and the last tenth
  std::size_t loops = 0, rejected = 0;
  double loop_seconds = 0, optimization_seconds = 0;
  double peak_mb = 0;
  char error[200] = {};
};

std::string log_name(const fs::path& path) {
  std::string name = path.filename().string();
  return name.substr(0, name.find("-corrected"));
}

std::vector<Eigen::Vector2d> positions(const std::vector<Pose2>& poses) {
  std::vector<Eigen::Vector2d> out;
  for (const Pose2& p : poses) out.emplace_back(p.x, p.y);
  return out;
}

RunResult run_one(const fs::path& path, const std::string& noise, int seed,
                  const slam::Slam2dOptions& options, const fs::path& maps, int worst_steps) {
  RunResult r;
  Dataset log;
  DiagnosticList diagnostics;
  if (!read_carmen_log(path, &log, diagnostics)) {
    std::snprintf(r.error, sizeof r.error, "%s", diagnostics.to_string().substr(0, 199).c_str());
    return r;
  }
  std::vector<Pose2> truth;
  for (const LaserScan& s : log.laser) truth.push_back(s.odometry);
  const auto u = static_cast<std::uint64_t>(seed);
  if (noise == "sim")
    add_odometry_noise(&log, OdometryNoise{}, u);
  else if (noise == "moderate")
    add_step_odometry_noise(&log, moderate_step_noise(), u);
  else if (noise == "harsh")
    add_step_odometry_noise(&log, harsh_step_noise(), u);
  std::vector<Pose2> odometry;
  for (const LaserScan& s : log.laser) odometry.push_back(s.odometry);
  r.odometry_ate = slam::planar_ate(positions(odometry), positions(truth)).rmse;
  const ScanClock clock = scan_clock(log.laser);
  r.data_seconds = clock.usable ? clock.seconds : 0.0;
  std::vector<double> done_at(log.laser.size() + 1, 0.0);
  const auto start = std::chrono::steady_clock::now();
  slam::SlamStatistics stats;
  OccupancyGrid map(0.05, Eigen::Vector2d::Zero(), 1, 1);
  const slam::TimedTrajectory t = slam::run_slam_2d(
      log, options, &stats, maps.empty() ? nullptr : &map, 0.05, [&](std::size_t n) {
        if (n < done_at.size())
          done_at[n] =
              std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
      });
  r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  std::vector<Pose2> estimate;
  for (const slam::Rigid2& p : t.poses) estimate.push_back(p.to_pose());
  if (estimate.size() != truth.size()) {
    std::snprintf(r.error, sizeof r.error, "%zu poses for %zu scans", estimate.size(),
                  truth.size());
    return r;
  }
  if (worst_steps > 0) {
    // The steps whose heading change differs most from the truth's, beside odometry's error
    // there: where a run broke.
    std::vector<std::pair<double, std::size_t>> steps;
    for (std::size_t i = 1; i < estimate.size(); ++i) {
      const double e = wrap_angle((estimate[i].theta - estimate[i - 1].theta) -
                                  (truth[i].theta - truth[i - 1].theta));
      steps.push_back({std::abs(e), i});
    }
    std::sort(steps.rbegin(), steps.rend());
    steps.resize(std::min(steps.size(), static_cast<std::size_t>(worst_steps)));
    for (const auto& [error, i] : steps)
      std::fprintf(stderr,
                   "  %s %s %d, step %zu: heading off by %.2f deg (true turn %.1f deg over %.2f "
                   "m; odometry off by %.2f deg)\n",
                   log_name(path).c_str(), noise.c_str(), seed, i, error * kDegreesPerRadian,
                   wrap_angle(truth[i].theta - truth[i - 1].theta) * kDegreesPerRadian,
                   std::hypot(truth[i].x - truth[i - 1].x, truth[i].y - truth[i - 1].y),
                   wrap_angle((odometry[i].theta - odometry[i - 1].theta) -
                              (truth[i].theta - truth[i - 1].theta)) *
                       kDegreesPerRadian);
  }
  const slam::PlanarAte ate = slam::planar_ate(positions(estimate), positions(truth));
  const slam::PlanarRpe rpe = slam::planar_rpe(estimate, truth, 1.0);
  r.scans = log.laser.size();
  r.ate = ate.rmse;
  r.ate_max = ate.max;
  r.rpe = rpe.translation_rmse;
  r.rpe_deg = rpe.rotation_rmse * kDegreesPerRadian;
  const std::size_t tenth = std::max<std::size_t>(r.scans / 10, 1);
  if (r.scans >= 20) {
    r.first_ms = 1e3 * (done_at[tenth] - done_at[0]) / static_cast<double>(tenth);
    r.last_ms = 1e3 * (done_at[r.scans] - done_at[r.scans - tenth]) / static_cast<double>(tenth);
  }
  r.loops = stats.loop_closures;
  r.rejected = stats.rejected_loop_closures;
  r.loop_seconds = stats.loop_seconds;
  r.optimization_seconds = stats.optimization_seconds;
  if (!maps.empty()) {
    std::vector<TimedPose> trajectory;
    for (std::size_t i = 0; i < estimate.size(); ++i)
      trajectory.push_back({t.timestamps[i], estimate[i]});
    const std::vector<unsigned char> png = trajectory_png(map, trajectory);
    std::string why;
    if (!write_file_atomically(maps / fmt::format("{}_{}_{}.png", log_name(path), noise, seed),
                               std::string(png.begin(), png.end()), &why))
      std::fprintf(stderr, "%s\n", why.c_str());
  }
  r.ok = true;
  return r;
}

// run_one in a child process: its result through a pipe, its peak memory from wait4.
RunResult run_in_child(const fs::path& path, const std::string& noise, int seed,
                       const slam::Slam2dOptions& options, const fs::path& maps, int worst_steps) {
  int fds[2];
  RunResult r;
  if (pipe(fds) != 0) {
    std::snprintf(r.error, sizeof r.error, "pipe: %s", std::strerror(errno));
    return r;
  }
  std::fflush(stdout);
  const pid_t pid = fork();
  if (pid == 0) {
    close(fds[0]);
    const RunResult result = run_one(path, noise, seed, options, maps, worst_steps);
    const ssize_t written = write(fds[1], &result, sizeof result);
    _exit(written == static_cast<ssize_t>(sizeof result) ? 0 : 1);
  }
  close(fds[1]);
  if (pid < 0) {
    close(fds[0]);
    std::snprintf(r.error, sizeof r.error, "fork: %s", std::strerror(errno));
    return r;
  }
  std::size_t got = 0;
  auto* bytes = reinterpret_cast<char*>(&r);
  while (got < sizeof r) {
    const ssize_t n = read(fds[0], bytes + got, sizeof r - got);
    if (n <= 0) break;
    got += static_cast<std::size_t>(n);
  }
  close(fds[0]);
  int status = 0;
  rusage usage{};
  wait4(pid, &status, 0, &usage);
  if (got != sizeof r) {
    r = RunResult{};
    std::snprintf(r.error, sizeof r.error, "the run died (status %d)", status);
  }
  r.peak_mb = static_cast<double>(usage.ru_maxrss) / 1024.0;
  return r;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"2D SLAM on the shared SLAM-corrected logs with odometry noise of several shapes"};
  std::string config, logs_filter, maps_dir;
  std::vector<std::string> noises = {"exact", "sim", "moderate", "harsh"};
  int seeds = 5, first_seed = 1, worst_steps = 0;
  app.add_option("--config", config, "settings of storey map --config (defaults without)");
  app.add_option("--logs", logs_filter, "only the logs whose name holds this");
  app.add_option("--noise", noises, "exact, sim, moderate, harsh")->delimiter(',');
  app.add_option("--seeds", seeds, "seeds 1 .. N of each noise")->check(CLI::Range(1, 1000));
  app.add_option("--first-seed", first_seed, "seeds first .. first + N - 1 (held-out checks)")
      ->check(CLI::Range(1, 1000000));
  app.add_option("--maps", maps_dir, "a directory for each run's map PNG");
  app.add_option("--worst-steps", worst_steps,
                 "print each run's N steps whose heading is furthest off (to stderr)")
      ->check(CLI::Range(0, 100000));
  CLI11_PARSE(app, argc, argv);
  slam::Slam2dOptions options;
  DiagnosticList d;
  if (!config.empty() && !slam::read_slam_options(config, &options, d)) {
    fmt::print(stderr, "{}", d.to_string());
    return 2;
  }
  const fs::path data = fs::path(STOREY_SOURCE_DIR) / ".." / "shared" / "data" / "carmen";
  std::vector<fs::path> logs;
  std::error_code ec;
  for (const fs::directory_entry& e : fs::directory_iterator(data, ec)) {
    const std::string name = e.path().filename().string();
    if (name.find("-corrected.log") != std::string::npos &&
        name.find(logs_filter) != std::string::npos)
      logs.push_back(e.path());
  }
  std::sort(logs.begin(), logs.end());
  if (logs.empty()) {
    fmt::print("{}: no SLAM-corrected logs; nothing measured\n", data.string());
    return 0;
  }
  if (!maps_dir.empty()) fs::create_directories(maps_dir, ec);
  fmt::print(
      "{:<13} {:<8} {:>4} {:>5} {:>8} {:>8} {:>8} {:>7} {:>7} {:>7} {:>7} {:>6} {:>7} "
      "{:>7} {:>5} {:>6} {:>6}\n",
      "log", "noise", "seed", "scans", "odom m", "ATE m", "max m", "RPE m", "RPE deg", "wall s",
      "x real", "MB", "ms/scan", "at end", "loops", "loop s", "opt s");
  struct Key {
    std::string log, noise;
    bool operator<(const Key& o) const { return std::tie(log, noise) < std::tie(o.log, o.noise); }
  };
  std::map<Key, std::vector<double>> ates;
  for (const fs::path& path : logs) {
    const std::string name = log_name(path);
    for (const std::string& noise : noises) {
      const int n = noise == "exact" ? 1 : seeds;
      const int first = noise == "exact" ? 1 : first_seed;
      for (int seed = first; seed < first + n; ++seed) {
        const RunResult r = run_in_child(path, noise, seed, options, maps_dir, worst_steps);
        if (!r.ok) {
          fmt::print("{:<13} {:<8} {:>4} failed: {}\n", name, noise, seed, r.error);
          continue;
        }
        const std::string real =
            r.data_seconds > 0.0 ? fmt::format("{:.0f}", r.data_seconds / r.seconds) : "-";
        fmt::print(
            "{:<13} {:<8} {:>4} {:>5} {:>8.3f} {:>8.4f} {:>8.3f} {:>7.4f} {:>7.3f} "
            "{:>7.2f} {:>7} {:>6.1f} {:>7.2f} {:>7.2f} {:>5} {:>6.2f} {:>6.2f}\n",
            name, noise, seed, r.scans, r.odometry_ate, r.ate, r.ate_max, r.rpe, r.rpe_deg,
            r.seconds, real, r.peak_mb, r.first_ms, r.last_ms, r.loops - r.rejected, r.loop_seconds,
            r.optimization_seconds);
        ates[{name, noise}].push_back(r.ate);
      }
    }
  }
  fmt::print("\nper log and noise: ATE rms median and worst (m); bound = max(2 x exact, 0.10 m)\n");
  fmt::print("{:<13} {:<8} {:>5} {:>8} {:>8} {:>8} {:>10} {:>10}\n", "log", "noise", "runs",
             "median", "worst", "bound", "in bound", "GMapping");
  std::size_t runs_in = 0, runs = 0;
  for (const auto& [key, v] : ates) {
    const auto exact = ates.find({key.log, "exact"});
    const double bound = exact == ates.end() ? 0.10 : std::max(2.0 * exact->second.front(), 0.10);
    const auto in = static_cast<std::size_t>(
        std::count_if(v.begin(), v.end(), [&](double a) { return a <= bound; }));
    const auto g = kGmappingModerate.find(key.log);
    const std::string gmapping = key.noise == "moderate" && g != kGmappingModerate.end()
                                     ? fmt::format("{:.2f}", g->second)
                                     : "";
    fmt::print("{:<13} {:<8} {:>5} {:>8.4f} {:>8.4f} {:>8.4f} {:>7}/{:<2} {:>10}\n", key.log,
               key.noise, v.size(), median(v), *std::max_element(v.begin(), v.end()), bound, in,
               v.size(), gmapping);
    if (key.noise != "exact") {
      runs_in += in;
      runs += v.size();
    }
  }
  fmt::print("noisy runs within their bound: {} of {}\n", runs_in, runs);
  return 0;
}
