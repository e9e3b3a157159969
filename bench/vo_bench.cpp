// Stereo visual odometry through the transitions of a simulated run, against its truth: frame
// pairs alone beside the windowed bundle adjustment of several window sizes, in one run.
// Per frame pair: the camera motion's translation and rotation error; per transition (pairs
// chained, where every pair has a motion): the climb's error and the end position's. Prints
// figures; never fails on time.
#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>

#include "storey/core/angles.hpp"
#include "storey/core/dataset.hpp"
#include "storey/core/time_series.hpp"
#include "storey/slam/mapping.hpp"
#include "storey/slam/visual_odometry.hpp"

namespace fs = std::filesystem;
using namespace storey;

namespace {

Eigen::Isometry3d pose_of(const Pose3& p) {
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.linear() = rotation_rpy(p.roll, p.pitch, p.yaw);
  t.translation() = Eigen::Vector3d(p.x, p.y, p.z);
  return t;
}

// The truth sample nearest a time (truth is written at every sensor time).
const TruthSample& truth_at(const Dataset& d, double t) {
  return d.truth[storey::nearest_index(d.truth, t)];
}

double angle_of(const Eigen::Matrix3d& r) {
  return Eigen::AngleAxisd(r).angle();
}

struct Figures {
  std::vector<double> translation, rotation;  // per pair, m and rad
  std::vector<double> climb, end;             // per chained transition, m
  // Over the measured pairs of the transitions that climb (up) and descend (down): the sum of
  // each pair's climb error in the world (its motion from the truth's first camera pose) and of
  // the truth's climb, for the bias as a share of the climb.
  double up_error = 0.0, up_climb = 0.0, down_error = 0.0, down_climb = 0.0;
  int pairs = 0, measured = 0;
  double seconds = 0.0;
};

double rms(const std::vector<double>& v) {
  double s = 0.0;
  for (double x : v) s += x * x;
  return v.empty() ? 0.0 : std::sqrt(s / static_cast<double>(v.size()));
}

double largest(const std::vector<double>& v) {
  double m = 0.0;
  for (double x : v) m = std::max(m, std::abs(x));
  return m;
}

}  // namespace

