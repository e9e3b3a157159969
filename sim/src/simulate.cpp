#include "storey/sim/simulate.hpp"

#include <fmt/format.h>

#include <Eigen/Geometry>
#include <chrono>
#include <cmath>
#include <deque>
#include <future>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <random>
#include <thread>
#include <unordered_map>

#include "storey/core/angles.hpp"
#include "storey/core/dataset.hpp"
#include "storey/core/file_io.hpp"
#include "storey/core/rotation.hpp"
#include "storey/renderer/camera.hpp"
#include "storey/renderer/model.hpp"
#include "storey/renderer/renderer.hpp"
#include "storey/script/compile.hpp"
#include "storey/script/scene.hpp"
#include "world.hpp"

namespace storey::sim {
namespace {

namespace fs = std::filesystem;
using Eigen::Matrix3d;
using Eigen::Vector3d;

constexpr double kGravity = 9.81;

double wrap(double a) {
  while (a > kPi) a -= 2 * kPi;
  while (a < -kPi) a += 2 * kPi;
  return a;
}

// The robot's true state at one simulation step.
struct State {
  double t = 0.0;
  Vector3d position = Vector3d::Zero();
  double roll = 0.0, pitch = 0.0, yaw = 0.0;
  double v = 0.0, w = 0.0;
  Matrix3d R() const { return rotation_rpy(roll, pitch, yaw); }
};

struct Failure {
  std::string message;
};

class Simulation {
 public:
  // `level_of_element`: the level of each floor, by element id. (The top of a wall is as high
  // as the floor of the storey above, and a ray down may meet either first.)
  Simulation(const SimulateRequest& request, const World& world,
             const std::vector<std::pair<std::string, double>>& levels,
             const std::unordered_map<std::string, std::string>& level_of_element,
             DiagnosticList& diagnostics)
      : r_(request),
        s_(request.options),
        world_(world),
        levels_(levels),
        level_of_element_(level_of_element),
        diagnostics_(diagnostics) {}

  struct Ground {
    double height = 0.0;
    int triangle = -1;  // World's
  };
  // The ground under (x, y), looking down from above z_ref; nullopt: no floor.
  // Only surfaces that face up carry the robot: a ray that starts inside a door leaf or a
  // table meets its underside first, and goes on.
  std::optional<Ground> ground_under(double x, double y, double z_ref) const {
    const double top = z_ref + s_.robot.max_climb + 0.05;
    double travelled = 0.0;
    for (int k = 0; k < 16; ++k) {
      auto hit = world_.cast({x, y, top - travelled}, {0, 0, -1}, 5.0 - travelled);
      if (!hit) return std::nullopt;
      travelled += hit->distance;
      // Embree's geometric normal follows the triangle's winding: counter-clockwise faces out.
      if (hit->face.z() > 0.5) return Ground{top - travelled, hit->triangle};
      travelled += 1e-4;
    }
    return std::nullopt;
  }
  std::optional<double> ground(double x, double y, double z_ref) const {
    const std::optional<Ground> g = ground_under(x, y, z_ref);
    return g ? std::optional<double>(g->height) : std::nullopt;
  }

