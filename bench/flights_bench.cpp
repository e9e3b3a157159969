// The stairs and ramps end to end on generated worlds the built-in classifier was not trained
// on (storey train ground-classifier's held-out seeds): each world simulated (kept in WORK and
// reused), mapped by SLAM, its flights detected and measured from the stereo frames, and the
// extracted flight compared with the world's. Prints a line a world, then the means, the
// classifier's confusion over all frames, and its speed.
//
//   build/bench/flights_bench [WORK [FIRST_SEED [COUNT [frames] [unplaced]]]]
//                                                        (default /tmp/ground 1001 16)
//
// The fused classes are also scored without placing the IMU's crossings, side by side; with
// `unplaced` the flights are measured on those (GroundFusionOptions::place false).
//
// With `frames`, each world's frames are also printed a letter each (f flat, S/s stairs up/down,
// R/r ramp up/down, . not scored): the truth, the network's, the fused; then the floor the
// flights were measured against, and the stairs and ramps extracted.
#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <string>

#include "storey/core/angles.hpp"
#include "storey/core/time_series.hpp"
#include "storey/script/scene.hpp"
#include "storey/semantics/building.hpp"
#include "storey/semantics/evaluation.hpp"
#include "storey/semantics/flights.hpp"
#include "storey/sim/ground_worlds.hpp"
#include "storey/slam/mapping.hpp"

namespace fs = std::filesystem;
using namespace storey;