// vo_bench [DATASET]: a simulated run (default out/survey, which tools/demo.sh makes).
int main(int argc, char** argv) {
  const fs::path directory =
      argc > 1 ? fs::path(argv[1]) : fs::path(STOREY_SOURCE_DIR) / "out" / "survey";
  DiagnosticList diagnostics;
  const std::optional<Dataset> run = read_dataset(directory, diagnostics);
  if (!run) {
    fmt::print(stderr, "{}", diagnostics.to_string());
    return 1;
  }
  if (run->truth.empty() || run->imu.empty() || run->stereo.empty()) {
    fmt::print(stderr, "{}: needs truth, IMU readings and stereo frames (a simulated run)\n",
               directory.string());
    return 1;
  }
  const CameraCalibration& calibration = run->calibration.camera;
  const Eigen::Isometry3d camera = camera_in_robot(calibration);
  const std::vector<slam::ScanInput> inputs = slam::scan_inputs(*run);
  const std::vector<slam::Transition> transitions =
      slam::detect_transitions(run->imu, slam::TransitionOptions{});
  // Each transition's frames, read once: the last at or before its start to the first at or
  // after its end, as storey map takes them.
  std::vector<std::vector<const StereoFrame*>> frames_of;
  std::vector<std::vector<std::optional<slam::StereoImage>>> images_of;
  std::vector<std::vector<Eigen::Isometry3d>> predictions_of;
  for (const slam::Transition& tr : transitions) {
    std::vector<const StereoFrame*> frames;
    for (const StereoFrame& f : run->stereo) {
      if (f.timestamp <= tr.start) {
        frames.assign(1, &f);
      } else {
        frames.push_back(&f);
        if (f.timestamp >= tr.end) break;
      }
    }
    std::vector<std::optional<slam::StereoImage>> images;
    for (const StereoFrame* f : frames) images.push_back(slam::read_stereo_image(directory, *f));
    std::vector<Eigen::Isometry3d> predictions;
    for (std::size_t k = 1; k < frames.size(); ++k)
      predictions.push_back(slam::predicted_camera_motion(
          inputs, run->imu, calibration, frames[k - 1]->timestamp, frames[k]->timestamp));
    predictions_of.push_back(std::move(predictions));
    frames_of.push_back(std::move(frames));
    images_of.push_back(std::move(images));
  }
  fmt::print(
      "{}: {} transitions, {} stereo frames through them, {}x{} camera\n", directory.string(),
      transitions.size(),
      [&] {
        std::size_t n = 0;
        for (const auto& f : frames_of) n += f.size();
        return n;
      }(),
      calibration.width, calibration.height);
  fmt::print("{:<16} {:>6} {:>9} {:>11} {:>11} {:>10} {:>12} {:>12} {:>11} {:>9} {:>8} {:>8}\n",
             "method", "pairs", "measured", "pair rms mm", "pair max mm", "pair deg",
             "climb rms mm", "climb max mm", "end rms mm", "ms/frame", "up %", "down %");
  for (const auto& [window, predicted] : std::vector<std::pair<int, bool>>{
           {0, false}, {0, true}, {2, true}, {3, true}, {5, true}, {9, true}}) {
    slam::VisualOdometryOptions options;
    options.bundle_window = window;
    Figures f;
    std::size_t frames = 0;
    for (std::size_t i = 0; i < transitions.size(); ++i) {
      const auto& stamps = frames_of[i];
      const auto start = std::chrono::steady_clock::now();
      const std::vector<std::optional<slam::StereoMotion>> motions =
          slam::sequence_motion(images_of[i], calibration, options,
                                predicted ? predictions_of[i] : std::vector<Eigen::Isometry3d>{});
      f.seconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
      frames += stamps.size();
      Eigen::Isometry3d chain = Eigen::Isometry3d::Identity();
      bool whole = !motions.empty();
      for (std::size_t k = 0; k < motions.size(); ++k) {
        ++f.pairs;
        if (!motions[k]) {
          whole = false;
          continue;
        }
        ++f.measured;
        const Eigen::Isometry3d a = pose_of(truth_at(*run, stamps[k]->timestamp).pose) * camera;
        const Eigen::Isometry3d b = pose_of(truth_at(*run, stamps[k + 1]->timestamp).pose) * camera;
        const Eigen::Isometry3d truth = a.inverse() * b;
        const Eigen::Isometry3d error = truth.inverse() * motions[k]->camera_motion;
        const double dz = b.translation().z() - a.translation().z();
        const double dz_error =
            (a * motions[k]->camera_motion).translation().z() - b.translation().z();
        const bool up = pose_of(truth_at(*run, stamps.back()->timestamp).pose).translation().z() >
                        pose_of(truth_at(*run, stamps.front()->timestamp).pose).translation().z();
        (up ? f.up_error : f.down_error) += dz_error;
        (up ? f.up_climb : f.down_climb) += dz;
        f.translation.push_back(error.translation().norm());
        f.rotation.push_back(angle_of(error.linear()));
        chain = chain * motions[k]->camera_motion;
      }
      if (whole) {
        const Eigen::Isometry3d a =
            pose_of(truth_at(*run, stamps.front()->timestamp).pose) * camera;
        const Eigen::Isometry3d b = pose_of(truth_at(*run, stamps.back()->timestamp).pose) * camera;
        const Eigen::Isometry3d estimate = a * chain;
        f.climb.push_back(estimate.translation().z() - b.translation().z());
        f.end.push_back((estimate.translation() - b.translation()).norm());
      }
    }
    const std::string name = window < 2 ? (predicted ? "pairs, predicted" : "pairs")
                                        : fmt::format("bundle, {} frames", window);
    const auto share = [](double error, double climb) {
      return std::abs(climb) > 1e-6 ? 100.0 * error / std::abs(climb) : 0.0;
    };
    fmt::print(
        "{:<16} {:>6} {:>9} {:>11.1f} {:>11.1f} {:>10.3f} {:>12.1f} {:>12.1f} {:>11.1f} {:>9.1f} "
        "{:>+8.2f} {:>+8.2f}\n",
        name, f.pairs, f.measured, 1000.0 * rms(f.translation), 1000.0 * largest(f.translation),
        rms(f.rotation) * 180.0 / kPi, 1000.0 * rms(f.climb), 1000.0 * largest(f.climb),
        1000.0 * rms(f.end),
        1000.0 * f.seconds / static_cast<double>(std::max<std::size_t>(1, frames)),
        share(f.up_error, f.up_climb), share(f.down_error, f.down_climb));
  }
  fmt::print(
      "climb and end: per transition whose pairs all have a motion, from the truth's "
      "first camera pose; up and down %: the measured pairs' climb error over their climb, on the "
      "transitions that go up and down (+: too far up)\n");
  return 0;
}
