#include "storey/slam/evaluation.hpp"

#include <Eigen/Geometry>
#include <map>

#include "storey/core/level_maps.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <sstream>

#include "storey/core/angles.hpp"
#include "storey/core/file_io.hpp"
#include "storey/core/statistics.hpp"

namespace storey::slam {
namespace {

// a^-1 * b for planar poses.
Pose2 between(const Pose2& a, const Pose2& b) {
  const double c = std::cos(a.theta), s = std::sin(a.theta);
  const double dx = b.x - a.x, dy = b.y - a.y;
  return {c * dx + s * dy, -s * dx + c * dy, wrap_angle(b.theta - a.theta)};
}

// Timestamps in time order, for the one nearest a given time.
class NearestInTime {
 public:
  explicit NearestInTime(const std::vector<double>& timestamps)
      : timestamps_(timestamps), order_(timestamps.size()) {
    for (std::size_t i = 0; i < order_.size(); ++i) order_[i] = i;
    std::sort(order_.begin(), order_.end(),
              [&](std::size_t a, std::size_t b) { return timestamps_[a] < timestamps_[b]; });
  }
  // The index of the timestamp nearest t, or -1 when none is within `tolerance`.
  long find(double t, double tolerance) const {
    auto it = std::lower_bound(order_.begin(), order_.end(), t,
                               [&](std::size_t i, double value) { return timestamps_[i] < value; });
    long best = -1;
    double best_dt = tolerance;
    for (auto c : {it, it == order_.begin() ? it : it - 1}) {
      if (c == order_.end()) continue;
      const double dt = std::abs(timestamps_[*c] - t);
      if (dt <= best_dt) {
        best_dt = dt;
        best = static_cast<long>(*c);
      }
    }
    return best;
  }

 private:
  const std::vector<double>& timestamps_;
  std::vector<std::size_t> order_;
};

std::vector<double> timestamps_of(const std::vector<TimedPose>& poses) {
  std::vector<double> t;
  t.reserve(poses.size());
  for (const TimedPose& p : poses) t.push_back(p.timestamp);
  return t;
}

void mean_std(const std::vector<double>& v, double* mean, double* sd) {
  if (v.empty()) return;
  double sum = 0, sum2 = 0;
  for (double x : v) sum += x;
  *mean = sum / static_cast<double>(v.size());
  for (double x : v) sum2 += (x - *mean) * (x - *mean);
  *sd = std::sqrt(sum2 / static_cast<double>(v.size()));
}

}  // namespace

bool read_relations(const std::filesystem::path& path, std::vector<Relation>* relations,
                    DiagnosticList& diagnostics) {
  return for_each_numbers_line(path, 8, "t1 t2 dx dy dz roll pitch yaw", diagnostics,
                               [&](const std::vector<double>& v) {
                                 relations->push_back({v[0], v[1], {v[2], v[3], v[7]}});
                               });
}

std::vector<TimedPose> odometry_trajectory(const Dataset& log) {
  std::vector<TimedPose> out;
  for (const LaserScan& s : log.laser)
    if (s.has_pose) out.push_back({s.timestamp, s.odometry});
  return out;
}

std::vector<MatchedRelation> match_relations(const std::vector<double>& timestamps,
                                             const std::vector<Relation>& relations,
                                             double tolerance) {
  const NearestInTime nearest(timestamps);
  std::vector<MatchedRelation> out;
  for (std::size_t i = 0; i < relations.size(); ++i) {
    const long a = nearest.find(relations[i].t1, tolerance);
    const long b = nearest.find(relations[i].t2, tolerance);
    if (a < 0 || b < 0 || a == b) continue;
    out.push_back({i, static_cast<std::size_t>(a), static_cast<std::size_t>(b)});
  }
  return out;
}

RelationErrors relation_errors(const std::vector<TimedPose>& trajectory,
                               const std::vector<Relation>& relations, double tolerance) {
  RelationErrors r;
  r.total = relations.size();
  std::vector<double> translation, rotation;
  for (const MatchedRelation& m :
       match_relations(timestamps_of(trajectory), relations, tolerance)) {
    const Pose2 estimated = between(trajectory[m.first].pose, trajectory[m.second].pose);
    const Pose2 error = between(relations[m.relation].delta, estimated);
    translation.push_back(std::hypot(error.x, error.y));
    rotation.push_back(std::abs(error.theta));
  }
  r.evaluated = translation.size();
  mean_std(translation, &r.translation_mean, &r.translation_std);
  mean_std(rotation, &r.rotation_mean, &r.rotation_std);
  r.translation_median = median(translation);
  r.rotation_median = median(rotation);
  return r;
}

PlanarAte planar_ate(const std::vector<Eigen::Vector2d>& estimate,
                     const std::vector<Eigen::Vector2d>& truth) {
  PlanarAte out;
  const std::size_t n = std::min(estimate.size(), truth.size());
  if (n < 2) return out;
  // The best rotation and translation in the plane, in closed form (Umeyama's without scale):
  // centroids, then the angle of sum(cross) over sum(dot) of the centred points.
  Eigen::Vector2d ca = Eigen::Vector2d::Zero(), cb = Eigen::Vector2d::Zero();
  for (std::size_t i = 0; i < n; ++i) {
    ca += estimate[i];
    cb += truth[i];
  }
  ca /= static_cast<double>(n);
  cb /= static_cast<double>(n);
  double dot = 0.0, cross = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    const Eigen::Vector2d p = estimate[i] - ca, q = truth[i] - cb;
    dot += p.dot(q);
    cross += p.x() * q.y() - p.y() * q.x();
  }
  const Eigen::Rotation2Dd r(std::atan2(cross, dot));
  double sum = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    const double d = (r * (estimate[i] - ca) + cb - truth[i]).norm();
    sum += d * d;
    out.max = std::max(out.max, d);
  }
  out.rmse = std::sqrt(sum / static_cast<double>(n));
  return out;
}

