// buildings_bench [--seeds N] [--first-seed S] [--work DIR] [--sheet FILE.png]: generated
// buildings (storey generate building) simulated, mapped, extracted and measured with the
// default settings only, a row per building, then the distribution (median, 10th and 90th
// percentile) of each figure, and a contact sheet: per building a row of its levels' maps with
// the world's walls (green matched, red missed) and the extracted ones (blue matched, orange
// not), for a person to scan. Issue 20's targets are printed beside the figures; it never fails
// on them.
#include <fmt/format.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <map>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <set>
#include <string>
#include <vector>

#include "storey/core/dataset.hpp"
#include "storey/core/file_io.hpp"
#include "storey/core/level_maps.hpp"
#include "storey/core/statistics.hpp"
#include "storey/script/scene.hpp"
#include "storey/semantics/building.hpp"
#include "storey/semantics/evaluation.hpp"
#include "storey/semantics/flights.hpp"
#include "storey/semantics/ground_classifier.hpp"
#include "storey/semantics/options.hpp"
#include "storey/sim/buildings.hpp"
#include "storey/sim/simulate.hpp"
#include "storey/sim/survey_plan.hpp"
#include "storey/slam/evaluation.hpp"
#include "storey/slam/mapping.hpp"
#include "storey/slam/options.hpp"

namespace fs = std::filesystem;
using namespace storey;