  // z, pitch and roll of a tracked robot at (x, y, yaw). Each track rests on the upper convex
  // hull of the ground under it (sampled every 5 cm): flat on a floor, on the nosings of a
  // stair, tipping over the edge of a step once its middle has passed it.
  bool settle(State* st, double z_ref, std::string* why) const {
    const double L = s_.robot.track_length, g = s_.robot.track_gauge;
    const double c = std::cos(st->yaw), sn = std::sin(st->yaw);
    const int n = std::max(3, static_cast<int>(std::ceil(L / 0.05)) + 1);
    double side_z[2], side_slope[2];
    for (int side = 0; side < 2; ++side) {
      const double lateral = side == 0 ? g / 2 : -g / 2;
      std::vector<Eigen::Vector2d> profile;  // (along, height)
      for (int k = 0; k < n; ++k) {
        const double along = -L / 2 + L * k / (n - 1);
        const double x = st->position.x() + c * along - sn * lateral;
        const double y = st->position.y() + sn * along + c * lateral;
        if (const std::optional<double> h = ground(x, y, z_ref)) profile.push_back({along, *h});
      }
      if (profile.empty()) {
        *why = fmt::format("no floor under the robot at ({:.2f}, {:.2f})", st->position.x(),
                           st->position.y());
        return false;
      }
      // Upper hull (monotone chain), then the hull edge under the track's middle.
      std::vector<Eigen::Vector2d> hull;
      for (const Eigen::Vector2d& p : profile) {
        while (hull.size() >= 2) {
          const Eigen::Vector2d a = hull[hull.size() - 2], b = hull.back();
          if ((b - a).x() * (p - a).y() - (b - a).y() * (p - a).x() >= 0)
            hull.pop_back();
          else
            break;
        }
        hull.push_back(p);
      }
      side_z[side] = hull.front().y();
      side_slope[side] = 0.0;
      for (std::size_t k = 0; k + 1 < hull.size(); ++k) {
        const Eigen::Vector2d a = hull[k], b = hull[k + 1];
        if (a.x() <= 0.0 && b.x() >= 0.0 && b.x() > a.x()) {
          side_slope[side] = (b.y() - a.y()) / (b.x() - a.x());
          side_z[side] = a.y() + side_slope[side] * (0.0 - a.x());
        }
      }
    }
    st->position.z() = (side_z[0] + side_z[1]) / 2;
    st->pitch = -std::atan((side_slope[0] + side_slope[1]) / 2);  // REP-103: nose up negative
    st->roll = std::atan2(side_z[0] - side_z[1], g);
    return true;
  }

  // Whether the robot would run into something: a surface just ahead of its middle or its
  // tracks, low or high, or a rise ahead higher than it can climb.
  bool blocked(const State& st, std::string* why) const {
    const Matrix3d R = st.R();
    const double reach = s_.robot.track_length / 2 + 0.05;
    // Rays forward from the middle and both tracks, low (door leaves, boxes) and high (walls).
    for (double lateral : {0.0, s_.robot.track_gauge / 2 + 0.03, -s_.robot.track_gauge / 2 - 0.03})
      for (double height : {s_.robot.max_climb + 0.05, 0.6}) {
        const Vector3d origin = st.position + R * Vector3d(0, lateral, height);
        if (auto hit = world_.cast(origin, R * Vector3d::UnitX(), reach)) {
          *why = fmt::format("runs into {} '{}' at ({:.2f}, {:.2f})", world_.kind_of(hit->triangle),
                             world_.element_of(hit->triangle), st.position.x(), st.position.y());
          return true;
        }
      }
    const Vector3d ahead = st.position + R * Vector3d(reach, 0, 0);
    const std::optional<double> h = ground(ahead.x(), ahead.y(), st.position.z());
    if (h && *h - st.position.z() > s_.robot.max_climb) {
      *why = fmt::format(
          "meets a rise of {:.2f} m at ({:.2f}, {:.2f}), more than the robot "
          "climbs ({:.2f} m)",
          *h - st.position.z(), ahead.x(), ahead.y(), s_.robot.max_climb);
      return true;
    }
    return false;
  }