PlanarRpe planar_rpe(const std::vector<Pose2>& estimate, const std::vector<Pose2>& truth,
                     double delta, const std::vector<std::size_t>& segment) {
  PlanarRpe out;
  const std::size_t n = std::min(estimate.size(), truth.size());
  const auto same_run = [&](std::size_t i, std::size_t j) {
    return segment.size() < n || segment[i] == segment[j];
  };
  // The motion from a to b in a's frame.
  const auto relative = [](const Pose2& a, const Pose2& b, Eigen::Vector2d* t, double* turn) {
    const double c = std::cos(a.theta), s = std::sin(a.theta);
    const double dx = b.x - a.x, dy = b.y - a.y;
    *t = Eigen::Vector2d(c * dx + s * dy, -s * dx + c * dy);
    *turn = wrap_angle(b.theta - a.theta);
  };
  // The true path's length from the first pose to each.
  std::vector<double> along(n, 0.0);
  for (std::size_t i = 1; i < n; ++i)
    along[i] = along[i - 1] + std::hypot(truth[i].x - truth[i - 1].x, truth[i].y - truth[i - 1].y);
  double sum_t = 0.0, sum_r = 0.0;
  std::size_t j = 0;
  for (std::size_t i = 0; i + 1 < n; ++i) {
    j = std::max(j, i);
    // (Within a nanometre: ten steps of 0.1 m are a metre.)
    const double far = delta - 1e-9;
    while (j + 1 < n && along[j] - along[i] < far && same_run(i, j + 1)) ++j;
    if (along[j] - along[i] < far || !same_run(i, j)) continue;
    Eigen::Vector2d te, tt;
    double re = 0.0, rt = 0.0;
    relative(estimate[i], estimate[j], &te, &re);
    relative(truth[i], truth[j], &tt, &rt);
    const double dr = wrap_angle(re - rt);
    sum_t += (te - tt).squaredNorm();
    sum_r += dr * dr;
    ++out.pairs;
  }
  if (out.pairs > 0) {
    out.translation_rmse = std::sqrt(sum_t / static_cast<double>(out.pairs));
    out.rotation_rmse = std::sqrt(sum_r / static_cast<double>(out.pairs));
  }
  return out;
}

