// The stairs and ramps fusion over a run's frames (paper 004, section 5): the classes by Viterbi
// over a hidden Markov model, checked by the IMU (ground_imu_check.cpp), and each confirmed
// crossing placed where the IMU says the robot drove on it.
#include <algorithm>
#include <cmath>
#include <limits>

#include "ground_imu.hpp"
#include "ground_view.hpp"
#include "storey/core/angles.hpp"
#include "storey/semantics/ground_classifier.hpp"

namespace storey::semantics {
namespace {

using detail::ImuCrossing;
using detail::ImuTrack;

// The most likely classes of the frames when each keeps the class of the one before with
// probability `stay_probability` (Viterbi).
std::vector<GroundClass> viterbi_classes(const std::vector<GroundFrame>& frames,
                                         double stay_probability) {
  const std::size_t n = frames.size();
  std::vector<GroundClass> out(n, GroundClass::kFlat);
  constexpr int K = kGroundClassCount;
  const double stay = std::log(std::clamp(stay_probability, 1e-6, 1.0 - 1e-6));
  const double move = std::log((1.0 - std::clamp(stay_probability, 1e-6, 1.0 - 1e-6)) / (K - 1));
  const auto emit = [&](std::size_t f, int k) {
    return std::log(std::max(frames[f].probabilities[static_cast<std::size_t>(k)], 1e-9));
  };
  std::vector<std::array<double, K>> score(n);
  std::vector<std::array<int, K>> from(n);
  for (int k = 0; k < K; ++k) score[0][static_cast<std::size_t>(k)] = emit(0, k);
  for (std::size_t f = 1; f < n; ++f)
    for (int k = 0; k < K; ++k) {
      double best = -std::numeric_limits<double>::infinity();
      int arg = 0;
      for (int j = 0; j < K; ++j) {
        const double s = score[f - 1][static_cast<std::size_t>(j)] + (j == k ? stay : move);
        if (s > best) best = s, arg = j;
      }
      score[f][static_cast<std::size_t>(k)] = best + emit(f, k);
      from[f][static_cast<std::size_t>(k)] = arg;
    }
  int k = static_cast<int>(std::max_element(score[n - 1].begin(), score[n - 1].end()) -
                           score[n - 1].begin());
  for (std::size_t f = n; f-- > 0;) {
    out[f] = static_cast<GroundClass>(k);
    if (f > 0) k = from[f][static_cast<std::size_t>(k)];
  }
  return out;
}

// Each crossing placed along the odometry, from where the robot tilted onto it to where it came
// off, and the frames about it labelled by what they look at, as the training labels are
// (truth_ground_class's rule on that footprint). The network is late to see a low ramp, and its
// runs break up at the ends of a flight; the IMU knows where the robot drove on it.
void place_crossings(const std::vector<GroundFrame>& frames, const ImuTrack& track,
                     const std::vector<ImuCrossing>& crossings, const GroundFusionOptions& o,
                     std::vector<GroundClass>* classes, std::vector<GroundCrossing>* placed) {
  std::vector<GroundClass>& out = *classes;
  const std::size_t n = frames.size();
  const std::vector<OdometryReading>& odometry = track.odometry;
  std::vector<double> travelled(odometry.size(), 0.0);  // m along the odometry
  for (std::size_t i = 1; i < odometry.size(); ++i)
    travelled[i] = travelled[i - 1] + std::hypot(odometry[i].pose.x - odometry[i - 1].pose.x,
                                                 odometry[i].pose.y - odometry[i - 1].pose.y);
  const auto travelled_at = [&](double t) {
    return travelled[static_cast<std::size_t>(track.odometry_at(t) - odometry.begin())];
  };
  const GroundLabelOptions& view = o.view;
  const int samples = detail::view_points(view);
  double placed_until = -std::numeric_limits<double>::infinity();
  for (const ImuCrossing& x : crossings) {
    const double t_on = track.imu[x.on].timestamp, t_off = track.imu[x.off].timestamp;
    if (t_on <= placed_until) continue;  // the same crossing, confirmed by a run before
    const OdometryReading& p_on = *track.odometry_at(t_on);
    const OdometryReading& p_off = *track.odometry_at(t_off);
    Eigen::Vector2d foot(p_on.pose.x, p_on.pose.y);
    const Eigen::Vector2d span = Eigen::Vector2d(p_off.pose.x, p_off.pose.y) - foot;
    const double length = span.norm();
    if (length < o.min_length) continue;
    placed_until = t_off;
    if (placed) placed->push_back({x.c, t_on, t_off});
    const Eigen::Vector2d axis = span / length;
    // On stairs the tracks tilt onto the first nosing before the robot's middle reaches the
    // flight going up, and once it is past the top edge going down.
    if (x.c == GroundClass::kStairsUp) foot += o.stairs_up_shift * axis;
    if (x.c == GroundClass::kStairsDown) foot -= o.stairs_down_shift * axis;
    const double s_on = travelled_at(t_on), s_off = travelled_at(t_off);
    // The frames from where the footprint came into view to where the robot left it behind.
    std::size_t f = x.first_frame;
    while (f > 0 && s_on - travelled_at(frames[f - 1].timestamp) <= view.far) --f;
    for (; f < n && travelled_at(frames[f].timestamp) - s_off <= view.far; ++f) {
      if (out[f] != x.c && out[f] != GroundClass::kFlat) continue;  // another element's
      const OdometryReading& r = *track.odometry_at(frames[f].timestamp);
      const Eigen::Vector2d at(r.pose.x, r.pose.y),
          heading(std::cos(r.pose.theta), std::sin(r.pose.theta));
      if (heading.dot(axis) < std::cos(view.max_angle_deg * kRadiansPerDegree))
        continue;  // looking across
      const int inside =
          detail::view_points_on(at, heading, foot, axis, length, o.place_width, view);
      out[f] = inside >= view.share * samples ? x.c : GroundClass::kFlat;
    }
  }
}

}  // namespace

std::vector<GroundClass> fuse_ground_classes(const std::vector<GroundFrame>& frames,
                                             const std::vector<ImuReading>& imu,
                                             const std::vector<OdometryReading>& odometry,
                                             const GroundFusionOptions& o,
                                             std::vector<GroundCrossing>* placed) {
  if (placed) placed->clear();
  if (frames.empty()) return {};
  std::vector<GroundClass> out = viterbi_classes(frames, o.stay);
  if (imu.empty() || odometry.size() < 2) return out;
  ImuTrack track{imu, odometry, detail::held_pitches(imu, o.hold), 0.0};
  track.level = detail::level_pitch(out, frames, imu);
  const std::vector<ImuCrossing> crossings = detail::check_runs_by_imu(frames, track, o, &out);
  if (o.place) place_crossings(frames, track, crossings, o, &out, placed);
  return out;
}

}  // namespace storey::semantics