  // Drives through the waypoints; fills states_ at the simulation rate.
  bool drive(const std::vector<Vector3d>& waypoints, double speed) {
    const double dt = 1.0 / s_.robot.rate;
    State st;
    st.position = waypoints[0];
    const Vector3d first =
        waypoints.size() > 1 ? Vector3d(waypoints[1] - waypoints[0]) : Vector3d::UnitX();
    st.yaw = std::atan2(first.y(), first.x());
    std::string why;
    if (!settle(&st, waypoints[0].z(), &why)) return fail(why);
    double total = 0;
    for (std::size_t i = 1; i < waypoints.size(); ++i)
      total += (waypoints[i] - waypoints[i - 1]).head<2>().norm();
    const double limit =
        60.0 + 4.0 * total / speed + 4.0 * kPi * waypoints.size() / s_.robot.turn_rate;
    std::size_t k = 1;
    double driven = 0.0;
    states_.push_back(st);
    while (k < waypoints.size()) {
      const Eigen::Vector2d to = (waypoints[k] - st.position).head<2>();
      const double dist = to.norm();
      double next_turn = kPi;
      if (k + 1 < waypoints.size()) {
        const Eigen::Vector2d after = (waypoints[k + 1] - waypoints[k]).head<2>();
        next_turn = std::abs(wrap(std::atan2(after.y(), after.x()) - std::atan2(to.y(), to.x())));
      }
      if (dist < 0.02 || (dist < 0.15 && next_turn < 0.1)) {
        ++k;
        continue;
      }
      const double err = wrap(std::atan2(to.y(), to.x()) - st.yaw);
      double v_target = 0.0;
      if (std::abs(err) < 0.08) {
        v_target = speed;
        if (next_turn > 0.1)
          v_target = std::min(speed, std::sqrt(2 * s_.robot.acceleration * dist) + 0.02);
      }
      const double w_target = std::clamp(2.0 * err, -s_.robot.turn_rate, s_.robot.turn_rate);
      const double dv = s_.robot.acceleration * dt, dw = 2.0 * dt;
      st.v += std::clamp(v_target - st.v, -dv, dv);
      st.w += std::clamp(w_target - st.w, -dw, dw);
      st.yaw = wrap(st.yaw + st.w * dt);
      st.position.x() += st.v * dt * std::cos(st.yaw);
      st.position.y() += st.v * dt * std::sin(st.yaw);
      driven += st.v * dt;
      st.t += dt;
      const double z_before = st.position.z();
      if (!settle(&st, z_before, &why)) return fail(why);
      if (st.v > 0.01 && blocked(st, &why)) return fail(why);
      states_.push_back(st);
      if (st.t > limit)
        return fail(
            fmt::format("the robot did not reach waypoint {} within {:.0f} s", k + 1, limit));
      if (r_.progress && states_.size() % 200 == 0)
        r_.progress(0.8 * driven / std::max(total, 1e-9));
    }
    path_length_ = driven;
    return true;
  }

  // The level of the floor under the robot; on a flight (or over anything but a floor),
  // nullopt: the robot is still on the level it left until it stands on another's floor.
  std::optional<std::string> level_under(const State& st) const {
    const std::optional<Ground> g = ground_under(st.position.x(), st.position.y(), st.position.z());
    if (!g || g->triangle < 0) return std::nullopt;
    const auto it = level_of_element_.find(world_.element_of(g->triangle));
    if (it == level_of_element_.end()) return std::nullopt;
    return it->second;
  }

  // By height alone, where no floor says: the highest level the robot is on or above.
  std::string level_at(double z) const {
    std::string best;
    double best_z = -1e18;
    for (const auto& [id, lz] : levels_)
      if (lz <= z + 0.02 && lz > best_z) {  // the highest level the robot is on or above
        best = id;
        best_z = lz;
      }
    if (best.empty() && !levels_.empty()) best = levels_.front().first;
    return best;
  }