namespace {

const semantics::GroundClassifier& model() {
  return semantics::GroundClassifier::builtin();
}

char letter(std::optional<semantics::GroundClass> c) {
  return c ? "fSsRr"[int(*c)] : '.';
}

// What the worlds add up to.
struct Totals {
  semantics::ConfusionMatrix per_frame, fused, fused_unplaced, per_frame_away, fused_away;
  double classify_seconds = 0.0;
  std::size_t classified = 0;
  struct Sum {
    int n = 0;
    double rise = 0, tread = 0, width = 0, slope = 0, position = 0, yaw = 0;
    double worst_rise = 0, worst_tread = 0, worst_slope = 0;
    int count_wrong = 0;
  } stairs, ramps;
  int missed = 0, extra = 0;
  struct CrossingSum {
    int n = 0;
    double on = 0, off = 0, on2 = 0, off2 = 0;
  };
  std::array<CrossingSum, semantics::kGroundClassCount> crossing_sums{};
};
using Sum = Totals::Sum;
using CrossingSum = Totals::CrossingSum;

// Each labelled frame in the confusion matrices: the network's, fused with and without placing,
// and those more than 2 frames from a change of the truth's class.
void score_frames(const semantics::RunGroundFrames& labelled,
                  const semantics::FlightDetection& detection,
                  const std::vector<semantics::GroundClass>& fused_without_placing,
                  Totals* totals) {
  Totals& t = *totals;
  for (std::size_t k = 0; k < labelled.truth.size(); ++k) {
    if (!labelled.truth[k]) continue;
    const semantics::GroundClass raw =
        semantics::most_likely(detection.classified[k].probabilities);
    t.per_frame.add(*labelled.truth[k], raw);
    t.fused.add(*labelled.truth[k], detection.fused[k]);
    t.fused_unplaced.add(*labelled.truth[k], fused_without_placing[k]);
    // Frames more than 2 from a change of the truth's class: the label's edge (a quarter of
    // the points 0.7 to 2.5 m ahead on the flight) is sharp, the ground's look is not.
    bool near_change = false;
    for (std::size_t j = k >= 2 ? k - 2 : 0; j <= std::min(k + 2, labelled.truth.size() - 1); ++j)
      near_change = near_change || labelled.truth[j] != labelled.truth[k];
    if (near_change) continue;
    t.per_frame_away.add(*labelled.truth[k], raw);
    t.fused_away.add(*labelled.truth[k], detection.fused[k]);
  }
}

// The truth's, the network's and the fusion's class of every frame as a letter, and the floor.
void print_frame_letters(unsigned long long seed, const semantics::RunGroundFrames& labelled,
                         const semantics::FlightDetection& detection) {
  std::string truth_line, raw_line, fused_line;
  for (std::size_t k = 0; k < labelled.truth.size(); ++k) {
    truth_line += letter(labelled.truth[k]);
    raw_line += letter(semantics::most_likely(detection.classified[k].probabilities));
    fused_line += letter(detection.fused[k]);
  }
  std::printf("%llu truth %s\n%llu net   %s\n%llu fused %s\n", seed, truth_line.c_str(), seed,
              raw_line.c_str(), seed, fused_line.c_str());
  std::printf("%llu floor %.4f m, %.2f deg\n", seed, detection.floor.offset,
              std::atan(detection.floor.slope) * storey::kDegreesPerRadian);
}

// Where the IMU placed each crossing against the truth's flight: how far past the edge it drove
// onto (on) and off (off), along its way (positive: placed late).
void score_crossings(unsigned long long seed, const Dataset& run, const script::Scene& truth,
                     const semantics::FlightDetection& detection, bool print_frames,
                     Totals* totals) {
  for (const semantics::GroundCrossing& c : detection.crossings) {
    const auto pose_at = [&](double t) {  // the first truth sample at or after t, or the last
      return run.truth[std::min(first_at_or_after(run.truth, t), run.truth.size() - 1)].pose;
    };
    const Pose3 on = pose_at(c.on), off = pose_at(c.off);
    double best = 1e9, e_on = 0, e_off = 0, length = 0;
    for (const script::Element& el : truth.elements()) {
      const std::optional<script::FlightFootprint> fp = script::flight_footprint(el);
      if (!fp) continue;
      const Eigen::Vector2d origin(fp->x, fp->y), axis(std::cos(fp->yaw), std::sin(fp->yaw));
      const double len = fp->length;
      const double u_on = (Eigen::Vector2d(on.x, on.y) - origin).dot(axis);
      const double u_off = (Eigen::Vector2d(off.x, off.y) - origin).dot(axis);
      const double dir = u_off >= u_on ? 1.0 : -1.0;
      const double entry = dir > 0 ? 0.0 : len, exit = dir > 0 ? len : 0.0;
      const double miss = std::abs(u_on - entry) + std::abs(u_off - exit);
      if (miss < best)
        best = miss, e_on = (u_on - entry) * dir, e_off = (u_off - exit) * dir, length = len;
    }
    CrossingSum& cs = totals->crossing_sums[static_cast<int>(c.ground)];
    ++cs.n, cs.on += e_on, cs.off += e_off, cs.on2 += e_on * e_on, cs.off2 += e_off * e_off;
    if (print_frames)
      std::printf("%llu crossing %c on %+.3f m, off %+.3f m, of %.2f m\n", seed, letter(c.ground),
                  e_on, e_off, length);
  }
}

// Each truth flight's errors, printed and summed.
void score_flights(unsigned long long seed, const semantics::SemanticErrors& e, Totals* totals) {
  Totals& t = *totals;
  Sum& stairs = t.stairs;
  Sum& ramps = t.ramps;
  t.extra += static_cast<int>(e.extracted_flights) - static_cast<int>(e.flights.size());
  for (const semantics::FlightMatch& f : e.flights) {
    if (f.found_id.empty()) {
      ++t.missed;
      std::printf("%-6llu %-7s not found\n", seed, f.kind.c_str());
      continue;
    }
    Sum& s = f.kind == "stairs" ? stairs : ramps;
    ++s.n;
    s.width += std::abs(f.width_error);
    s.position += f.position_error;
    s.yaw += f.yaw_error_deg;
    if (f.kind == "stairs") {
      s.rise += std::abs(f.rise_error);
      s.tread += std::abs(f.tread_error);
      s.worst_rise = std::max(s.worst_rise, std::abs(f.rise_error));
      s.worst_tread = std::max(s.worst_tread, std::abs(f.tread_error));
      s.count_wrong += f.count_error != 0;
      std::printf("%-6llu %-7s %+8.1f%% %+8.1f%% %+7d %+8.1f%% %9s %8.3f %8.1f\n", seed, "stairs",
                  100 * f.rise_error, 100 * f.tread_error, f.count_error, 100 * f.width_error, "",
                  f.position_error, f.yaw_error_deg);
    } else {
      s.slope += std::abs(f.slope_error_deg);
      s.worst_slope = std::max(s.worst_slope, std::abs(f.slope_error_deg));
      std::printf("%-6llu %-7s %9s %9s %7s %+8.1f%% %+9.2f %8.3f %8.1f\n", seed, "ramp", "", "", "",
                  100 * f.width_error, f.slope_error_deg, f.position_error, f.yaw_error_deg);
    }
  }
}

void print_summary(const Totals& t, bool place) {
  const Sum& stairs = t.stairs;
  const Sum& ramps = t.ramps;
  const int missed = t.missed, extra = t.extra;
  const auto& crossing_sums = t.crossing_sums;
  const semantics::ConfusionMatrix &per_frame = t.per_frame, &fused = t.fused,
                                   &fused_unplaced = t.fused_unplaced,
                                   &per_frame_away = t.per_frame_away, &fused_away = t.fused_away;
  const double classify_seconds = t.classify_seconds;
  const std::size_t classified = t.classified;
  const auto mean = [](double v, int n) { return n ? v / n : 0.0; };
  std::printf(
      "\nstairs (%d): |rise| %.1f%% (worst %.1f%%), |tread| %.1f%% (worst %.1f%%), count wrong "
      "%d, |width| %.1f%%, foot %.3f m, yaw %.1f deg\n",
      stairs.n, 100 * mean(stairs.rise, stairs.n), 100 * stairs.worst_rise,
      100 * mean(stairs.tread, stairs.n), 100 * stairs.worst_tread, stairs.count_wrong,
      100 * mean(stairs.width, stairs.n), mean(stairs.position, stairs.n),
      mean(stairs.yaw, stairs.n));
  std::printf(
      "ramps (%d): |slope| %.2f deg (worst %.2f), |width| %.1f%%, foot %.3f m, yaw %.1f deg\n",
      ramps.n, mean(ramps.slope, ramps.n), ramps.worst_slope, 100 * mean(ramps.width, ramps.n),
      mean(ramps.position, ramps.n), mean(ramps.yaw, ramps.n));
  std::printf("flights not found %d, extracted beyond the world's %d\n", missed, extra);
  std::printf("\ncrossings placed by the IMU, past the truth's edges (mean +- sd):\n");
  for (int c = 1; c < semantics::kGroundClassCount; ++c) {
    const CrossingSum& cs = crossing_sums[static_cast<std::size_t>(c)];
    if (!cs.n) continue;
    const double on = cs.on / cs.n, off = cs.off / cs.n;
    std::printf(
        "  %-11s %3d: on %+.3f +- %.3f m, off %+.3f +- %.3f m\n",
        std::string(semantics::ground_class_name(static_cast<semantics::GroundClass>(c))).c_str(),
        cs.n, on, std::sqrt(std::max(0.0, cs.on2 / cs.n - on * on)), off,
        std::sqrt(std::max(0.0, cs.off2 / cs.n - off * off)));
  }
  std::printf("\nper frame:\n%s\nfused and filtered by the IMU%s:\n%s", per_frame.to_text().c_str(),
              place ? ", the crossings placed" : "", fused.to_text().c_str());
  if (place)
    std::printf("\nthe same, the crossings not placed (GroundFusionOptions::place false):\n%s",
                fused_unplaced.to_text().c_str());
  std::printf(
      "\nframes more than 2 from a change of the truth's class: per frame %.1f%% of %zu, "
      "fused %.1f%%\n",
      100.0 * per_frame_away.accuracy(), per_frame_away.total(), 100.0 * fused_away.accuracy());
  std::printf("\nreading, classifying, fusing and measuring: %.1f ms a frame (%zu frames)\n",
              1000.0 * classify_seconds / std::max<std::size_t>(classified, 1), classified);
}

// One world: simulated (once), mapped, its flights detected and measured, scored into `totals`;
// false, the errors printed, when a stage fails.
bool bench_world(const fs::path& work, unsigned long long seed,
                 const semantics::FlightOptions& flight_options,
                 const semantics::GroundFusionOptions& unplaced, bool print_frames,
                 Totals* totals) {
  const fs::path dir = work / fmt::format("world_{}", seed);
  const fs::path run_dir = dir / "run";
  DiagnosticList d;
  if (!sim::ensure_ground_world(seed, dir, {}, {}, d)) {
    std::fputs(d.to_string().c_str(), stderr);
    return false;
  }
  const std::optional<Dataset> run = read_dataset(run_dir, d);
  const std::optional<script::Scene> truth =
      run ? script::load_scene(run_dir / "truth" / "world.scene", {}, d) : std::nullopt;
  const std::optional<MultiLevelMap> map =
      run ? slam::map_recording(*run, slam::MappingOptions{}, d, nullptr, {}, run_dir)
          : std::nullopt;
  if (!run || !truth || !map) {
    std::fputs(d.to_string().c_str(), stderr);
    return false;
  }
  semantics::Building building = semantics::extract_building(*map, {});
  semantics::FlightDetection detection;
  DiagnosticList read;
  const auto t0 = std::chrono::steady_clock::now();
  if (!semantics::detect_flights(run_dir, *run, *map, model(), flight_options, &detection, read)) {
    std::fputs(read.to_string().c_str(), stderr);
    return false;
  }
  totals->classify_seconds +=
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  totals->classified += detection.classified.size();
  // The labels, for the confusion matrices.
  semantics::RunGroundFrames labelled;
  semantics::read_ground_frames(run_dir, *run, model().profile_options(), &*truth, {}, &labelled,
                                read);
  // The fusion once more without placing the crossings, to compare.
  score_frames(
      labelled, detection,
      semantics::fuse_ground_classes(detection.classified, run->imu, run->odometry, unplaced),
      totals);
  if (print_frames) print_frame_letters(seed, labelled, detection);
  score_crossings(seed, *run, *truth, detection, print_frames, totals);
  semantics::add_flights(&building, detection.flights);
  const std::string scene = semantics::format_building_scene(building, "bench");
  if (print_frames)
    for (std::size_t k = scene.find("\nadd "); k != std::string::npos;
         k = scene.find("\nadd ", k + 1))
      if (scene.compare(k + 5, 6, "stairs") == 0 || scene.compare(k + 5, 4, "ramp") == 0)
        std::printf("%llu %s\n", seed,
                    scene.substr(k + 1, scene.find('\n', k + 1) - k - 1).c_str());
  const std::optional<script::Scene> extracted =
      script::load_scene_from_string(scene, "building.scene", {}, d);
  if (!extracted) {
    std::fputs(d.to_string().c_str(), stderr);
    return false;
  }
  const semantics::SemanticErrors e =
      semantics::evaluate_semantics(*extracted, *truth, *map, run->truth, {});
  score_flights(seed, e, totals);
  return true;
}

}  // namespace

int main(int argc, char** argv) {
  const fs::path work = argc > 1 ? argv[1] : "/tmp/ground";
  const unsigned long long first = argc > 2 ? std::stoull(argv[2]) : 1001;
  const int count = argc > 3 ? std::stoi(argv[3]) : 16;
  bool print_frames = false, place = true;
  for (int i = 4; i < argc; ++i) {
    print_frames = print_frames || std::string(argv[i]) == "frames";
    place = place && std::string(argv[i]) != "unplaced";
  }
  semantics::FlightOptions flight_options;
  flight_options.fusion.place = place;
  semantics::GroundFusionOptions unplaced = flight_options.fusion;
  unplaced.place = false;
  Totals totals;
  std::printf("%-6s %-7s %9s %9s %7s %9s %9s %8s %8s\n", "seed", "kind", "rise", "tread", "count",
              "width", "slope deg", "foot m", "yaw deg");
  for (int i = 0; i < count; ++i)
    if (!bench_world(work, first + static_cast<unsigned long long>(i), flight_options, unplaced,
                     print_frames, &totals))
      return 1;
  print_summary(totals, place);
  return 0;
}
