#include "storey/slam/mapping.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <map>
#include <memory>

#include "storey/core/angles.hpp"
#include "storey/core/time_series.hpp"

namespace storey::slam {
namespace {

// The robot's odometry pose at time t, interpolated between scans (their poses are in order).
Rigid2 odometry_at(const std::vector<ScanInput>& inputs, double t) {
  if (inputs.empty()) return {};
  if (t <= inputs.front().scan->timestamp) return inputs.front().odometry;
  // The first scan at or after t.
  const auto it =
      std::lower_bound(inputs.begin() + 1, inputs.end(), t,
                       [](const ScanInput& in, double time) { return in.scan->timestamp < time; });
  if (it == inputs.end()) return inputs.back().odometry;
  const std::size_t i = static_cast<std::size_t>(it - inputs.begin());
  const double t0 = inputs[i - 1].scan->timestamp, t1 = inputs[i].scan->timestamp;
  const double f = t1 > t0 ? (t - t0) / (t1 - t0) : 0.0;
  const Rigid2 a = inputs[i - 1].odometry, b = inputs[i].odometry;
  const Rigid2 d = a.inverse() * b;
  return a * Rigid2(d.translation() * f, d.theta() * f);
}

Eigen::Isometry3d planar(const Rigid2& r) {
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.linear() = rotation_rpy(0, 0, r.theta());
  t.translation() = Eigen::Vector3d(r.x(), r.y(), 0.0);
  return t;
}

double yaw_of(const Eigen::Matrix3d& r) {
  return std::atan2(r(1, 0), r(0, 0));
}

// The IMU's heading at time t: the circular mean of its readings within `window`; nullopt
// with none there.
std::optional<double> imu_yaw_at(const std::vector<ImuReading>& imu, double t, double window) {
  double s = 0.0, c = 0.0;
  int n = 0;
  for (const ImuReading& r : imu)
    if (std::abs(r.timestamp - t) <= window) {
      s += std::sin(r.yaw);
      c += std::cos(r.yaw);
      ++n;
    }
  if (n == 0) return std::nullopt;
  return std::atan2(s, c);
}

Eigen::Isometry3d attitude_at(const std::vector<ImuReading>& imu, double t) {
  Eigen::Isometry3d a = Eigen::Isometry3d::Identity();
  if (const ImuReading* r = nearest_reading(imu, t, Tie::kEarlier))
    a.linear() = rotation_rpy(r->roll, r->pitch, 0.0);
  return a;
}

// A camera's motion (optical frame, `camera` its pose on the robot) and the robot's motion in
// levelled frames, the IMU's attitude at either end taken out: each from the other.
Eigen::Isometry3d camera_motion_of(const Eigen::Isometry3d& levelled,
                                   const Eigen::Isometry3d& attitude0,
                                   const Eigen::Isometry3d& attitude1,
                                   const Eigen::Isometry3d& camera) {
  return camera.inverse() * attitude0.inverse() * levelled * attitude1 * camera;
}

Eigen::Isometry3d levelled_motion_of(const Eigen::Isometry3d& camera_motion,
                                     const Eigen::Isometry3d& attitude0,
                                     const Eigen::Isometry3d& attitude1,
                                     const Eigen::Isometry3d& camera) {
  return attitude0 * camera * camera_motion * camera.inverse() * attitude1.inverse();
}

}  // namespace

Eigen::Isometry3d dead_reckoning(const std::vector<ScanInput>& inputs,
                                 const std::vector<ImuReading>& imu, double t0, double t1) {
  // In the plane: increment by increment between the scans' odometry poses, each cos(pitch) of
  // its length on.
  std::vector<double> times{t0};
  auto it = std::upper_bound(inputs.begin(), inputs.end(), t0,
                             [](double t, const ScanInput& in) { return t < in.scan->timestamp; });
  for (; it != inputs.end() && it->scan->timestamp < t1; ++it) times.push_back(it->scan->timestamp);
  times.push_back(t1);
  Eigen::Isometry3d m = Eigen::Isometry3d::Identity();
  const Rigid2 start = odometry_at(inputs, t0);
  Rigid2 previous = start;
  const std::size_t first = imu.empty() ? 0 : first_at_or_after(imu, t0);
  std::size_t reading = first;
  for (std::size_t k = 1; k < times.size(); ++k) {
    const Rigid2 pose = odometry_at(inputs, times[k]);
    const Rigid2 d = previous.inverse() * pose;
    previous = pose;
    // The step's pitch: the mean of the IMU's readings within it, else the nearest one.
    double sum = 0.0;
    int n = 0;
    for (; reading < imu.size() && imu[reading].timestamp <= times[k]; ++reading) {
      sum += imu[reading].pitch;
      ++n;
    }
    double pitch = n > 0 ? sum / n : 0.0;
    if (n == 0)
      if (const ImuReading* near = nearest_reading(imu, 0.5 * (times[k - 1] + times[k])))
        pitch = near->pitch;
    m = m * planar(Rigid2(d.translation() * std::cos(pitch), d.theta()));
  }
  // The climb: the distance between the ends times the mean sine of the pitch over the span.
  // (Summed step by step instead, the test site's street came out 3.9 cm high, not 0.7 cm low,
  // and generated seed 15's storey 6 cm high.)
  double sum = 0.0;
  int n = 0;
  for (std::size_t k = first; k < imu.size() && imu[k].timestamp <= t1; ++k) {
    sum += std::sin(imu[k].pitch);
    ++n;
  }
  // `previous` is odometry at t1 now.
  const Rigid2 along = start.inverse() * previous;
  m.translation().z() = n > 0 ? -along.translation().norm() * sum / n : 0.0;
  return m;
}

std::pair<double, double> climb_bounds(const std::vector<ScanInput>& inputs,
                                       const std::vector<ImuReading>& imu, double t0, double t1) {
  const double along =
      (odometry_at(inputs, t0).inverse() * odometry_at(inputs, t1)).translation().norm();
  double low = 0.0, high = 0.0;
  bool any = false;
  const std::size_t first = imu.empty() ? 0 : nearest_index(imu, t0);
  for (std::size_t k = first; k < imu.size(); ++k) {
    const double climb = -along * std::sin(imu[k].pitch);
    low = any ? std::min(low, climb) : climb;
    high = any ? std::max(high, climb) : climb;
    any = true;
    if (imu[k].timestamp >= t1) break;
  }
  return {low, high};
}

Eigen::Isometry3d predicted_camera_motion(const std::vector<ScanInput>& inputs,
                                          const std::vector<ImuReading>& imu,
                                          const CameraCalibration& camera, double t0, double t1) {
  return camera_motion_of(dead_reckoning(inputs, imu, t0, t1), attitude_at(imu, t0),
                          attitude_at(imu, t1), camera_in_robot(camera));
}

std::vector<Transition> detect_transitions(const std::vector<ImuReading>& imu,
                                           const TransitionOptions& options) {
  std::vector<Transition> out;
  for (const ImuReading& r : imu) {
    if (std::abs(r.pitch) <= options.pitch_threshold) continue;
    if (!out.empty() && r.timestamp - out.back().end <= options.join_gap) {
      out.back().end = r.timestamp;
    } else {
      Transition t;
      t.start = t.end = r.timestamp;
      out.push_back(t);
    }
  }
  for (Transition& t : out) {
    t.start -= options.margin;
    t.end += options.margin;
  }
  // Widening may make neighbours touch: join them.
  std::vector<Transition> joined;
  for (const Transition& t : out) {
    if (!joined.empty() && t.start <= joined.back().end)
      joined.back().end = t.end;
    else
      joined.push_back(t);
  }
  return joined;
}

namespace {

// Warnings (scans out of time order) and the error of a recording with nothing to map.
bool check_recording(const Dataset& recording, const ScanClock& clock, const std::string& name,
                     DiagnosticList& diagnostics) {
  if (recording.laser.empty()) {
    diagnostics.error({name, 0, 0}, "no laser scans to map");
    return false;
  }
  if (!clock.usable) {
    diagnostics.warning({name, 0, 0},
                        fmt::format("the scans' timestamps are no clock ({}): the scans are mapped "
                                    "in the order recorded, and no durations or rates are given",
                                    clock.problem));
    return true;
  }
  if (clock.backwards > 0)
    diagnostics.warning({name, 0, 0},
                        fmt::format("{} scan(s) have a timestamp earlier than the scan before; "
                                    "mapped in the order recorded",
                                    clock.backwards));
  return true;
}

// Stretches of at least kStandingScans scans over which odometry did not move (a robot left
// standing, a log recorded with the wheels off): a warning each, as the motion filter keeps only
// one scan in filter.max_node_interval of them in the map.
void warn_standing_still(const std::vector<ScanInput>& inputs, const std::string& log,
                         DiagnosticList& diagnostics) {
  constexpr std::size_t kStandingScans = 600;
  constexpr std::size_t kMaxWarnings = 5;
  std::size_t warnings = 0, first = 0;
  for (std::size_t i = 1; i <= inputs.size(); ++i) {
    const bool moved = i == inputs.size() || [&] {
      const Rigid2 step = inputs[i - 1].odometry.inverse() * inputs[i].odometry;
      return !(step.translation().norm() < 1e-4 && std::abs(step.theta()) < 1e-5);
    }();
    if (!moved) continue;
    if (i - first >= kStandingScans && warnings++ < kMaxWarnings) {
      const LaserScan& a = *inputs[first].scan;
      const LaserScan& b = *inputs[i - 1].scan;
      diagnostics.warning(
          {log, a.line, 1},
          fmt::format("the robot stands still for {} scans ({:.0f} s of the log's clock) up to "
                      "line {}: they join the map once every filter.max_node_interval",
                      i - first, b.timestamp - a.timestamp, b.line));
    }
    first = i;
  }
}

// Odometry's motion between scans with the IMU's turn; the IMU's heading read at each scan from
// its two readings around it.
void fuse_imu_heading(const std::vector<ImuReading>& imu, std::vector<ScanInput>* inputs) {
  std::size_t k = 0;
  const auto yaw_at = [&](double t) {
    while (k + 1 < imu.size() && imu[k + 1].timestamp <= t) ++k;
    const ImuReading& a = imu[k];
    if (k + 1 >= imu.size() || t <= a.timestamp) return a.yaw;
    const ImuReading& b = imu[k + 1];
    const double f = (t - a.timestamp) / std::max(1e-9, b.timestamp - a.timestamp);
    return a.yaw + f * wrap_angle(b.yaw - a.yaw);
  };
  std::vector<ScanInput>& in = *inputs;
  Rigid2 fused = in.empty() ? Rigid2() : in.front().odometry;
  Rigid2 previous_odometry = fused;
  double previous_yaw = in.empty() ? 0.0 : yaw_at(in.front().scan->timestamp);
  for (std::size_t i = 1; i < in.size(); ++i) {
    const double yaw = yaw_at(in[i].scan->timestamp);
    const Rigid2 step = previous_odometry.inverse() * in[i].odometry;
    previous_odometry = in[i].odometry;
    fused = fused * Rigid2(step.translation(), wrap_angle(yaw - previous_yaw));
    previous_yaw = yaw;
    in[i].odometry = fused;
  }
}

// What a transition's motion is measured from: the recording, its scans (odometry with the
// IMU's heading) and where its stereo images are.
struct TransitionInputs {
  const Dataset& recording;
  const std::vector<ScanInput>& inputs;
  Eigen::Isometry3d camera;  // the camera in the robot frame
  const std::filesystem::path& dataset_directory;
};

// The motion through a transition by stereo visual odometry (Iocchi et al., IV.B): odometry from
// the start to the first frame and from the last frame to the end (on the level floor), the
// frames chained in between; a frame pair whose stereo motion odometry or the IMU contradicts
// (few features, a turn on the spot blurring the view) is measured by the IMU and odometry.
// Without frames at both ends, dead reckoning. Sets tr->frames and tr->fallback_pairs.
Eigen::Isometry3d chain_transition_motion(const TransitionInputs& in, const MappingOptions& options,
                                          Transition* tr, std::size_t* missing_frames) {
  const Dataset& recording = in.recording;
  const std::vector<ScanInput>& inputs = in.inputs;
  // The frames from the last at or before the start to the first at or after the end.
  std::vector<const StereoFrame*> frames;
  for (const StereoFrame& f : recording.stereo) {
    if (f.timestamp <= tr->start)
      frames.assign(1, &f);
    else if (f.timestamp < tr->end)
      frames.push_back(&f);
    else {
      frames.push_back(&f);
      break;
    }
  }
  const bool bracketed = frames.size() >= 2 && frames.front()->timestamp <= tr->start &&
                         frames.back()->timestamp >= tr->end;
  if (!bracketed) {
    tr->fallback_pairs = 1;
    return dead_reckoning(inputs, recording.imu, tr->start, tr->end);
  }
  Eigen::Isometry3d motion = planar(odometry_at(inputs, tr->start).inverse() *
                                    odometry_at(inputs, frames.front()->timestamp));
  std::vector<std::optional<StereoImage>> images;
  for (const StereoFrame* f : frames) {
    images.push_back(read_stereo_image(in.dataset_directory, *f));
    if (!images.back()) ++*missing_frames;
  }
  // Dead reckoning between each two frames, and the IMU's attitude at each: the prediction that
  // stereo starts from and the check of what it finds.
  std::vector<Eigen::Isometry3d> attitudes, reckoned, predictions;
  for (const StereoFrame* f : frames) attitudes.push_back(attitude_at(recording.imu, f->timestamp));
  for (std::size_t k = 1; k < frames.size(); ++k) {
    reckoned.push_back(
        dead_reckoning(inputs, recording.imu, frames[k - 1]->timestamp, frames[k]->timestamp));
    predictions.push_back(
        camera_motion_of(reckoned.back(), attitudes[k - 1], attitudes[k], in.camera));
  }
  std::vector<std::optional<StereoMotion>> stereo =
      sequence_motion(images, recording.calibration.camera, options.visual_odometry, predictions);
  // Pair k's stereo motion where it agrees with dead reckoning, in levelled frames (the IMU's
  // roll and pitch taken out at both ends), as the IMU-and-odometry motion is, so that the two
  // kinds compose along the chain.
  const auto agreeing_stereo = [&](std::size_t k) -> std::optional<Eigen::Isometry3d> {
    const std::optional<StereoMotion>& m = stereo[k - 1];
    if (!m) return std::nullopt;
    const Eigen::Isometry3d& odo = reckoned[k - 1];
    const Eigen::Isometry3d robot =
        levelled_motion_of(m->camera_motion, attitudes[k - 1], attitudes[k], in.camera);
    const double tolerance =
        options.levels.odometry_agreement +
        options.levels.odometry_agreement_per_metre * odo.translation().head<2>().norm();
    const double turn = std::abs(yaw_of(robot.linear()) - yaw_of(odo.linear()));
    const auto [low, high] =
        climb_bounds(inputs, recording.imu, frames[k - 1]->timestamp, frames[k]->timestamp);
    // Within the climbs dead reckoning allows, or near its mean climb.
    const double z = robot.translation().z();
    const bool climb_agrees = (z >= low && z <= high) || std::abs(z - odo.translation().z()) <=
                                                             options.levels.vertical_agreement;
    if ((robot.translation().head<2>() - odo.translation().head<2>()).norm() > tolerance ||
        !climb_agrees || turn > 0.2)
      return std::nullopt;
    return robot;
  };
  for (std::size_t k = 1; k < frames.size(); ++k) {
    if (const std::optional<Eigen::Isometry3d> visual = agreeing_stereo(k)) {
      motion = motion * *visual;
    } else {
      motion = motion * reckoned[k - 1];
      ++tr->fallback_pairs;
    }
  }
  motion = motion * planar(odometry_at(inputs, frames.back()->timestamp).inverse() *
                           odometry_at(inputs, tr->end));
  tr->frames = static_cast<int>(frames.size());
  return motion;
}

// The turn through a transition: stereo's (the chain's), odometry's (`wheels`, the wheels'
// own) and the IMU's, each weighted by its variance. Both ends are on level floors, so what is
// left of the rotation is a turn about z. Sets tr->motion (with that turn) and tr->yaw_sigma.
void fuse_transition_turn(const Dataset& recording, const std::vector<ScanInput>& wheels,
                          const LevelOptions& lo, Eigen::Isometry3d motion, Transition* tr) {
  const Rigid2 odometry_motion =
      odometry_at(wheels, tr->start).inverse() * odometry_at(wheels, tr->end);
  const double odometry_sigma = lo.odometry_yaw_sigma + lo.odometry_yaw_sigma_per_metre *
                                                            odometry_motion.translation().norm();
  const int pairs = std::max(0, tr->frames - 1);
  const int visual_pairs = tr->frames > 0 ? pairs - tr->fallback_pairs : 0;
  // The chain's variance: its stereo pairs, and its fallback pairs as their share of odometry's.
  const double chain_var =
      visual_pairs * lo.visual_yaw_sigma_per_pair * lo.visual_yaw_sigma_per_pair +
      (pairs - visual_pairs) * odometry_sigma * odometry_sigma / std::max(1, pairs);
  double sum_w = 0.0, sum = 0.0;
  const double chain_yaw = yaw_of(motion.linear());
  const auto add = [&](double yaw, double var) {
    // Unwrapped next to the chain's turn.
    const double y = chain_yaw + wrap_angle(yaw - chain_yaw);
    sum += y / var;
    sum_w += 1.0 / var;
  };
  if (visual_pairs > 0) add(chain_yaw, chain_var);
  add(odometry_motion.theta(), odometry_sigma * odometry_sigma);
  if (lo.imu_yaw_sigma > 0.0) {
    const std::optional<double> a = imu_yaw_at(recording.imu, tr->start, lo.imu_yaw_window);
    const std::optional<double> b = imu_yaw_at(recording.imu, tr->end, lo.imu_yaw_window);
    if (a && b) add(*b - *a, lo.imu_yaw_sigma * lo.imu_yaw_sigma);
  }
  const double yaw = sum / sum_w;
  motion.linear() = rotation_rpy(0.0, 0.0, yaw);
  tr->yaw_sigma = 1.0 / std::sqrt(sum_w);
  tr->motion = motion;
}

// Each level's scans (indices into the inputs), the back end that mapped them, and the levels'
// heights.
struct LevelRuns {
  std::vector<std::unique_ptr<LevelSlam>> slams;
  std::vector<std::vector<std::size_t>> scans_of;
  std::vector<double> level_z;
};

// The level a transition enters (IV.D, and issue 20's identity): the candidates the height
// gives, nearest first, told apart by `first` (the first scan after it, at `predicted` in the
// levels' common frame; null: height alone) matched against each candidate's map. Sets
// tr->to_level and returns it.
std::size_t enter_level(Transition* tr, const ScanInput* first, const Rigid2& predicted,
                        const LevelRuns& runs, const MappingOptions& options,
                        LevelHeights* heights) {
  const double dz = tr->motion.translation().z();
  const std::vector<std::size_t> candidates = heights->candidates(dz);
  std::size_t to = candidates.empty() ? heights->size() : candidates.front();
  const LevelIdentityOptions& o = options.levels.identity;
  if (first && !candidates.empty() && o.window > 0.0) {
    std::vector<std::optional<ScanAgreement>> agreements;
    for (std::size_t k : candidates) {
      if (runs.scans_of[k].empty()) {
        agreements.emplace_back();
        continue;
      }
      const OccupancyGrid map = runs.slams[k]->occupancy_grid(options.map_resolution);
      agreements.push_back(scan_agreement(map, *first->scan, predicted, first->laser_in_robot,
                                          options.slam.filter.max_range, o));
    }
    const LevelDecision d = decide_level(agreements, o);
    tr->identity = d.kind;
    if (d.kind == LevelDecision::Kind::kRecognised) to = candidates[d.candidate];
    if (d.kind == LevelDecision::Kind::kToldApart) to = heights->size();
  }
  tr->to_level = heights->enter(to, dz);
  return tr->to_level;
}

// 2D SLAM per level (IV.C), by the back end `options.backend`: scans inside a transition are
// left out (the laser sees the steps); a level entered again starts from the last pose of the
// level left, moved by the transition's motion. The level a transition enters is found at its
// first scan (enter_level); sets each transition's from_level and to_level.
LevelRuns map_levels(const std::vector<ScanInput>& inputs, std::vector<Transition>* transitions,
                     const MappingOptions& options, const std::function<void(double)>& progress) {
  LevelRuns runs;
  LevelHeights heights(options.levels);
  const auto grow = [&]() {
    while (runs.slams.size() < heights.size()) {
      runs.slams.push_back(make_level_slam(options));
      runs.scans_of.emplace_back();
    }
  };
  grow();
  std::vector<Transition>& trs = *transitions;
  std::size_t level = 0, next_transition = 0;
  constexpr std::size_t kNone = static_cast<std::size_t>(-1);
  std::size_t entered = kNone;  // the transition just passed, until its first scan
  // A transition's level by height alone: no scan after it to tell.
  const auto by_height = [&](std::size_t k) {
    enter_level(&trs[k], nullptr, {}, runs, options, &heights);
    grow();
    return trs[k].to_level;
  };
  // Where the robot is after transition tr at scan i, in the levels' common frame: from the
  // last scan of the level left, by odometry to the transition, through it, and by odometry on.
  const auto predicted = [&](const Transition& tr, std::size_t i) -> std::optional<Rigid2> {
    const std::vector<std::size_t>& from = runs.scans_of[tr.from_level];
    if (from.empty()) return std::nullopt;
    const Rigid2 last = runs.slams[tr.from_level]->trajectory().back();
    const Rigid2 last_odometry = inputs[from.back()].odometry;
    const Rigid2 before = last * (last_odometry.inverse() * odometry_at(inputs, tr.start));
    const Rigid2 through(tr.motion.translation().head<2>(), yaw_of(tr.motion.linear()));
    const Rigid2 after = odometry_at(inputs, tr.end).inverse() * inputs[i].odometry;
    return before * through * after;
  };
  for (std::size_t i = 0; i < inputs.size(); ++i) {
    const double t = inputs[i].scan->timestamp;
    while (next_transition < trs.size() && t > trs[next_transition].end) {
      if (entered != kNone) level = by_height(entered);  // passed with no scan after it
      trs[next_transition].from_level = level;
      entered = next_transition;
      ++next_transition;
    }
    const bool inside = next_transition < trs.size() && t >= trs[next_transition].start;
    if (!inside) {
      if (entered != kNone) {
        Transition& tr = trs[entered];
        const std::optional<Rigid2> pose = predicted(tr, i);
        level = enter_level(&tr, pose ? &inputs[i] : nullptr, pose ? *pose : Rigid2(), runs,
                            options, &heights);
        grow();
        if (pose) {
          const double frames =
              std::max(1, tr.frames) *
              (tr.fallback_pairs > 0 ? options.levels.fallback_sigma_factor : 1.0);
          runs.slams[level]->set_next_pose(
              *pose, options.levels.translation_sigma_per_frame * frames, tr.yaw_sigma);
        }
        entered = kNone;
      }
      runs.slams[level]->add_scan(*inputs[i].scan, inputs[i].odometry, inputs[i].laser_in_robot);
      runs.scans_of[level].push_back(i);
    }
    if (progress) progress(0.95 * static_cast<double>(i + 1) / static_cast<double>(inputs.size()));
  }
  // Transitions after the last scan: their levels by height alone.
  if (entered != kNone) level = by_height(entered);
  for (; next_transition < trs.size(); ++next_transition) {
    trs[next_transition].from_level = level;
    level = by_height(next_transition);
  }
  for (auto& s : runs.slams) s->finish();
  runs.level_z = heights.z();
  return runs;
}

// The 4-DOF alignment of each level (IV.E): all levels were mapped in the first level's frame,
// placed through the transitions; what the graphs moved since is measured per transition and
// averaged. dz is left to the caller (the level's height).
std::vector<LevelAlignment> align_levels(const std::vector<ScanInput>& inputs,
                                         const std::vector<Transition>& transitions,
                                         const std::vector<std::vector<Rigid2>>& poses,
                                         const std::vector<std::vector<std::size_t>>& scans_of) {
  const std::size_t levels = poses.size();
  std::vector<LevelAlignment> alignment(levels);
  std::vector<bool> aligned(levels, false);
  aligned[0] = true;
  // The last scan of a level at or before t, the first at or after it.
  const auto last_before = [&](std::size_t lv, double t) -> std::optional<std::size_t> {
    std::optional<std::size_t> r;
    for (std::size_t j = 0; j < scans_of[lv].size(); ++j)
      if (inputs[scans_of[lv][j]].scan->timestamp <= t) r = j;
    return r;
  };
  const auto first_after = [&](std::size_t lv, double t) -> std::optional<std::size_t> {
    for (std::size_t j = 0; j < scans_of[lv].size(); ++j)
      if (inputs[scans_of[lv][j]].scan->timestamp >= t) return j;
    return std::nullopt;
  };
  for (int pass = 0; pass < static_cast<int>(levels); ++pass) {
    for (std::size_t k = 1; k < levels; ++k) {
      if (aligned[k]) continue;
      double sx = 0, sy = 0, ss = 0, sc = 0;
      int n = 0;
      for (const Transition& tr : transitions) {
        if (tr.to_level != k || !aligned[tr.from_level] || tr.from_level == k) continue;
        const auto a = last_before(tr.from_level, tr.start);
        const auto b = first_after(k, tr.end);
        if (!a || !b) continue;
        const LevelAlignment& f = alignment[tr.from_level];
        const Rigid2 from_frame(f.dx, f.dy, f.dtheta);
        const Rigid2 pa = poses[tr.from_level][*a], pb = poses[k][*b];
        const Rigid2 before = pa * (inputs[scans_of[tr.from_level][*a]].odometry.inverse() *
                                    odometry_at(inputs, tr.start));
        const Rigid2 through(tr.motion.translation().head<2>(), yaw_of(tr.motion.linear()));
        const Rigid2 after =
            odometry_at(inputs, tr.end).inverse() * inputs[scans_of[k][*b]].odometry;
        const Rigid2 t = from_frame * before * through * after * pb.inverse();
        sx += t.x();
        sy += t.y();
        ss += std::sin(t.theta());
        sc += std::cos(t.theta());
        ++n;
      }
      if (n == 0) continue;
      alignment[k] = {sx / n, sy / n, 0.0, std::atan2(ss, sc)};
      aligned[k] = true;
    }
  }
  return alignment;
}

void add_statistics(const SlamStatistics& s, SlamStatistics* total) {
  total->scans += s.scans;
  total->submaps += s.submaps;
  total->loop_searches += s.loop_searches;
  total->loop_full_searches += s.loop_full_searches;
  total->ambiguous_loop_closures += s.ambiguous_loop_closures;
  total->sliding_loop_closures += s.sliding_loop_closures;
  total->loop_closures += s.loop_closures;
  total->rejected_loop_closures += s.rejected_loop_closures;
  total->optimizations += s.optimizations;
  total->empty_scans += s.empty_scans;
  total->failed_optimizations += s.failed_optimizations;
}

}  // namespace

MappingOptions MappingOptions::for_levels(bool has_imu) const {
  MappingOptions o = *this;
  if (imu_heading && has_imu) {
    LocalSlamOptions& local = o.slam.local;
    local.rotation_sigma_per_radian = local.imu_rotation_sigma_per_radian;
    local.rotation_sigma_per_metre = local.imu_rotation_sigma_per_metre;
  }
  return o;
}

CarmenLimits MappingOptions::carmen_limits() const {
  CarmenLimits limits;
  limits.lines.max_line_bytes = static_cast<std::size_t>(input_max_line_bytes);
  limits.max_readings = static_cast<std::size_t>(input_max_readings);
  return limits;
}

double LevelHeights::step_variance(double dz) const {
  const double step = options_.dz_sigma + options_.dz_sigma_per_metre * std::abs(dz);
  return step * step;
}

std::vector<std::size_t> LevelHeights::candidates(double dz) const {
  const double z = z_[current_] + dz, var = running_variance_ + step_variance(dz);
  std::vector<std::size_t> out;
  for (std::size_t k = 0; k < z_.size(); ++k)
    if (std::abs(z_[k] - z) <=
        std::max(options_.merge_distance, 3.0 * std::sqrt(var + variance_[k])))
      out.push_back(k);
  std::stable_sort(out.begin(), out.end(), [&](std::size_t a, std::size_t b) {
    return std::abs(z_[a] - z) < std::abs(z_[b] - z);
  });
  return out;
}

std::size_t LevelHeights::enter(std::size_t k, double dz) {
  const double z = z_[current_] + dz, var = running_variance_ + step_variance(dz);
  if (k >= z_.size()) {
    z_.push_back(z);
    variance_.push_back(var);
    k = z_.size() - 1;
  } else if (variance_[k] > 0.0) {
    const double w = variance_[k] / (variance_[k] + var);
    z_[k] += w * (z - z_[k]);
    variance_[k] = variance_[k] * var / (variance_[k] + var);
  }
  current_ = k;
  running_variance_ = variance_[k];
  return k;
}

std::vector<double> level_heights(std::vector<Transition>* transitions, const LevelOptions& lo) {
  LevelHeights heights(lo);
  for (Transition& tr : *transitions) {
    tr.from_level = heights.current();
    const double dz = tr.motion.translation().z();
    const std::vector<std::size_t> c = heights.candidates(dz);
    tr.to_level = heights.enter(c.empty() ? heights.size() : c.front(), dz);
  }
  return heights.z();
}

std::optional<MultiLevelMap> map_recording(const Dataset& recording, const MappingOptions& options,
                                           DiagnosticList& diagnostics, MappingReport* report,
                                           const std::function<void(double)>& progress,
                                           const std::filesystem::path& dataset_directory) {
  const auto start = std::chrono::steady_clock::now();
  std::string name = recording.name;
  if (name.empty()) name.assign("recording");
  const ScanClock clock = scan_clock(recording.laser);
  if (!check_recording(recording, clock, name, diagnostics)) return std::nullopt;
  if (!make_level_slam(options)) {
    diagnostics.error({name, 0, 0}, fmt::format("no SLAM back end '{}'", options.backend));
    return std::nullopt;
  }
  std::vector<ScanInput> inputs = scan_inputs(recording);
  // Odometry the robot cannot have driven is not believed, each fault a warning at its line.
  const std::string log = recording.laser_file.empty() ? name : recording.laser_file;
  constexpr std::size_t kMaxFaultWarnings = 20;
  std::size_t fault_warnings = 0;
  const std::size_t faults = believe_odometry(
      &inputs, options.slam.filter, [&](const ScanInput& in, const std::string& what) {
        if (fault_warnings++ < kMaxFaultWarnings)
          diagnostics.warning({log, in.scan->line, 1}, what);
      });
  if (faults > kMaxFaultWarnings)
    diagnostics.warning({log, 0, 0}, fmt::format("{} more odometry faults were not believed",
                                                 faults - kMaxFaultWarnings));
  warn_standing_still(inputs, log, diagnostics);
  // Odometry as the wheels read it: its turn through a transition is one of the three measured
  // (the IMU's is another), so it must not be the IMU's heading.
  const std::vector<ScanInput> wheels = inputs;
  if (options.imu_heading && !recording.imu.empty()) fuse_imu_heading(recording.imu, &inputs);

  // 1) Transitions from the IMU; 2) the motion through each by visual odometry.
  std::vector<Transition> transitions =
      recording.imu.empty() ? std::vector<Transition>{}
                            : detect_transitions(recording.imu, options.transitions);
  const TransitionInputs through{recording, inputs, camera_in_robot(recording.calibration.camera),
                                 dataset_directory};
  std::size_t missing_frames = 0;
  for (Transition& tr : transitions) {
    const Eigen::Isometry3d motion =
        chain_transition_motion(through, options, &tr, &missing_frames);
    fuse_transition_turn(recording, wheels, options.levels, motion, &tr);
  }
  if (missing_frames > 0)
    diagnostics.warning({name, 0, 0},
                        fmt::format("{} stereo frame(s) of a transition are missing or unreadable; "
                                    "their motion comes from the IMU and odometry",
                                    missing_frames));

  // 3) 1D SLAM on z; 4) 2D SLAM per level; 5) the levels' alignment.
  const LevelRuns runs =
      map_levels(inputs, &transitions, options.for_levels(!recording.imu.empty()), progress);
  // Levels the scans could not tell apart: the height chose, and the user should know that a
  // level may be two (or two one).
  for (const Transition& t : transitions)
    if (t.identity == Transition::Identity::kUndecided)
      diagnostics.warning(
          {name, 0, 0},
          fmt::format("transition {:.1f}-{:.1f} s: levels near in height that its first scan "
                      "could not tell apart; level {} by height alone (levels.identity_*)",
                      t.start, t.end, t.to_level));
  const std::vector<double>& level_z = runs.level_z;
  const auto failed = [&]() {
    for (const auto& slam : runs.slams)
      if (!slam->failure().empty()) {
        diagnostics.error({log, 0, 0}, slam->failure());
        return true;
      }
    return false;
  };
  if (failed()) return std::nullopt;
  std::vector<std::vector<Rigid2>> poses(level_z.size());
  for (std::size_t k = 0; k < level_z.size(); ++k) poses[k] = runs.slams[k]->trajectory();
  const std::vector<LevelAlignment> alignment =
      align_levels(inputs, transitions, poses, runs.scans_of);

  MultiLevelMap out;
  SlamStatistics total;
  for (std::size_t k = 0; k < level_z.size(); ++k) {
    LevelMap l;
    l.id = std::to_string(k);
    l.z = level_z[k];
    l.transform = alignment[k];
    l.transform.dz = level_z[k];
    l.grid = runs.slams[k]->occupancy_grid(options.map_resolution);
    if (failed()) return std::nullopt;
    l.scans = runs.scans_of[k].size();
    out.levels.push_back(std::move(l));
    add_statistics(runs.slams[k]->statistics(), &total);
  }
  // The trajectory in scan order, each pose in its level's frame.
  std::vector<std::size_t> at(level_z.size(), 0);
  std::vector<std::pair<std::size_t, std::size_t>> order;  // (scan, level)
  for (std::size_t k = 0; k < level_z.size(); ++k)
    for (std::size_t i : runs.scans_of[k]) order.emplace_back(i, k);
  std::sort(order.begin(), order.end());
  for (const auto& [i, k] : order) {
    out.trajectory.push_back({inputs[i].scan->timestamp, poses[k][at[k]++].to_pose()});
    out.level_of.push_back(k);
  }
  if (total.empty_scans > 0)
    diagnostics.warning({name, 0, 0},
                        fmt::format("{} scan(s) had no usable reading; their poses follow odometry",
                                    total.empty_scans));
  if (total.failed_optimizations > 0)
    diagnostics.warning({log, 0, 0},
                        fmt::format("{} pose graph optimisation(s) gave non-finite poses; the "
                                    "estimate before each was kept",
                                    total.failed_optimizations));
  if (progress) progress(1.0);
  if (report) {
    report->usable_clock = clock.usable;
    report->odometry_faults = faults;
    report->slam = total;
    report->transitions = transitions;
    report->data_seconds = recording.laser.back().timestamp - recording.laser.front().timestamp;
    report->wall_seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  }
  return out;
}

}  // namespace storey::slam