namespace {

struct Row {
  unsigned long long seed = 0;
  int storeys = 0;
  bool split = false;
  std::size_t levels = 0, truth_levels = 0;
  bool merged = false;       // two truth levels on one map level
  double right_level = 0.0;  // of the poses, on the map level their truth level mostly is
  double ate_worst = 0.0;    // m, the worst level's rms
  // m: the trajectory of every level fitted to the truth at once, rms. The ATE fits level by
  // level; this is how far SLAM put the storeys off each other.
  double alignment = 0.0;
  double height_worst = 0.0;  // m, the extracted levels' heights against the truth's, worst
  double recall = 0.0, precision = 0.0, ends = 0.0;
  double floor_iou = 0.0;  // the median level's
  std::size_t flights = 0, flights_found = 0, false_flights = 0;
  std::size_t doors_seen = 0, doors_found = 0;
  double seconds = 0.0;
  std::vector<semantics::SemanticEvaluationImage> images;
};

// The extracted level heights against the truth levels their poses were on (the map level's
// majority), the worst difference.
double worst_height(const script::Scene& extracted, const script::Scene& truth,
                    const semantics::SemanticErrors& e) {
  std::map<std::string, std::string> truth_of;  // map level id -> truth level
  for (const semantics::LevelSemanticErrors& l : e.per_level) truth_of[l.level] = l.truth_level;
  double worst = 0.0;
  for (const script::Element& el : extracted.elements()) {
    if (el.kind() != "level") continue;
    const script::Value* name = el.value("name");
    const script::Value* z = el.value("z");
    if (!name || !z) continue;
    const auto it = truth_of.find(name->text);
    if (it == truth_of.end()) continue;
    const script::Element* t = truth.find(it->second);
    const script::Value* tz = t ? t->value("z") : nullptr;
    if (tz) worst = std::max(worst, std::abs(z->number - tz->number));
  }
  return worst;
}

// What a bench run reads again of an earlier one in the same work directory.
enum class Reuse { kNothing, kRuns, kMaps };

bool bench_building(const fs::path& work, unsigned long long seed, bool planned, Reuse reuse,
                    const slam::MappingOptions& mapping,
                    const semantics::ExtractionOptions& extraction, Row* row) {
  const auto start = std::chrono::steady_clock::now();
  const sim::GeneratedBuilding b = sim::generate_building(seed);
  row->seed = seed;
  row->storeys = b.storeys;
  row->split = b.split_level;
  const fs::path dir = work / fmt::format("building_{}", seed);
  std::error_code ec;
  fs::create_directories(dir, ec);
  std::string why;
  // With --planned, the world is building.scene and the simulator drives plan.scene (which
  // includes it): truth/world.scene is the name the simulator keeps for the script it drives.
  const fs::path world = dir / (planned ? "building.scene" : "world.scene");
  // With --reuse-runs, a run simulated before from this very script is read again.
  bool simulated = false;
  if (reuse != Reuse::kNothing) {
    std::string ignored;
    const std::optional<std::string> before = read_file(world, &ignored);
    simulated = before && *before == b.script && fs::exists(dir / "run" / "dataset.yaml");
  }
  if (!simulated && !write_file_atomically(world, b.script, &why)) {
    std::fprintf(stderr, "%s: error: %s\n", world.c_str(), why.c_str());
    return false;
  }
  DiagnosticList d;
  sim::SimulateRequest r;
  r.world = world;
  r.path = "survey";
  if (planned && !simulated) {
    const std::optional<sim::SurveyPlan> plan = sim::plan_survey_of_file(world, {}, d);
    if (!plan || !write_file_atomically(
                     dir / "plan.scene",
                     sim::format_survey_script(*plan, "building.scene", "planned", 0.4), &why)) {
      std::fprintf(stderr, "seed %llu: no plan:\n%s%s\n", seed, d.to_string().c_str(), why.c_str());
      return false;
    }
  }
  if (planned) {
    r.world = dir / "plan.scene";
    r.path = "planned";
  }
  r.output = dir / "run";
  r.seed = seed;
  sim::SimulateReport report;
  const std::optional<Dataset> run = simulated || sim::simulate(r, &report, d)
                                         ? read_dataset(r.output, d)
                                         : std::optional<Dataset>();
  const std::optional<script::Scene> truth =
      run ? script::load_scene(r.output / "truth" / "world.scene", {}, d) : std::nullopt;
  // With --reuse-maps, the maps written beside that run are read again instead of mapping it.
  const bool mapped =
      simulated && reuse == Reuse::kMaps && fs::exists(dir / "maps" / "levels.yaml");
  const std::optional<MultiLevelMap> map =
      !truth   ? std::nullopt
      : mapped ? read_multi_level_map(dir / "maps", d)
               : slam::map_recording(*run, mapping, d, nullptr, {}, r.output);
  if (!map) {
    std::fprintf(stderr, "seed %llu:\n%s", seed, d.to_string().c_str());
    return false;
  }
  const slam::TruthErrors slam_errors = slam::truth_errors(*map, run->truth);
  row->levels = slam_errors.levels;
  row->truth_levels = slam_errors.truth_levels;
  for (const slam::LevelError& l : slam_errors.per_level)
    row->ate_worst = std::max(row->ate_worst, l.ate_rmse);
  semantics::Building building = semantics::extract_building(*map, extraction);
  semantics::FlightDetection detection;
  if (!semantics::detect_flights(r.output, *run, *map, semantics::GroundClassifier::builtin(),
                                 extraction.flights, &detection, d)) {
    std::fprintf(stderr, "seed %llu:\n%s", seed, d.to_string().c_str());
    return false;
  }
  semantics::add_flights(&building, std::move(detection.flights), extraction);
  const std::string script = semantics::format_building_scene(building, "bench");
  // The maps and the extraction kept beside the run: a change of the extraction can be measured
  // on them (storey extract DIR/maps --run DIR/run, storey eval semantics) without mapping again.
  if ((!mapped && !write_multi_level_map(*map, dir / "maps", d)) ||
      !write_file_atomically(dir / "extracted.scene", script, &why)) {
    std::fprintf(stderr, "seed %llu:\n%s%s\n", seed, d.to_string().c_str(), why.c_str());
    return false;
  }
  const std::optional<script::Scene> extracted =
      script::load_scene_from_string(script, "building.scene", {}, d);
  if (!extracted) {
    std::fprintf(stderr, "seed %llu:\n%s", seed, d.to_string().c_str());
    return false;
  }
  semantics::SemanticEvaluationOptions options;
  options.laser_height = run->calibration.laser_to_robot.z;
  const semantics::SemanticErrors e =
      semantics::evaluate_semantics(*extracted, *truth, *map, run->truth, options, &row->images);
  row->alignment = e.alignment_rmse;
  row->recall = e.recall();
  row->precision = e.precision();
  row->ends = e.endpoint_error_mean;
  std::vector<double> ious;
  for (const semantics::LevelSemanticErrors& l : e.per_level) ious.push_back(l.floor_iou);
  row->floor_iou = quantile(ious, 0.5);
  row->flights = e.flights.size();
  for (const semantics::FlightMatch& f : e.flights) row->flights_found += !f.found_id.empty();
  row->false_flights = e.false_flights;
  row->doors_seen = e.truth_doors_seen;
  row->doors_found = e.doors_found;
  std::size_t poses = 0, right = 0;
  for (const auto& [truth_level, found] : e.level_assignment) {
    std::size_t most = 0;
    for (const auto& [level, count] : found) {
      poses += count;
      most = std::max(most, count);
    }
    right += most;
  }
  row->right_level = poses ? static_cast<double>(right) / static_cast<double>(poses) : 0.0;
  std::map<std::string, std::set<std::string>> truths_of_level;
  for (const auto& [truth_level, found] : e.level_assignment)
    for (const auto& [level, count] : found)
      if (count * 20 > poses / std::max<std::size_t>(e.level_assignment.size(), 1))
        truths_of_level[level].insert(truth_level);
  for (const auto& [level, truths] : truths_of_level)
    row->merged = row->merged || truths.size() > 1;
  row->height_worst = worst_height(*extracted, *truth, e);
  row->seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return true;
}

void write_sheet(const std::vector<Row>& rows, const std::string& file) {
  constexpr int kHeight = 240;
  std::vector<cv::Mat> lines;
  int width = 0;
  for (const Row& r : rows) {
    std::vector<cv::Mat> tiles;
    cv::Mat label(kHeight, 90, CV_8UC3, cv::Scalar(255, 255, 255));
    cv::putText(label, fmt::format("{}", r.seed), {8, 40}, cv::FONT_HERSHEY_SIMPLEX, 1.0,
                cv::Scalar(0, 0, 0), 2);
    tiles.push_back(label);
    for (const semantics::SemanticEvaluationImage& i : r.images) {
      if (i.image.empty()) continue;
      cv::Mat scaled;
      const double f = static_cast<double>(kHeight) / i.image.rows;
      cv::resize(i.image, scaled, {}, f, f, cv::INTER_AREA);
      cv::copyMakeBorder(scaled, scaled, 0, 0, 0, 6, cv::BORDER_CONSTANT,
                         cv::Scalar(255, 255, 255));
      tiles.push_back(scaled);
    }
    cv::Mat line;
    cv::hconcat(tiles, line);
    width = std::max(width, line.cols);
    lines.push_back(line);
  }
  for (cv::Mat& l : lines)
    cv::copyMakeBorder(l, l, 0, 6, 0, width - l.cols, cv::BORDER_CONSTANT,
                       cv::Scalar(255, 255, 255));
  cv::Mat sheet;
  if (lines.empty()) return;
  cv::vconcat(lines, sheet);
  if (!cv::imwrite(file, sheet)) std::fprintf(stderr, "%s: error: cannot write\n", file.c_str());
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"Generated buildings through the whole pipeline with the default settings"};
  int seeds = 30;
  unsigned long long first = 1;
  std::string work = "/tmp/storey_buildings", sheet;
  app.add_option("--seeds", seeds, "buildings")->check(CLI::Range(1, 100000));
  app.add_option("--first-seed", first, "the first building's seed");
  app.add_option("--work", work, "a directory for the worlds and their runs");
  app.add_option("--sheet", sheet, "the contact sheet PNG (default WORK/contact_sheet.png)");
  bool planned = false;
  app.add_flag("--planned", planned,
               "drive storey plan's tour (at the generator's 0.4 m/s) instead of the generator's "
               "survey");
  bool reuse_runs = false, reuse_maps = false;
  app.add_flag("--reuse-runs", reuse_runs,
               "read the runs WORK holds from the same scripts again instead of simulating them "
               "(a change of SLAM or extraction measured on the same data; its seconds then leave "
               "the simulation out)");
  app.add_flag("--reuse-maps", reuse_maps,
               "read the runs and the maps WORK holds again, mapping only a run it has no maps of "
               "(a change of the extraction measured on the same maps)");
  std::string config, extract_config;
  app.add_option("--config", config,
                 "settings of storey map --config, to set a change beside the defaults");
  app.add_option("--extract-config", extract_config,
                 "settings of storey extract --config, to set a change beside the defaults");
  CLI11_PARSE(app, argc, argv);
  const Reuse reuse = reuse_maps ? Reuse::kMaps : reuse_runs ? Reuse::kRuns : Reuse::kNothing;
  slam::MappingOptions mapping;
  if (!config.empty()) {
    DiagnosticList d;
    if (!slam::read_mapping_options(config, &mapping, d)) {
      std::fprintf(stderr, "%s", d.to_string().c_str());
      return 2;
    }
  }
  semantics::ExtractionOptions extraction;
  if (!extract_config.empty()) {
    DiagnosticList d;
    if (!semantics::read_extraction_options(extract_config, &extraction, d)) {
      std::fprintf(stderr, "%s", d.to_string().c_str());
      return 2;
    }
  }
  if (sheet.empty()) sheet = (fs::path(work) / "contact_sheet.png").string();
  std::printf("%-6s %3s %5s %7s %6s %7s %7s %7s %7s %7s %7s %7s %6s %8s %7s %6s %7s\n", "seed",
              "st", "split", "levels", "merged", "right", "ATE m", "align m", "z m", "recall",
              "precis", "ends m", "floor", "flights", "false", "doors", "wall s");
  std::vector<Row> rows;
  for (int i = 0; i < seeds; ++i) {
    Row r;
    if (!bench_building(work, first + static_cast<unsigned long long>(i), planned, reuse, mapping,
                        extraction, &r))
      continue;
    std::printf(
        "%-6llu %3d %5s %3zu/%-3zu %6s %6.1f%% %7.3f %7.3f %7.3f %6.1f%% %6.1f%% %7.3f %5.1f%% "
        "%4zu/%-3zu "
        "%7zu %3zu/%-2zu %7.0f\n",
        r.seed, r.storeys, r.split ? "yes" : "no", r.levels, r.truth_levels,
        r.merged ? "yes" : "no", 100.0 * r.right_level, r.ate_worst, r.alignment, r.height_worst,
        100.0 * r.recall, 100.0 * r.precision, r.ends, 100.0 * r.floor_iou, r.flights_found,
        r.flights, r.false_flights, r.doors_found, r.doors_seen, r.seconds);
    std::fflush(stdout);
    rows.push_back(std::move(r));
  }
  if (rows.empty()) return 1;
  const auto column = [&](auto get) {
    std::vector<double> v;
    for (const Row& r : rows) v.push_back(get(r));
    return v;
  };
  const auto line = [&](const char* name, std::vector<double> v, const char* target) {
    std::printf("%-28s %9.3f %9.3f %9.3f   %s\n", name, quantile(v, 0.5), quantile(v, 0.1),
                quantile(v, 0.9), target);
  };
  std::printf("\n%zu of %d buildings through every stage\n", rows.size(), seeds);
  std::printf("%-28s %9s %9s %9s   %s\n", "figure", "median", "10th", "90th", "issue 20's target");
  std::size_t all_levels = 0, found = 0, flights = 0, false_flights = 0, seen = 0, doors = 0;
  for (const Row& r : rows) {
    all_levels += r.levels == r.truth_levels && !r.merged;
    found += r.flights_found;
    flights += r.flights;
    false_flights += r.false_flights;
    seen += r.doors_seen;
    doors += r.doors_found;
  }
  line("poses on their right level", column([](const Row& r) { return r.right_level; }),
       "99 % of visits");
  line("ATE, worst level (m)", column([](const Row& r) { return r.ate_worst; }),
       "90th at most 0.05, none over 0.15");
  line("levels' alignment (m)", column([](const Row& r) { return r.alignment; }),
       "none set (the ATE's 0.05 would be the bar)");
  line("level heights, worst (m)", column([](const Row& r) { return r.height_worst; }),
       "90th within 0.01");
  line("wall recall", column([](const Row& r) { return r.recall; }), "median 0.95, 10th 0.90");
  line("wall precision", column([](const Row& r) { return r.precision; }),
       "median 0.95, 10th 0.90");
  line("wall ends (m)", column([](const Row& r) { return r.ends; }), "0.05 on average");
  line("floor IoU, median level", column([](const Row& r) { return r.floor_iou; }), "median 0.90");
  line("seconds a building", column([](const Row& r) { return r.seconds; }), "3 levels under 180");
  std::printf("every level found, none merged: %zu of %zu buildings (target 95 %%)\n", all_levels,
              rows.size());
  std::printf(
      "flights found: %zu of %zu (target 95 %%); false: %zu in %zu buildings (target at "
      "most 1 in 10)\n",
      found, flights, false_flights, rows.size());
  std::printf("doorways found: %zu of %zu seen (target 90 %%)\n", doors, seen);
  write_sheet(rows, sheet);
  std::printf("contact sheet: %s\n", sheet.c_str());
  return 0;
}
