// The element library's schema: every element kind, every parameter with its type, unit,
// default and valid range. The interpreter checks scripts against it, `storey kinds` prints it,
// and a test checks that docs/scene-language.md documents every entry.
#pragma once

#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "storey/script/value.hpp"

namespace storey::script {

enum class ParamType {
  kLength,     // metres; accepts m, cm, mm
  kAngle,      // degrees in scripts; accepts deg, rad
  kNumber,     // dimensionless
  kInteger,    // dimensionless whole number
  kBool,       // true / false
  kString,     // free text
  kFile,       // a file name, relative to the script that names it
  kEnum,       // one of `choices`, written as a name
  kReference,  // the id of an element of one of `reference_kinds`
  kPoint2,     // (x, y) in metres
  kPoint3,     // (x, y, z) in metres
  kSize2,      // (width, depth) in metres, both > 0
  kSize3,      // (width, depth, height) in metres, all > 0
  kScale,      // a number, or (sx, sy, sz)
  kPolygon,    // [(x, y), ...] at least 3 points, metres
  kPolygons,   // [[(x, y), ...], ...] a list of polygons
  kPoints,     // [(x, y) or (x, y, z), ...] waypoints, metres
  kColor,      // "#rrggbb" or (r, g, b) with components in 0..1
};

const char* param_type_name(ParamType type);

struct ParamSpec {
  std::string name;
  ParamType type = ParamType::kNumber;
  std::optional<Value> default_value;  // none: required, or derived (see default_text)
  bool required = false;
  std::string default_text;  // how the default reads in the documentation
  double min = -1e300;       // valid range of numbers and each coordinate (internal units)
  double max = 1e300;
  std::vector<std::string> choices;          // kEnum
  std::vector<std::string> reference_kinds;  // kReference
  std::string doc;
};

struct KindSpec {
  std::string name;
  std::string
      category;  // "structure", "opening", "furniture", "object", "definition", "navigation"
  std::string doc;
  std::vector<ParamSpec> params;

  const ParamSpec* find(std::string_view param) const;
};

// All element kinds, in documentation order.
const std::vector<KindSpec>& element_kinds();
const KindSpec* find_kind(std::string_view name);

// Built-in material ids usable without an `add material` (plaster, brick, wood, ...).
const std::vector<std::string>& builtin_material_names();

// Hard limits that keep absurd input a clear error instead of a crash or an out-of-memory.
struct Limits {
  double max_coordinate = 10000.0;               // m; |x|, |y|, |z| of any point
  double max_size = 1000.0;                      // m; any length, width, height, thickness
  std::size_t max_elements = 2'000'000;          // elements alive at once
  std::size_t max_statements = 20'000'000;       // statements executed (loops included)
  std::size_t max_loop_iterations = 10'000'000;  // iterations of one loop
  std::size_t max_polygon_points = 100'000;
  std::size_t max_path_points = 1'000'000;
  std::size_t max_include_depth = 64;
  std::uint64_t max_triangles = 50'000'000;
  // A floor's or ceiling's points times the most edges of its outline and holes that one line
  // across it meets: the tessellator's work grows with both (a jagged outline of 10,000 points
  // took 21 s, of 25,000 points more than 5 minutes). About 4 s at the limit.
  std::uint64_t max_triangulation_work = 2'000'000;
  // Pixels of a `texture=` image, read from its header (storey render's limit for one image).
  std::uint64_t max_texture_pixels = std::uint64_t{16384} * 16384;
};

// The nearest of candidates to word by edit distance, for "did you mean ...?"; empty if none
// is close enough.
std::string closest_match(std::string_view word, const std::vector<std::string>& candidates);

}  // namespace storey::script