  // Laser, odometry, IMU and truth at the laser rate.
  void record(Dataset* d) {
    std::mt19937_64 laser_rng(r_.seed * 1000003ull + 1), odom_rng(r_.seed * 1000003ull + 2),
        imu_rng(r_.seed * 1000003ull + 3);
    std::normal_distribution<double> normal(0.0, 1.0);
    std::uniform_real_distribution<double> uniform(0.0, 1.0);
    const Calibration& cal = s_.calibration;
    const auto step =
        static_cast<std::size_t>(std::max(1.0, std::round(s_.robot.rate / s_.laser.rate)));
    const auto imu_step =
        static_cast<std::size_t>(std::max(1.0, std::round(s_.robot.rate / s_.imu.rate)));
    const double imu_h = static_cast<double>(imu_step) / s_.robot.rate;
    const double bias_roll = s_.imu.angle_bias_sigma * normal(imu_rng);
    const double bias_pitch = s_.imu.angle_bias_sigma * normal(imu_rng);
    const Vector3d accel_bias(s_.imu.accel_bias_sigma * normal(imu_rng),
                              s_.imu.accel_bias_sigma * normal(imu_rng),
                              s_.imu.accel_bias_sigma * normal(imu_rng));
    Pose2 odom{0, 0, 0};
    const State* previous = nullptr;
    const Vector3d laser_offset(cal.laser_to_robot.x, cal.laser_to_robot.y, cal.laser_to_robot.z);
    const Matrix3d laser_R =
        rotation_rpy(cal.laser_to_robot.roll, cal.laser_to_robot.pitch, cal.laser_to_robot.yaw);
    // Split levels a few centimetres apart make height alone ambiguous: a stair from the lower
    // one passes the upper one's height; the floor under the robot tells.
    std::string level;
    for (std::size_t i = 0; i < states_.size(); i += step) {
      const State& st = states_[i];
      const Matrix3d R = st.R();
      // Truth.
      if (const std::optional<std::string> under = level_under(st))
        level = *under;
      else if (level.empty())
        level = level_at(st.position.z());
      d->truth.push_back(
          {st.t,
           {st.position.x(), st.position.y(), st.position.z(), st.roll, st.pitch, st.yaw},
           level});
      // Odometry: the true increment along the ground, with scale error, noise and drift.
      if (previous != nullptr) {
        const double dd = (st.position - previous->position).norm();
        const double dth = wrap(st.yaw - previous->yaw);
        const double n_translation = normal(odom_rng);
        const double n_rotation = normal(odom_rng);
        // Along a smooth arc the robot moves half the turn off its heading.
        odom = advance_odometry(odom, dd, dth / 2.0, dth, s_.odometry, n_translation, n_rotation);
      }
      OdometryReading o;
      o.timestamp = st.t;
      o.pose = odom;
      o.tv = st.v;
      o.rv = st.w;
      d->odometry.push_back(o);
      // Laser.
      LaserScan scan;
      scan.timestamp = st.t;
      scan.odometry = odom;
      scan.laser = {odom.x + std::cos(odom.theta) * laser_offset.x() -
                        std::sin(odom.theta) * laser_offset.y(),
                    odom.y + std::sin(odom.theta) * laser_offset.x() +
                        std::cos(odom.theta) * laser_offset.y(),
                    wrap(odom.theta + cal.laser_to_robot.yaw)};
      const Vector3d origin = st.position + R * laser_offset;
      const int n = s_.laser.readings;
      for (int k = 0; k < n; ++k) {
        const double a =
            -kPi / 2 +
            k * kPi /
                static_cast<double>(carmen_readings_per_half_turn(static_cast<std::size_t>(n)));
        const Vector3d dir = R * laser_R * Vector3d(std::cos(a), std::sin(a), 0);
        double range = s_.laser.max_range;
        if (uniform(laser_rng) >= s_.laser.dropout) {
          if (auto hit = world_.cast(origin, dir, s_.laser.max_range))
            range = std::clamp(hit->distance + s_.laser.range_sigma * normal(laser_rng), 0.0,
                               s_.laser.max_range);
        }
        scan.ranges.push_back(range);
      }
      d->laser.push_back(std::move(scan));
      previous = &st;
    }
    // IMU at its own rate (a multiple of the simulation step).
    for (std::size_t i = 0; i < states_.size(); i += imu_step) {
      const State& st = states_[i];
      const State& a = states_[i >= imu_step ? i - imu_step : 0];
      const State& b = states_[std::min(i + imu_step, states_.size() - 1)];
      const Vector3d accel = (b.position - 2 * st.position + a.position) / (imu_h * imu_h);
      const Vector3d f = st.R().transpose() * (accel + Vector3d(0, 0, kGravity)) + accel_bias;
      ImuReading m;
      m.timestamp = st.t;
      m.roll = st.roll + bias_roll + s_.imu.angle_sigma * normal(imu_rng);
      m.pitch = st.pitch + bias_pitch + s_.imu.angle_sigma * normal(imu_rng);
      m.yaw = wrap(st.yaw + s_.imu.yaw_drift * st.t + s_.imu.angle_sigma * normal(imu_rng));
      m.ax = f.x() + s_.imu.accel_sigma * normal(imu_rng);
      m.ay = f.y() + s_.imu.accel_sigma * normal(imu_rng);
      m.az = f.z() + s_.imu.accel_sigma * normal(imu_rng);
      d->imu.push_back(m);
    }
  }

