#include "storey/semantics/flights.hpp"

#include <fmt/format.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>
#include <map>
#include <opencv2/imgcodecs.hpp>

#include "flight_steps.hpp"
#include "storey/core/angles.hpp"
#include "storey/core/statistics.hpp"
#include "storey/core/time_series.hpp"

namespace storey::semantics {
namespace {

using detail::fit_edges;
using detail::FlightPoint;
using detail::height_peaks;
using detail::HeightPeak;
using detail::Ladder;
using detail::riser_ladder;

// The trajectory entry nearest a time.
std::size_t nearest_pose(const MultiLevelMap& maps, double t) {
  return nearest_index(maps.trajectory, t);
}

struct Detection {
  GroundClass kind;
  std::size_t first = 0, last = 0;  // frames
};

// Where the robot saw a detection from: the frames it looked at it from standing level (before
// it drove onto it), the level, the pose it first saw it from and its mean heading then (the
// flight's axis).
struct FlightView {
  std::vector<std::size_t> use;  // frames
  std::size_t start = 0;         // trajectory entry of the first of them
  std::size_t level = 0;
  double heading = 0.0;
  Eigen::Vector2d axis, side, origin;
};

std::optional<FlightView> flight_view(const Detection& det, const MultiLevelMap& maps,
                                      const FlightOptions& o, const FlightDetection& frames) {
  FlightView view;
  std::vector<std::size_t>& use = view.use;
  for (std::size_t f = det.first; f <= det.last; ++f)
    if (std::abs(frames.frames.tilts[f].pitch) < o.level_pitch_deg * kRadiansPerDegree)
      use.push_back(f);
  if (use.empty()) return std::nullopt;
  view.start = nearest_pose(maps, frames.frames.timestamps[use.front()]);
  view.level = maps.level_of[view.start];
  double sx = 0.0, sy = 0.0;
  for (std::size_t f : use) {
    const Pose2& p = maps.trajectory[nearest_pose(maps, frames.frames.timestamps[f])].pose;
    sx += std::cos(p.theta), sy += std::sin(p.theta);
  }
  view.heading = std::atan2(sy, sx);
  view.axis = Eigen::Vector2d(std::cos(view.heading), std::sin(view.heading));
  view.side = Eigen::Vector2d(-view.axis.y(), view.axis.x());
  view.origin =
      Eigen::Vector2d(maps.trajectory[view.start].pose.x, maps.trajectory[view.start].pose.y);
  return view;
}

// No walls: the points of the cells of a 4 cm grid whose heights spread over more than 0.3 m
// (more than a riser) are left out.
std::vector<FlightPoint> without_walls(const std::vector<FlightPoint>& points) {
  std::map<std::pair<long, long>, std::vector<std::size_t>> cells;
  for (std::size_t i = 0; i < points.size(); ++i)
    cells[{std::lround(std::floor(points[i].u / 0.04)),
           std::lround(std::floor(points[i].v / 0.04))}]
        .push_back(i);
  std::vector<FlightPoint> flat;
  for (const auto& [cell, members] : cells) {
    if (members.size() < 3) continue;
    double lo = std::numeric_limits<double>::infinity(), hi = -lo;
    for (std::size_t i : members) lo = std::min(lo, points[i].z), hi = std::max(hi, points[i].z);
    if (hi - lo > 0.3) continue;
    for (std::size_t i : members) flat.push_back(points[i]);
  }
  return flat;
}

// The ground points of the view's frames on its level, in the flight's frame, levelled by the
// floor the frames see.
std::vector<FlightPoint> flight_points(const FlightView& view, const std::filesystem::path& dir,
                                       const Dataset& run, const MultiLevelMap& maps,
                                       const FlightOptions& o, const FlightDetection& frames) {
  GroundProfileOptions wide;
  wide.half_width = o.half_width;
  wide.max_distance = o.max_distance;
  wide.stride = 2;
  std::vector<FlightPoint> points;
  for (std::size_t f : view.use) {
    const std::size_t k = nearest_pose(maps, frames.frames.timestamps[f]);
    if (maps.level_of[k] != view.level) continue;
    const Pose2& p = maps.trajectory[k].pose;
    // Read once already by read_ground_frames, which reported a bad one.
    cv::Mat raw;
    DiagnosticList ignored;
    if (!read_disparity(dir / run.stereo[f].disparity, run.calibration.camera, &raw, ignored))
      continue;
    cv::Mat disparity;
    raw.convertTo(disparity, CV_32F, 1.0 / 256.0);
    const Eigen::Rotation2Dd turn(p.theta);
    for (const Eigen::Vector3d& q :
         ground_points(disparity, run.calibration.camera, wide, frames.frames.tilts[f])) {
      const Eigen::Vector2d w = turn * q.head<2>() + Eigen::Vector2d(p.x, p.y) - view.origin;
      const double z = q.z() - frames.floor.offset - frames.floor.slope * q.x();
      points.push_back({w.dot(view.axis), w.dot(view.side), z, f});
    }
  }
  return without_walls(points);
}

// Stairs: the rise from the ladder of height peaks, the treads' edges along the flight (each
// frame on its own, then their median), the count of risers. Sets the stairs' fields of `out`,
// the start edge `start_u` along the axis and the points across the treads `across`; false when
// the points show no staircase.
bool measure_stairs(const std::vector<FlightPoint>& points, const FlightView& view, bool up,
                    double dz, Flight* out, double* start_u, std::vector<double>* across) {
  // All heights to 2.5 m: the levels' height difference from SLAM can be off by a riser on a
  // short flight, and the upper floor seen from below is the last tread.
  const std::vector<HeightPeak> strong = height_peaks(points, 0.04, 2.5);
  std::vector<double> peaks;
  for (const HeightPeak& p : strong) peaks.push_back(p.height);
  if (peaks.empty()) return false;
  // A staircase: risers of 9 to 30 cm, its treads from the first on each a riser above the
  // one before (a flight seen from too far above shows only noise at every height), three or
  // more of them, or most peaks' points on them (the upper treads of a flight seen from
  // below, near the camera's height, and things beside it add peaks of their own).
  const Ladder ladder = riser_ladder(peaks, 0.09, 0.3);
  if (ladder.rungs == 0) return false;
  double rise = ladder.rise;
  double on_steps = 0.0, all = 0.0;
  for (const HeightPeak& p : strong) {
    all += p.points;
    if (std::abs(p.height - std::round(p.height / rise) * rise) < 0.2 * rise) on_steps += p.points;
  }
  if (ladder.rungs < 3 && on_steps < 0.7 * all) return false;
  // Each riser's tread: the strongest peak within a fifth of a riser of where it should be;
  // then the rise refined on them all (least squares of heights against their numbers).
  std::map<int, HeightPeak> tread_at;
  const auto find_treads = [&] {
    tread_at.clear();
    for (const HeightPeak& p : strong) {
      const int n = static_cast<int>(std::lround(p.height / rise));
      if (n < 1 || std::abs(p.height - n * rise) >= 0.2 * rise) continue;
      if (!tread_at.count(n) || tread_at[n].points < p.points) tread_at[n] = p;
    }
  };
  find_treads();
  {
    double snh = 0.0, snn = 0.0;
    for (const auto& [n, p] : tread_at) snh += n * p.height, snn += double(n) * n;
    if (snn > 0.0) rise = snh / snn;
  }
  find_treads();
  // The risers: as many as the treads seen, or as the levels' height difference holds, the
  // more of the two (the images never see a riser too many; a tall flight's top is out of
  // sight from below, and a short one's height difference from SLAM can be a riser short).
  const int seen = tread_at.empty() ? 0 : tread_at.rbegin()->first;
  const int count =
      std::max({2, seen, std::isnan(dz) ? 0 : static_cast<int>(std::lround(std::abs(dz) / rise))});
  // Each tread's edge: up, its front (the riser below it), seen from below; down, its far
  // end (the next riser), seen from above. Fitted along the flight: edge = u0 + n * tread.
  // Each frame on its own (pooled, the nearest noise of any frame would set the edges), then
  // the median over the frames; all frames pooled where fewer than two give a line.
  const auto tread_edges = [&](const std::function<bool(const FlightPoint&)>& keep,
                               std::size_t min_points, std::vector<double>* v_out) {
    std::vector<std::pair<double, double>> edges;  // (n, u)
    for (const auto& [n, peak] : tread_at) {
      const double h = peak.height;
      std::vector<double> u, v;
      for (const FlightPoint& p : points)
        if (keep(p) && std::abs(p.z - h) < 0.25 * rise) u.push_back(p.u), v.push_back(p.v);
      if (u.size() < min_points) continue;
      edges.push_back({up ? n - 1.0 : n, quantile(u, up ? 0.03 : 0.97)});
      // The width from the treads, not the floor above or below (as wide as the room).
      if (v_out && n < count) v_out->insert(v_out->end(), v.begin(), v.end());
    }
    return edges;
  };
  double tread = 0.0;
  if (!fit_edges(tread_edges([](const FlightPoint&) { return true; }, 30, across), &tread, start_u))
    return false;
  std::vector<double> treads, starts;
  for (std::size_t f : view.use) {
    double t = 0.0, u0 = 0.0;
    if (fit_edges(tread_edges([f](const FlightPoint& p) { return p.frame == f; }, 15, nullptr), &t,
                  &u0) &&
        t > 0.12 && t < 0.6)
      treads.push_back(t), starts.push_back(u0);
  }
  // How well the frames agree: the median's standard error from their spread (a pooled fit,
  // 5 cm).
  out->tread_error = 0.05;
  if (treads.size() >= 2) {
    tread = quantile(treads, 0.5), *start_u = quantile(starts, 0.5);
    std::vector<double> off;
    for (double t : treads) off.push_back(std::abs(t - tread));
    out->tread_error =
        1.25 * 1.4826 * quantile(off, 0.5) / std::sqrt(static_cast<double>(treads.size()));
  }
  if (tread < 0.12 || tread > 0.6) return false;

  out->count = count;
  out->rise = rise;
  out->level_difference = std::abs(dz);
  out->tread = tread;
  out->length = count * tread;
  return true;
}

// A ramp: the slope from the IMU's pitch while the robot drove it (else the points' plane), its
// foot, rise and length. Sets the ramp's fields of `out`, `start_u` and `across` as
// measure_stairs does; false when the points show no ramp.
bool measure_ramp(const std::vector<FlightPoint>& points, const Dataset& run, double seen,
                  double until, double sign, double dz, const FlightOptions& o, Flight* out,
                  double* start_u, std::vector<double>* across) {
  std::vector<double> pitches;
  for (const ImuReading& r : run.imu)
    if (r.timestamp >= seen && r.timestamp <= until &&
        std::abs(r.pitch) > 1.5 * kRadiansPerDegree &&
        std::abs(r.pitch) < 25.0 * kRadiansPerDegree && r.pitch * sign < 0.0)
      pitches.push_back(std::abs(r.pitch));
  std::vector<FlightPoint> sloped;
  for (const FlightPoint& p : points)
    if (p.z > 0.03 && (std::isnan(dz) || p.z < std::abs(dz) - 0.03)) sloped.push_back(p);
  if (sloped.size() < 100) return false;
  double mu = 0, mz = 0;
  for (const FlightPoint& p : sloped) mu += p.u, mz += p.z;
  mu /= sloped.size(), mz /= sloped.size();
  double suu = 0, suz = 0;
  for (const FlightPoint& p : sloped)
    suu += (p.u - mu) * (p.u - mu), suz += (p.u - mu) * (p.z - mz);
  if (suu <= 0.0 || suz <= 0.0) return false;
  const double gradient = suz / suu;
  out->slope_from_imu = pitches.size() >= 10;
  out->slope = out->slope_from_imu ? quantile(pitches, 0.5) : std::atan(gradient);
  // Flatter than 1.5 deg is no ramp (the robot's IMU would not see it either); steeper than
  // 18 deg is a flight of stairs the network took for a ramp (the robot pitches
  // 25 to 35 deg on stairs), or no ramp at all.
  if (out->slope < 1.5 * kRadiansPerDegree || out->slope > o.max_ramp_slope_deg * kRadiansPerDegree)
    return false;
  // Where the plane meets the level: the start edge (up) or, down, the top edge. With the
  // IMU's slope, the median of where each point's own line of that slope meets it (the
  // plane's gradient from points seen from afar, tilted a little, moves its foot by metres
  // on a ramp of 10 deg).
  *start_u = mu - mz / gradient;
  if (out->slope_from_imu) {
    std::vector<double> feet;
    for (const FlightPoint& p : sloped) feet.push_back(p.u - p.z / std::tan(out->slope));
    *start_u = quantile(feet, 0.5);
  }
  if (std::isnan(dz)) {
    std::vector<double> z;
    for (const FlightPoint& p : sloped) z.push_back(p.z);
    out->rise = quantile(z, 0.98);
  } else {
    out->rise = std::abs(dz);
  }
  out->length = out->rise / std::tan(out->slope);
  // The width: the points on the fitted plane (within 3 cm), not the walls' feet beside it,
  // and 8 cm or more above the level (near its foot, the floor beside it is on the plane).
  for (const FlightPoint& p : sloped)
    if (p.z > 0.08 && std::abs(p.z - mz - gradient * (p.u - mu)) < 0.03) across->push_back(p.v);
  return true;
}

// Measures one detection; false when its points show no flight.
bool measure(const Detection& det, const std::filesystem::path& dir, const Dataset& run,
             const MultiLevelMap& maps, const FlightOptions& o, const FlightDetection& frames,
             Flight* out) {
  const bool stairs = is_stairs(det.kind);
  const bool up = det.kind == GroundClass::kStairsUp || det.kind == GroundClass::kRampUp;
  const std::optional<FlightView> view = flight_view(det, maps, o, frames);
  if (!view) return false;
  std::vector<FlightPoint> points = flight_points(*view, dir, run, maps, o, frames);
  if (points.size() < 200) return false;
  const std::size_t level = view->level;

  // The level it leads to: the trajectory's next level change after it was seen.
  out->to_level.reset();
  const double seen = frames.frames.timestamps[det.first];
  for (std::size_t k = view->start; k < maps.trajectory.size(); ++k) {
    if (maps.trajectory[k].timestamp > frames.frames.timestamps[det.last] + o.crossing_time) break;
    if (maps.level_of[k] != level) {
      out->to_level = maps.level_of[k];
      break;
    }
  }
  const double dz = out->to_level ? maps.levels[*out->to_level].z - maps.levels[level].z
                                  : std::numeric_limits<double>::quiet_NaN();
  const double sign = up ? 1.0 : -1.0;
  // Heights counted from the level, positive along the flight's way (down flights flipped).
  for (FlightPoint& p : points) p.z *= sign;
  out->kind = stairs ? "stairs" : "ramp";
  out->frames = det.last - det.first + 1;
  out->first_seen = seen;
  out->last_seen = frames.frames.timestamps[det.last];

  double start_u = 0.0;
  std::vector<double> across;
  if (stairs
          ? !measure_stairs(points, *view, up, dz, out, &start_u, &across)
          : !measure_ramp(points, run, seen, frames.frames.timestamps[det.last] + o.crossing_time,
                          sign, dz, o, out, &start_u, &across))
    return false;
  if (across.size() < 30) return false;
  const double left = quantile(across, 0.98), right = quantile(across, 0.02);
  out->width = left - right;
  out->width_points = across.size();
  const double centre = 0.5 * (left + right);
  // Written from the lower level up where the robot crossed it: a down flight then starts at
  // its foot, the far end, on the level below. Not crossed, a down flight goes down from here.
  Eigen::Vector2d edge = view->origin + start_u * view->axis + centre * view->side;
  out->yaw = view->heading;
  out->level = level;
  out->seen_from_below = up;
  if (!up && !out->to_level) out->rise = -out->rise;
  if (!up && out->to_level) {
    const double run_length = stairs ? (out->count - 1) * out->tread : out->length;
    edge += run_length * view->axis;
    out->level = *out->to_level;
    out->to_level = level;
    // The foot in the lower level's frame.
    const LevelAlignment& a = maps.levels[level].transform;
    const LevelAlignment& b = maps.levels[out->level].transform;
    const Eigen::Vector2d building =
        Eigen::Rotation2Dd(a.dtheta) * edge + Eigen::Vector2d(a.dx, a.dy);
    edge = Eigen::Rotation2Dd(-b.dtheta) * (building - Eigen::Vector2d(b.dx, b.dy));
    out->yaw = wrap_angle(view->heading + kPi + a.dtheta - b.dtheta);
  }
  out->at = edge;
  return true;
}

}  // namespace

Eigen::Vector2d flight_middle(const Flight& f) {
  return f.at + 0.5 * f.length * Eigen::Vector2d(std::cos(f.yaw), std::sin(f.yaw));
}

bool detect_flights(const std::filesystem::path& dir, const Dataset& run, const MultiLevelMap& maps,
                    const GroundClassifier& classifier, const FlightOptions& o,
                    FlightDetection* out, DiagnosticList& diagnostics,
                    const std::function<void(double)>& progress) {
  *out = {};
  if (!read_ground_frames(dir, run, classifier.profile_options(), nullptr, {}, &out->frames,
                          diagnostics, progress))
    return false;
  for (std::size_t i = 0; i < out->frames.features.size(); ++i)
    out->classified.push_back(
        {out->frames.timestamps[i], classifier.classify(out->frames.features[i])});
  out->fused =
      fuse_ground_classes(out->classified, run.imu, run.odometry, o.fusion, &out->crossings);
  {
    // The floor the flights are measured against (FlightDetection::floor).
    std::vector<double> offsets, slopes;
    for (std::size_t i = 0; i < out->fused.size(); ++i)
      if (out->fused[i] == GroundClass::kFlat && out->frames.floors[i]) {
        offsets.push_back(out->frames.floors[i]->offset);
        slopes.push_back(out->frames.floors[i]->slope);
      }
    if (offsets.size() >= 10) out->floor = {quantile(offsets, 0.5), quantile(slopes, 0.5)};
  }
  if (maps.trajectory.empty()) return true;

  std::vector<Flight> found;
  for (std::size_t a = 0; a < out->fused.size();) {
    std::size_t b = a;
    while (b + 1 < out->fused.size() && out->fused[b + 1] == out->fused[a]) ++b;
    Flight f;
    if (out->fused[a] != GroundClass::kFlat && static_cast<int>(b - a + 1) >= o.min_frames &&
        measure({out->fused[a], a, b}, dir, run, maps, o, *out, &f))
      found.push_back(f);
    a = b + 1;
  }
  // One flight seen twice (up, then back down): the detections whose middles meet, in the
  // building's frame, are averaged by their frames.
  const auto building_middle = [&](const Flight& f) {
    const LevelAlignment& t = maps.levels[f.level].transform;
    return Eigen::Vector2d(Eigen::Rotation2Dd(t.dtheta) * flight_middle(f) +
                           Eigen::Vector2d(t.dx, t.dy));
  };
  std::vector<bool> merged(found.size(), false);
  for (std::size_t i = 0; i < found.size(); ++i) {
    if (merged[i]) continue;
    std::vector<const Flight*> group = {&found[i]};
    for (std::size_t j = i + 1; j < found.size(); ++j) {
      const Flight& g = found[j];
      if (merged[j] || g.kind != found[i].kind || g.level != found[i].level ||
          (building_middle(g) - building_middle(found[i])).norm() >
              std::max(o.merge_distance, 0.5 * std::max(g.length, found[i].length)) ||
          std::cos(g.yaw - found[i].yaw) < std::cos(30.0 * kRadiansPerDegree))
        continue;
      merged[j] = true;
      group.push_back(&g);
    }
    Flight f = found[i];
    const bool imu =
        std::any_of(group.begin(), group.end(), [](const Flight* g) { return g->slope_from_imu; });
    const bool below =
        std::any_of(group.begin(), group.end(), [](const Flight* g) { return g->seen_from_below; });
    double weight = 0.0, slope_weight = 0.0, place_weight = 0.0, tread_weight = 0.0,
           width_weight = 0.0;
    Eigen::Vector2d at = Eigen::Vector2d::Zero(), heading = Eigen::Vector2d::Zero();
    f.width = f.rise = f.tread = f.slope = 0.0;
    f.frames = 0;
    for (const Flight* g : group) {
      const double w = static_cast<double>(g->frames);
      weight += w;
      // The place from below where it was seen from there: it is in the lower level's frame.
      if (g->seen_from_below || !below) {
        at += w * g->at;
        heading += w * Eigen::Vector2d(std::cos(g->yaw), std::sin(g->yaw));
        place_weight += w;
      }
      // The width by the points it was measured on (from above, a ramp shows few).
      f.width += static_cast<double>(g->width_points) * g->width, f.rise += w * g->rise;
      width_weight += static_cast<double>(g->width_points);
      // The tread by how well each view's frames agree (from above, the treads nearest the
      // edge hide the ones below them, and their ends scatter).
      const double tw = 1.0 / (g->tread_error * g->tread_error + 0.003 * 0.003);
      f.tread += tw * g->tread, tread_weight += tw;
      // The IMU's slope, where one of them has it, is the better one.
      if (g->slope_from_imu || !imu) f.slope += w * g->slope, slope_weight += w;
      f.frames += g->frames;
      // The most risers a view saw or its crossing's height difference holds (a view never
      // sees one too many: measure_stairs), and the crossing's height difference.
      f.count = std::max(f.count, g->count);
      if (!f.to_level && g->to_level) {
        f.to_level = g->to_level;
        f.level_difference = g->level_difference;
      }
      f.first_seen = std::min(f.first_seen, g->first_seen);
      f.last_seen = std::max(f.last_seen, g->last_seen);
    }
    f.at = at / place_weight;
    f.seen_from_below = below;
    f.yaw = std::atan2(heading.y(), heading.x());
    f.width /= std::max(width_weight, 1.0), f.rise /= weight;
    f.width_points = static_cast<std::size_t>(width_weight);
    f.tread /= std::max(tread_weight, 1e-12);
    f.tread_error = 1.0 / std::sqrt(std::max(tread_weight, 1e-12));
    f.slope /= std::max(slope_weight, 1e-9);
    f.slope_from_imu = imu;
    if (f.kind == "stairs") {
      f.length = f.count * f.tread;
    } else {
      f.length = std::abs(f.rise) / std::tan(f.slope);
    }
    out->flights.push_back(f);
  }
  return true;
}

}  // namespace storey::semantics
