// Generated multi-level buildings for measuring the pipeline on worlds nobody here wrote (issue
// 20): one to four storeys of rooms on both sides of a corridor, a stair hall at the west end
// with a flight up to each storey above, a split level a step or a ramp up in the east of the
// ground storey, doors anywhere along the rooms (some rooms reachable by two, some doors
// closed), glass partitions, furniture against the walls, columns, windows, a wing slanted off
// the east wall with a curved or straight end, an atrium (a void over the stair hall's south part
// with galleries round it on the storeys above), a mezzanine (a partial level part way up the top
// storey's stair hall, which rises above the roof to give it headroom), and a survey path
// `survey` that visits every room of every level, climbs to the top storey and comes back down, so
// that every level but the top one is entered twice. The same seed gives the same script.
#pragma once

#include <string>

namespace storey::sim {

struct BuildingGeneratorOptions {
  int min_storeys = 1, max_storeys = 4;  // at most 4
  double split_level_chance = 0.5;       // of a split level in the ground storey's east part
  double wing_chance = 0.5;              // of a slanted wing off the ground storey's east wall
  double gallery_chance = 0.5;    // of a void over the stair hall's south part (2 storeys or more)
  double mezzanine_chance = 0.4;  // of a mezzanine over the top storey's stair hall
};

struct GeneratedBuilding {
  std::string script;  // a scene script with the path `survey`
  int storeys = 0;
  bool split_level = false;
  bool ramp = false;            // the split level's way up a ramp (else a step)
  int glass_walls = 0;          // glass partitions
  bool wing = false;            // a wing off the ground storey's east wall, slanted
  double wing_angle_deg = 0.0;  // its axis from the corridor's, 15 to 45 deg either way
  int curved_walls = 0;         // the straight pieces of the wing's curved end (0: straight)
  int gallery_storeys = 0;      // storeys from the first whose hall floor has the void
  bool glass_parapet = false;   // the galleries' parapets glass (the laser sees through them)
  // A mezzanine: a level of its own part way up the top storey's stair hall (made that much
  // taller), over its west part, up a stair of its own, its open edges railed.
  bool mezzanine = false;
  double mezzanine_rise = 0.0;  // m above the top storey's floor
  bool mezzanine_glass_parapet = false;
  int rooms = 0;               // over all levels
  int closed_doors = 0;        // between rooms: the survey does not use them
  double survey_length = 0.0;  // m, the path's waypoints joined by straight lines
};

GeneratedBuilding generate_building(unsigned long long seed,
                                    const BuildingGeneratorOptions& options = {});

}  // namespace storey::sim