  // Stereo frames through the renderer: the left colour image, and disparity from its depth
  // with noise, range limits, the left band no right image sees, and holes where the image has
  // too little texture to match.
  bool stereo(const renderer::Model& model, const fs::path& dir, Dataset* d) {
    auto context = renderer::EglContext::create(r_.egl, diagnostics_);
    if (!context) return false;
    const CameraCalibration& cam = s_.calibration.camera;
    renderer::RenderOptions o;
    o.width = cam.width;
    o.height = cam.height;
    o.depth = true;
    o.color = true;
    // The renderer's reason, reported as this run's other failures are (fail()).
    DiagnosticList made;
    auto renderer = renderer::Renderer::create(model, o, {}, made);
    if (!renderer) return fail(made.items().front().message);
    const auto step =
        static_cast<std::size_t>(std::max(1.0, std::round(s_.robot.rate / s_.stereo.rate)));
    std::vector<renderer::Camera> cameras;
    std::vector<double> times;
    const Eigen::Matrix4d to_gltf = renderer::z_up_to_gltf();
    const Pose3& mount = cam.camera_to_robot;
    Eigen::Affine3d mount_pose = Eigen::Affine3d::Identity();
    mount_pose.translate(Vector3d(mount.x, mount.y, mount.z));
    mount_pose.rotate(script::robot_camera_orientation(mount.yaw, mount.pitch, mount.roll));
    for (std::size_t i = 0; i < states_.size(); i += step) {
      const State& st = states_[i];
      Eigen::Affine3d robot = Eigen::Affine3d::Identity();
      robot.translate(st.position);
      robot.rotate(st.R());
      renderer::Camera c;
      c.world = to_gltf * (robot * mount_pose).matrix();
      c.yfov = 2.0 * std::atan((cam.height / 2.0) / cam.fy);
      c.znear = 0.05;
      c.zfar = 200.0;
      cameras.push_back(c);
      times.push_back(st.t);
    }
    // Each frame is made into its two images on a worker, a few frames at a time, while the
    // renderer goes on; each frame's noise has its own seed, so the order workers finish in
    // changes nothing.
    fs::create_directories(dir / "stereo");
    d->stereo.assign(cameras.size(), {});
    const std::size_t workers = std::max<std::size_t>(
        1, std::thread::hardware_concurrency() > 1 ? std::thread::hardware_concurrency() - 1 : 1);
    std::deque<std::future<std::string>> pending;
    std::string error;
    auto finish_oldest = [&] {
      const std::string e = pending.front().get();
      pending.pop_front();
      if (error.empty()) error = e;
    };
    std::size_t done = 0;
    renderer->render(cameras, 0, [&](renderer::Frame&& frame) {
      if (pending.size() >= workers) finish_oldest();
      pending.push_back(std::async(
          std::launch::async, [this, &dir, &cam, d, &times, f = std::move(frame)]() mutable {
            return stereo_frame(f, cam, dir, times[f.index], &d->stereo[f.index]);
          }));
      ++done;
      if (r_.progress) r_.progress(0.8 + 0.2 * static_cast<double>(done) / cameras.size());
    });
    while (!pending.empty()) finish_oldest();
    if (!error.empty()) return fail(error);
    return true;
  }