PoseFileErrors pose_file_errors(const std::vector<TimedPose>& estimate,
                                const std::vector<TimedPose>& reference, double tolerance) {
  PoseFileErrors out;
  const std::vector<double> estimate_times = timestamps_of(estimate);
  const std::vector<double> reference_times = timestamps_of(reference);
  const ScanClock ours = timestamp_clock(estimate_times);
  const ScanClock theirs = timestamp_clock(reference_times);
  std::vector<Eigen::Vector2d> a, b;
  std::vector<Pose2> pa, pb;
  const auto pair = [&](const Pose2& x, const Pose2& y) {
    a.emplace_back(x.x, x.y);
    b.emplace_back(y.x, y.y);
    pa.push_back(x);
    pb.push_back(y);
  };
  if (ours.usable && theirs.usable) {
    const NearestInTime nearest(reference_times);
    for (std::size_t i = 0; i < estimate.size(); ++i) {
      const long k = nearest.find(estimate_times[i], tolerance);
      if (k >= 0) pair(estimate[i].pose, reference[static_cast<std::size_t>(k)].pose);
    }
    if (a.empty()) out.problem = fmt::format("no pose has a reference pose within {} s", tolerance);
  } else if (estimate.size() == reference.size()) {
    out.by_index = true;
    for (std::size_t i = 0; i < estimate.size(); ++i) pair(estimate[i].pose, reference[i].pose);
  } else {
    out.problem =
        fmt::format("{} has no clock ({}), and {} poses cannot be paired with {} by index",
                    ours.usable ? "the reference" : "the trajectory",
                    ours.usable ? theirs.problem : ours.problem, estimate.size(), reference.size());
  }
  out.paired = a.size();
  if (out.paired >= 2) {
    out.ate = planar_ate(a, b);
    out.rpe = planar_rpe(pa, pb, 1.0);
  }
  return out;
}

TruthErrors truth_errors(const MultiLevelMap& map, const std::vector<TruthSample>& truth) {
  TruthErrors out;
  out.levels = map.levels.size();
  std::vector<std::string> names;
  for (const TruthSample& t : truth)
    if (std::find(names.begin(), names.end(), t.level) == names.end()) names.push_back(t.level);
  out.truth_levels = names.size();
  // Truth by time (both come from the same clock in a simulated run).
  std::vector<std::size_t> order(truth.size());
  for (std::size_t i = 0; i < order.size(); ++i) order[i] = i;
  std::sort(order.begin(), order.end(),
            [&](std::size_t a, std::size_t b) { return truth[a].timestamp < truth[b].timestamp; });
  const auto find = [&](double t) -> const TruthSample* {
    const auto it = std::lower_bound(order.begin(), order.end(), t, [&](std::size_t i, double v) {
      return truth[i].timestamp < v - 1e-3;
    });
    if (it == order.end() || std::abs(truth[*it].timestamp - t) > 1e-3) return nullptr;
    return &truth[*it];
  };
  double z0 = 0.0;
  for (std::size_t k = 0; k < map.levels.size(); ++k) {
    LevelError e;
    e.id = map.levels[k].id;
    std::vector<Eigen::Vector2d> ours, theirs;
    std::vector<Pose2> our_poses, their_poses;
    std::vector<std::size_t> visit;  // a new one each time the trajectory comes back
    std::vector<double> z;
    std::map<std::string, std::size_t> votes;
    std::size_t visits = 0, previous = 0;
    for (std::size_t i = 0; i < map.trajectory.size(); ++i) {
      if (map.level_of[i] != k) continue;
      const TruthSample* t = find(map.trajectory[i].timestamp);
      if (t == nullptr) continue;
      if (!our_poses.empty() && i != previous + 1) ++visits;
      previous = i;
      ours.emplace_back(map.trajectory[i].pose.x, map.trajectory[i].pose.y);
      theirs.emplace_back(t->pose.x, t->pose.y);
      our_poses.push_back(map.trajectory[i].pose);
      their_poses.push_back({t->pose.x, t->pose.y, t->pose.yaw});
      visit.push_back(visits);
      z.push_back(t->pose.z);
      ++votes[t->level];
    }
    e.poses = ours.size();
    std::size_t best = 0;
    for (const auto& [name, n] : votes)
      if (n > best) {
        best = n;
        e.truth_level = name;
      }
    const PlanarAte ate = planar_ate(ours, theirs);
    e.ate_rmse = ate.rmse;
    e.ate_max = ate.max;
    e.rpe = planar_rpe(our_poses, their_poses, 1.0, visit);
    const double truth_z = median(z);
    if (k == 0) z0 = truth_z;
    e.z_error = map.levels[k].z - (truth_z - z0);
    out.per_level.push_back(e);
  }
  return out;
}

}  // namespace storey::slam
