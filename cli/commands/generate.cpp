// storey generate building: a random multi-level building as a scene script, with its survey
// path (sim/include/storey/sim/buildings.hpp).
#include <fmt/format.h>

#include <cstdio>
#include <memory>
#include <string>

#include "../command.hpp"
#include "storey/core/file_io.hpp"
#include "storey/sim/buildings.hpp"

namespace storey::cli {
namespace {

struct GenerateBuildingArgs {
  unsigned long long seed = 1;
  int min_storeys = 1, max_storeys = 4;
  double split_level_chance = 0.5;
  double wing_chance = 0.5;
  double gallery_chance = 0.5;
  double mezzanine_chance = 0.4;
  std::string output;
};

int run_generate_building(const GenerateBuildingArgs& args) {
  if (args.output.empty()) return usage_error("generate building", "-o FILE is required");
  if (args.min_storeys > args.max_storeys)
    return usage_error("generate building", "--min-storeys is more than --max-storeys");
  sim::BuildingGeneratorOptions options;
  options.min_storeys = args.min_storeys;
  options.max_storeys = args.max_storeys;
  options.split_level_chance = args.split_level_chance;
  options.wing_chance = args.wing_chance;
  options.gallery_chance = args.gallery_chance;
  options.mezzanine_chance = args.mezzanine_chance;
  const sim::GeneratedBuilding b = sim::generate_building(args.seed, options);
  std::string why;
  if (!write_file_atomically(args.output, b.script, &why)) return fail(args.output, why);
  const std::string wing =
      !b.wing ? ""
              : fmt::format(", a wing {:.0f} deg off with its end {}", b.wing_angle_deg,
                            b.curved_walls > 0 ? fmt::format("curved ({} pieces)", b.curved_walls)
                                               : std::string("straight"));
  const std::string gallery =
      b.gallery_storeys == 0
          ? ""
          : fmt::format(", an atrium over the stair hall to storey {} ({} parapets)",
                        b.gallery_storeys, b.glass_parapet ? "glass" : "wooden");
  const std::string mezzanine =
      !b.mezzanine ? ""
                   : fmt::format(", a mezzanine {:.2f} m up the top storey's hall ({} parapet)",
                                 b.mezzanine_rise, b.mezzanine_glass_parapet ? "glass" : "wooden");
  std::printf(
      "%s: %d storey(s)%s%s%s%s, %d rooms, %d closed doors, %d glass walls, a survey of %.0f m "
      "(path "
      "survey)\n",
      args.output.c_str(), b.storeys,
      !b.split_level ? ""
      : b.ramp       ? " and a split level up a ramp"
                     : " and a split level up a step",
      wing.c_str(), gallery.c_str(), mezzanine.c_str(), b.rooms, b.closed_doors, b.glass_walls,
      b.survey_length);
  return 0;
}

}  // namespace

void add_generate_command(CLI::App& app, CommandList& commands) {
  CLI::App* generate = app.add_subcommand("generate", "Generate worlds to test the pipeline on");
  generate->require_subcommand(1);
  auto args = std::make_shared<GenerateBuildingArgs>();
  CLI::App* building = generate->add_subcommand(
      "building", "A random multi-level building with a survey path (`survey`), by seed");
  building->add_option("--seed", args->seed, "the same seed gives the same building")
      ->check(CLI::Range(0ull, 1000000000000ull));
  building->add_option("--min-storeys", args->min_storeys, "storeys at least")
      ->check(CLI::Range(1, 4));
  building->add_option("--max-storeys", args->max_storeys, "and at most")->check(CLI::Range(1, 4));
  building
      ->add_option("--split-level-chance", args->split_level_chance,
                   "the chance of a split level a step up in the ground storey's east part")
      ->check(CLI::Range(0.0, 1.0));
  building
      ->add_option("--wing-chance", args->wing_chance,
                   "the chance of a wing slanted 15 to 45 deg off the ground storey's east wall")
      ->check(CLI::Range(0.0, 1.0));
  building
      ->add_option("--gallery-chance", args->gallery_chance,
                   "the chance of a void over the stair hall, galleries round it above")
      ->check(CLI::Range(0.0, 1.0));
  building
      ->add_option("--mezzanine-chance", args->mezzanine_chance,
                   "the chance of a mezzanine part way up the top storey's stair hall")
      ->check(CLI::Range(0.0, 1.0));
  building->add_option("-o,--output", args->output, "the scene script to write")->required();
  commands.push_back({building, [args] { return run_generate_building(*args); }});
}

}  // namespace storey::cli