  // The left image and the disparity of one rendered frame, written as PNGs; an error or "".
  std::string stereo_frame(const renderer::Frame& f, const CameraCalibration& cam,
                           const fs::path& dir, double time, StereoFrame* out) const {
    std::mt19937_64 rng(r_.seed * 1000003ull + 4 + 7919ull * (f.index + 1));
    std::normal_distribution<double> normal(0.0, 1.0);
    const cv::Mat rgba(f.height, f.width, CV_8UC4, const_cast<std::uint8_t*>(f.color.data()));
    cv::Mat bgr, grey, gx, gy, magnitude, texture;
    cv::cvtColor(rgba, bgr, cv::COLOR_RGBA2BGR);
    cv::cvtColor(bgr, grey, cv::COLOR_BGR2GRAY);
    cv::Sobel(grey, gx, CV_32F, 1, 0, 3, 0.25);
    cv::Sobel(grey, gy, CV_32F, 0, 1, 3, 0.25);
    cv::magnitude(gx, gy, magnitude);
    cv::blur(magnitude, texture, cv::Size(9, 9));
    cv::Mat disparity(f.height, f.width, CV_16UC1, cv::Scalar(0));
    const double fb = cam.fx * cam.baseline;
    for (int y = 0; y < f.height; ++y) {
      auto* row = disparity.ptr<std::uint16_t>(y);
      const float* t = texture.ptr<float>(y);
      for (int x = 0; x < f.width; ++x) {
        const float z = f.depth[static_cast<std::size_t>(y) * static_cast<std::size_t>(f.width) +
                                static_cast<std::size_t>(x)];
        const double noise = s_.stereo.disparity_sigma * normal(rng);
        if (z <= 0.0f || t[x] < s_.stereo.texture_threshold) continue;
        const double dsp = fb / z + noise;
        if (dsp < s_.stereo.min_disparity || dsp > s_.stereo.max_disparity || x - dsp < 0) continue;
        row[x] = static_cast<std::uint16_t>(std::lround(dsp * 256.0));
      }
    }
    const std::string left = fmt::format("stereo/left_{:06d}.png", f.index);
    const std::string disp = fmt::format("stereo/disparity_{:06d}.png", f.index);
    std::vector<std::uint8_t> bytes;
    std::string why;
    for (const auto& [name, image] : {std::pair{left, bgr}, std::pair{disp, disparity}}) {
      if (!cv::imencode(".png", image, bytes) ||
          !write_file_atomically(
              dir / name,
              std::string_view(reinterpret_cast<const char*>(bytes.data()), bytes.size()), &why))
        return fmt::format("cannot write {}: {}", name, why);
    }
    *out = {time, left, disp};
    return "";
  }

  bool fail(const std::string& message, const std::string& where = "") {
    diagnostics_.error({where.empty() ? r_.world.string() : where, 0, 0},
                       where.empty() ? fmt::format("path '{}': {}", r_.path, message) : message);
    return false;
  }

  const std::vector<State>& states() const { return states_; }
  double path_length() const { return path_length_; }

 private:
  const SimulateRequest& r_;
  const SimOptions& s_;
  const World& world_;
  const std::vector<std::pair<std::string, double>>& levels_;
  const std::unordered_map<std::string, std::string>& level_of_element_;
  DiagnosticList& diagnostics_;
  std::vector<State> states_;
  double path_length_ = 0.0;
};

std::uintmax_t directory_bytes(const fs::path& dir) {
  std::uintmax_t total = 0;
  for (const auto& e : fs::recursive_directory_iterator(dir))
    if (e.is_regular_file()) total += e.file_size();
  return total;
}

}  // namespace

namespace {

// The way a path drives: its waypoints on the floor of its level, the levels' heights, and
// its speed.
struct Route {
  std::vector<Vector3d> waypoints;
  std::vector<std::pair<std::string, double>> levels;
  double speed = 0.0;
};

std::optional<Route> route_of(const script::Scene& scene, const SimulateRequest& request,
                              DiagnosticList& diagnostics) {
  const std::string world_file = request.world.string();
  Route route;
  std::vector<Vector3d>& waypoints = route.waypoints;
  std::vector<std::pair<std::string, double>>& levels = route.levels;
  const script::Element* path = scene.find(request.path);
  if (path == nullptr || path->kind() != "path") {
    std::string known;
    for (const script::Element& e : scene.elements())
      if (e.kind() == "path") known += (known.empty() ? "" : ", ") + e.id();
    diagnostics.error({world_file, 0, 0},
                      fmt::format("no path '{}' (the paths are: {})", request.path,
                                  known.empty() ? "none" : known));
    return std::nullopt;
  }
  for (const script::CameraKey& k : script::camera_keys(scene, *path)) {
    Vector3d p = k.position;
    if (!waypoints.empty() && (p - waypoints.back()).head<2>().norm() < 1e-3) continue;
    waypoints.push_back(p);
  }
  // The robot starts on the path's level: its z is the first waypoint's minus the eye height.
  const std::string level = script::level_of(scene, *path);
  for (const script::Element& e : scene.elements())
    if (e.kind() == "level") levels.push_back({e.id(), e.value("z") ? e.value("z")->number : 0.0});
  if (levels.empty()) levels.push_back({std::string(script::kImplicitLevelId), 0.0});
  double z0 = 0.0;
  for (const auto& [id, z] : levels)
    if (id == level) z0 = z;
  for (Vector3d& w : waypoints) w.z() = z0;
  if (waypoints.size() < 2) {
    diagnostics.error(path->location(),
                      fmt::format("path '{}' needs two different points to drive", request.path));
    return std::nullopt;
  }
  route.speed =
      path->find_given("speed") ? path->value("speed")->number : request.options.robot.speed;
  return route;
}

// The floor textures of the world's model as images (they are also inside world.glb).
bool write_floor_textures(const renderer::Model& model,
                          const std::function<bool(const fs::path&, const std::string&)>& write) {
  std::vector<bool> written(model.materials.size(), false);
  for (const renderer::Instance& inst : model.instances) {
    if (model.kinds[static_cast<std::size_t>(inst.kind)] != "floor") continue;
    const int m = model.primitives[static_cast<std::size_t>(inst.primitive)].material;
    if (m < 0 || written[static_cast<std::size_t>(m)]) continue;
    written[static_cast<std::size_t>(m)] = true;
    const renderer::Material& material = model.materials[static_cast<std::size_t>(m)];
    if (material.base_color_texture < 0) continue;
    const renderer::Texture& t =
        model.textures[static_cast<std::size_t>(material.base_color_texture)];
    cv::Mat rgba(t.height, t.width, CV_8UC4, const_cast<std::uint8_t*>(t.rgba.data())), bgr;
    cv::cvtColor(rgba, bgr, cv::COLOR_RGBA2BGR);
    std::vector<std::uint8_t> png;
    const std::string name = material.name.empty() ? fmt::format("material{}", m) : material.name;
    if (!cv::imencode(".png", bgr, png) ||
        !write(fs::path("truth") / "floor_textures" / (name + ".png"),
               std::string(reinterpret_cast<const char*>(png.data()), png.size())))
      return false;
  }
  return true;
}

// The files the world was made from into truth/: its script as truth/world.scene, and what it
// includes or names (scripts, models, textures) where the script's folder has them, so that
// truth/world.scene loads as the world did. Files outside that folder are named in a warning:
// the truth's copy of the world cannot reach them by the same relative paths.
bool copy_world_files(const script::Scene& scene, const fs::path& world,
                      const std::function<bool(const fs::path&, const std::string&)>& write,
                      DiagnosticList& diagnostics) {
  std::error_code ec;
  const fs::path main = fs::weakly_canonical(world, ec);
  const fs::path folder = main.parent_path();
  bool first = true;
  for (const fs::path& file : script::input_files(scene)) {
    const fs::path canonical = fs::weakly_canonical(file, ec);
    fs::path target;
    if (first || canonical == main) {
      target = "world.scene";
    } else {
      const fs::path relative = canonical.lexically_relative(folder);
      if (relative.empty() || *relative.begin() == "..") {
        diagnostics.warning({file.string(), 0, 0},
                            "lies outside the world's folder: truth/ has no copy of it, so "
                            "truth/world.scene cannot use it");
        continue;
      }
      // The names the simulator gives its own truth files.
      if (relative == "world.scene" || relative == "world.glb" || relative == "poses.csv" ||
          relative == "levels.yaml" || *relative.begin() == "floor_textures") {
        diagnostics.error({file.string(), 0, 0},
                          fmt::format("the world {} uses it, and truth/{} is the simulator's own "
                                      "(the world as simulated): rename it",
                                      world.string(), relative.generic_string()));
        return false;
      }
      target = relative;
    }
    first = false;
    std::string why;
    const std::optional<std::string> bytes = read_file(file, &why);
    if (!bytes) {
      diagnostics.error({file.string(), 0, 0}, why);
      return false;
    }
    if (!write(fs::path("truth") / target, *bytes)) return false;
  }
  return true;
}

}  // namespace

bool simulate(const SimulateRequest& request, SimulateReport* report, DiagnosticList& diagnostics) {
  const auto start = std::chrono::steady_clock::now();
  const std::string world_file = request.world.string();
  std::optional<script::Scene> scene = script::load_scene(request.world, {}, diagnostics);
  if (!scene) return false;
  const std::optional<Route> route = route_of(*scene, request, diagnostics);
  if (!route) return false;
  const std::vector<Vector3d>& waypoints = route->waypoints;
  const std::vector<std::pair<std::string, double>>& levels = route->levels;
  const double speed = route->speed;

  std::optional<script::GltfAsset> asset = script::compile_scene(*scene, {}, diagnostics);
  if (!asset) return false;
  const std::string glb = script::encode_glb(*asset);
  std::optional<renderer::Model> model = renderer::load_model_from_memory(
      glb, request.world.parent_path(), world_file, {}, diagnostics);
  if (!model) return false;
  std::string why;
  std::unique_ptr<World> world = World::create(*model, &why);
  if (!world) {
    diagnostics.error({world_file, 0, 0}, why);
    return false;
  }

  // The output: refuse to replace a directory that is not a dataset.
  const fs::path out = request.output;
  std::error_code ec;
  if (fs::exists(out, ec) &&
      !(fs::is_directory(out) && (fs::is_empty(out) || fs::exists(out / "dataset.yaml")))) {
    diagnostics.error({out.string(), 0, 0},
                      "exists and is not a storey dataset; choose another directory");
    return false;
  }
  StagingDirectory stage(out);
  if (!stage.open(&why)) {
    diagnostics.error({out.string(), 0, 0}, why);
    return false;
  }
  const fs::path& temporary = stage.path();
  if (!fs::create_directories(temporary / "truth" / "floor_textures", ec)) {
    diagnostics.error({out.string(), 0, 0},
                      fmt::format("cannot create the dataset: {}", ec.message()));
    return false;
  }

  std::unordered_map<std::string, std::string> level_of_element;
  for (const script::Element& e : scene->elements())
    if (e.kind() == "floor") level_of_element[e.id()] = script::level_of(*scene, e);
  Simulation sim(request, *world, levels, level_of_element, diagnostics);
  if (!sim.drive(waypoints, speed)) return false;
  Dataset d;
  d.name = fmt::format("{} along {}", request.world.filename().string(), request.path);
  d.seed = request.seed;
  d.calibration = request.options.calibration;
  d.calibration.laser_max_range = request.options.laser.max_range;
  sim.record(&d);
  if (request.stereo && !sim.stereo(*model, temporary, &d)) return false;

  // Files.
  auto write = [&](const fs::path& name, const std::string& text) {
    std::string err;
    std::error_code made;
    fs::create_directories((temporary / name).parent_path(), made);
    if (!write_file_atomically(temporary / name, text, &err)) {
      diagnostics.error({(out / name).string(), 0, 0}, err);
      return false;
    }
    return true;
  };
  std::string levels_yaml = "# levels of the world: id and floor height (m)\nlevels:\n";
  for (const auto& [id, z] : levels)
    levels_yaml += fmt::format("  - {{id: {}, z: {:.6f}}}\n", id, z);
  if (!write("laser.clf", format_carmen_log(d)) || !write("imu.csv", format_imu_csv(d)) ||
      (request.stereo && !write("stereo/frames.csv", format_stereo_csv(d))) ||
      !write("calib.yaml", format_calibration_yaml(d.calibration)) ||
      !write("settings.yaml", format_sim_options(request.options)) ||
      !write("truth/poses.csv", format_truth_csv(d)) || !write("truth/world.glb", glb) ||
      !write("truth/levels.yaml", levels_yaml) || !write("dataset.yaml", format_dataset_yaml(d)))
    return false;
  if (!write_floor_textures(*model, write)) return false;
  if (!copy_world_files(*scene, request.world, write, diagnostics)) return false;
  if (!stage.commit(&why)) {
    diagnostics.error({out.string(), 0, 0}, why);
    return false;
  }
  report->simulated_seconds = sim.states().back().t;
  report->laser_scans = d.laser.size();
  report->imu_readings = d.imu.size();
  report->stereo_frames = d.stereo.size();
  report->path_length = sim.path_length();
  report->bytes = directory_bytes(out);
  report->wall_seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return true;
}

}  // namespace storey::sim
