// The element library's parameter table (the single source of truth for names, units, defaults
// and ranges; docs/scene-language.md documents it and a test keeps the two in step).
#include "storey/script/schema.hpp"

#include <algorithm>
#include <numbers>

#include "storey/core/angles.hpp"

namespace storey::script {

const char* param_type_name(ParamType type) {
  switch (type) {
    case ParamType::kLength:
      return "length";
    case ParamType::kAngle:
      return "angle";
    case ParamType::kNumber:
      return "number";
    case ParamType::kInteger:
      return "integer";
    case ParamType::kBool:
      return "boolean";
    case ParamType::kString:
      return "string";
    case ParamType::kFile:
      return "file";
    case ParamType::kEnum:
      return "name";
    case ParamType::kReference:
      return "id";
    case ParamType::kPoint2:
      return "point (x, y)";
    case ParamType::kPoint3:
      return "point (x, y, z)";
    case ParamType::kSize2:
      return "size (w, d)";
    case ParamType::kSize3:
      return "size (w, d, h)";
    case ParamType::kScale:
      return "scale";
    case ParamType::kPolygon:
      return "polygon";
    case ParamType::kPolygons:
      return "list of polygons";
    case ParamType::kPoints:
      return "list of points";
    case ParamType::kColor:
      return "colour";
  }
  return "value";
}

const ParamSpec* KindSpec::find(std::string_view param) const {
  for (const ParamSpec& p : params) {
    if (p.name == param) return &p;
  }
  return nullptr;
}

namespace {

const Limits kLimits;

Value num(double v) {
  return Value::make_number(v);
}
Value len(double v) {
  return Value::make_number(v, Dimension::kLength);
}
Value ang(double deg) {
  return Value::make_number(deg * kRadiansPerDegree, Dimension::kAngle);
}
Value name(const char* n) {
  return Value::make_name(n);
}
Value tup(std::initializer_list<double> xs) {
  std::vector<Value> items;
  for (double x : xs) items.push_back(Value::make_number(x, Dimension::kLength));
  return Value::make_tuple(std::move(items));
}

// Small builders keep the table below readable.
ParamSpec length(const char* n, std::optional<double> def, double lo, double hi, const char* doc,
                 const char* def_text = "") {
  ParamSpec p;
  p.name = n;
  p.type = ParamType::kLength;
  if (def) p.default_value = len(*def);
  p.default_text = def_text;
  p.min = lo;
  p.max = hi;
  p.doc = doc;
  return p;
}
ParamSpec angle(const char* n, double def_deg, double lo_deg, double hi_deg, const char* doc) {
  ParamSpec p;
  p.name = n;
  p.type = ParamType::kAngle;
  p.default_value = ang(def_deg);
  p.min = lo_deg * kRadiansPerDegree;
  p.max = hi_deg * kRadiansPerDegree;
  p.doc = doc;
  return p;
}
ParamSpec number(const char* n, double def, double lo, double hi, const char* doc) {
  ParamSpec p;
  p.name = n;
  p.type = ParamType::kNumber;
  p.default_value = num(def);
  p.min = lo;
  p.max = hi;
  p.doc = doc;
  return p;
}
ParamSpec integer(const char* n, std::optional<double> def, double lo, double hi, const char* doc,
                  const char* def_text = "") {
  ParamSpec p;
  p.name = n;
  p.type = ParamType::kInteger;
  if (def) p.default_value = num(*def);
  p.default_text = def_text;
  p.min = lo;
  p.max = hi;
  p.doc = doc;
  return p;
}
ParamSpec typed(const char* n, ParamType type, std::optional<Value> def, const char* doc,
                const char* def_text = "") {
  ParamSpec p;
  p.name = n;
  p.type = type;
  p.default_value = std::move(def);
  p.default_text = def_text;
  p.doc = doc;
  if (type == ParamType::kSize2 || type == ParamType::kSize3) {
    p.min = 0.001;
    p.max = kLimits.max_size;
  } else if (type == ParamType::kPoint2 || type == ParamType::kPoint3 ||
             type == ParamType::kPolygon || type == ParamType::kPolygons ||
             type == ParamType::kPoints) {
    p.min = -kLimits.max_coordinate;
    p.max = kLimits.max_coordinate;
  } else if (type == ParamType::kScale) {
    p.min = 1e-6;
    p.max = 1e6;
  }
  return p;
}
ParamSpec required(ParamSpec p) {
  p.required = true;
  p.default_value.reset();
  p.default_text = "required";
  return p;
}
ParamSpec reference(const char* n, std::vector<std::string> kinds, std::optional<Value> def,
                    const char* doc, const char* def_text = "") {
  ParamSpec p;
  p.name = n;
  p.type = ParamType::kReference;
  p.reference_kinds = std::move(kinds);
  p.default_value = std::move(def);
  p.default_text = def_text;
  p.doc = doc;
  return p;
}
ParamSpec choice(const char* n, std::vector<std::string> choices, const char* def,
                 const char* doc) {
  ParamSpec p;
  p.name = n;
  p.type = ParamType::kEnum;
  p.choices = std::move(choices);
  p.default_value = name(def);
  p.doc = doc;
  return p;
}

ParamSpec level_param() {
  return reference("level", {"level"}, std::nullopt,
                   "the level the element stands on; its z is the element's floor height",
                   "the first level (an implicit level 'ground' at z=0 if none is declared)");
}
ParamSpec material_param(const char* def) {
  return reference("material", {"material"}, name(def), "material of the element's surfaces");
}
ParamSpec at_param(const char* doc) {
  return required(typed("at", ParamType::kPoint2, {}, doc));
}
ParamSpec yaw_param(const char* doc) {
  return angle("yaw", 0, -360, 360, doc);
}

std::vector<KindSpec> make_kinds() {
  const double big = kLimits.max_size;
  const double far = kLimits.max_coordinate;
  std::vector<KindSpec> kinds;

  kinds.push_back({"level",
                   "structure",
                   "A horizontal plane of the building at height z; a parent node in the glTF.",
                   {
                       length("z", 0.0, -far, far, "height of the level's floor above the origin"),
                       length("height", 3.0, 0.5, 100.0,
                              "storey height: default height of walls, columns and ceilings"),
                       typed("name", ParamType::kString, Value::make_string(""),
                             "a human-readable name (kept in the glTF extras)"),
                   }});
  kinds.push_back(
      {"material",
       "definition",
       "A surface appearance: colour, image texture or built-in synthetic texture.",
       {
           typed("color", ParamType::kColor, Value::make_tuple({num(0.8), num(0.8), num(0.8)}),
                 "base colour; multiplies the texture when there is one"),
           typed("texture", ParamType::kFile, Value::make_string(""),
                 "PNG or JPEG image file, embedded in the glTF"),
           choice("pattern", {"none", "plaster", "brick", "wood", "tiles", "carpet", "concrete"},
                  "none", "built-in synthetic texture generated at compile time"),
           typed("size", ParamType::kSize2, tup({1.0, 1.0}),
                 "size in metres that one copy of the texture covers (it repeats)"),
           number("roughness", 0.8, 0.0, 1.0, "metallic-roughness roughness"),
           number("metallic", 0.0, 0.0, 1.0, "metallic-roughness metalness"),
           number("opacity", 1.0, 0.0, 1.0, "1 is opaque; below 1 the material is blended"),
           integer("seed", 1.0, 0.0, 2147483647.0, "seed of the synthetic texture"),
       }});
  kinds.push_back(
      {"floor",
       "structure",
       "A floor slab: a polygon with holes, its top at the level's z.",
       {
           level_param(),
           required(typed("points", ParamType::kPolygon, {}, "outline, counter-clockwise or not")),
           typed("holes", ParamType::kPolygons, Value::make_list({}),
                 "polygons cut out of the floor (stairwells)"),
           length("thickness", 0.1, 0.0, big, "slab thickness below the top surface; 0 = a plane"),
           length("elevation", 0.0, -big, big, "top surface height above the level"),
           material_param("concrete"),
       }});
  kinds.push_back(
      {"ceiling",
       "structure",
       "A ceiling slab: a polygon with holes at a height above the level.",
       {
           level_param(),
           required(typed("points", ParamType::kPolygon, {}, "outline")),
           typed("holes", ParamType::kPolygons, Value::make_list({}), "polygons cut out"),
           length("height", std::nullopt, 0.01, big, "height of the underside above the level",
                  "the level's height"),
           length("thickness", 0.1, 0.0, big, "slab thickness above the underside; 0 = a plane"),
           material_param("plaster"),
       }});
  kinds.push_back(
      {"wall",
       "structure",
       "A straight wall from one point to another; doors and windows cut openings in it.",
       {
           level_param(),
           required(typed("from", ParamType::kPoint2, {}, "start of the wall's centre line")),
           required(typed("to", ParamType::kPoint2, {}, "end of the wall's centre line")),
           length("height", std::nullopt, 0.01, big, "height above its base", "the level's height"),
           length("thickness", 0.15, 0.01, 10.0, "thickness, centred on the line"),
           length("base", 0.0, -big, big, "height of the wall's bottom above the level"),
           material_param("plaster"),
       }});
  kinds.push_back(
      {"door",
       "opening",
       "A door in a wall: cuts its opening from the floor up; the leaf turns by `open`.",
       {
           required(reference("wall", {"wall"}, std::nullopt, "the wall the door is in")),
           required(length("offset", std::nullopt, -far, far,
                           "distance along the wall from its `from` end to the door's centre")),
           length("width", 0.9, 0.2, 20.0, "clear width of the opening"),
           length("height", 2.1, 0.2, 20.0, "height of the opening"),
           angle("open", 0.0, -180.0, 180.0,
                 "how far the leaf is turned; positive swings to the wall's left side"),
           choice("hinge", {"start", "end"}, "start",
                  "which jamb carries the hinge: the one nearer the wall's from (start) or to"),
           length("leaf_thickness", 0.04, 0.005, 0.5, "thickness of the leaf"),
           material_param("wood"),
       }});
  kinds.push_back(
      {"window",
       "opening",
       "A window in a wall: an opening above a sill, glazed.",
       {
           required(reference("wall", {"wall"}, std::nullopt, "the wall it is in")),
           required(length("offset", std::nullopt, -far, far,
                           "distance along the wall from `from` to the centre")),
           length("width", 1.2, 0.1, 50.0, "width of the opening"),
           length("height", 1.2, 0.1, 50.0, "height of the opening"),
           length("sill", 0.9, 0.0, big, "height of the opening's bottom above the level"),
           length("frame", 0.05, 0.0, 1.0, "width of the frame; 0 = no frame"),
           material_param("glass"),
           reference("frame_material", {"material"}, name("metal"), "material of the frame"),
       }});
  kinds.push_back(
      {"stairs",
       "structure",
       "A flight of stairs from a level to another level, or by rise and count.",
       {
           level_param(),
           reference("to", {"level"}, std::nullopt,
                     "the level the stairs arrive at; steps are made to fit the difference",
                     "none: give rise and count"),
           at_param("the middle of the first step's front edge"),
           yaw_param("direction of travel from `level` towards `to` (0 = +x, 90 = +y)"),
           integer("count", std::nullopt, 1.0, 500.0, "number of risers",
                   "fits risers of about 0.175 m"),
           length("rise", std::nullopt, -1.0, 1.0, "height of each riser; negative goes down",
                  "height difference / count"),
           length("tread", 0.28, 0.05, 5.0, "depth of each step"),
           length("width", 1.0, 0.2, 50.0, "width of the flight"),
           material_param("concrete"),
       }});
  kinds.push_back(
      {"ramp",
       "structure",
       "An inclined plane from a level to another, or by slope.",
       {
           level_param(),
           reference("to", {"level"}, std::nullopt, "the level the ramp arrives at",
                     "none: give rise"),
           at_param("the middle of the ramp's start edge"),
           yaw_param("direction of travel"),
           length("rise", std::nullopt, -big, big, "height difference; negative down", "from `to`"),
           length("length", std::nullopt, 0.05, big, "horizontal length", "rise / tan(slope)"),
           angle("slope", 4.76, 0.1, 60.0,
                 "inclination used when length is not given (4.76 deg = 1:12)"),
           length("width", 1.2, 0.2, 50.0, "width"),
           material_param("concrete"),
       }});
  kinds.push_back(
      {"step",
       "structure",
       "A single small change of level (a threshold, a kerb): one riser with its tread.",
       {
           level_param(),
           reference("to", {"level"}, std::nullopt, "the level on the other side of the step",
                     "none: give rise"),
           at_param("the middle of the step's edge"),
           yaw_param("direction of travel from `level` to the other side"),
           length("rise", std::nullopt, -2.0, 2.0, "height difference; negative goes down",
                  "from `to`"),
           length("width", 1.0, 0.05, 100.0, "length of the edge"),
           length("depth", 0.3, 0.01, 50.0, "depth of the raised part behind the edge"),
           material_param("concrete"),
       }});
  kinds.push_back(
      {"column",
       "object",
       "A column or obstacle standing on the floor: a prism or a cylinder.",
       {
           level_param(),
           at_param("centre of the column's foot"),
           typed("size", ParamType::kSize2, tup({0.3, 0.3}),
                 "cross-section (x, y) of a square column"),
           length("radius", 0.0, 0.0, big, "radius of a round column; 0 = square (size)"),
           length("height", std::nullopt, 0.01, big, "height", "the level's height"),
           yaw_param("rotation about z"),
           material_param("concrete"),
       }});
  kinds.push_back({"box",
                   "object",
                   "A box standing on the floor.",
                   {
                       level_param(),
                       at_param("centre of the box's bottom face"),
                       typed("size", ParamType::kSize3, tup({1.0, 1.0, 1.0}), "(x, y, z) extent"),
                       length("base", 0.0, -big, big, "height of the bottom above the level"),
                       yaw_param("rotation about z"),
                       material_param("default"),
                   }});
  struct Furniture {
    const char* name;
    const char* doc;
    double width, depth, height;
    const char* material;
  };
  const Furniture furniture[] = {
      {"desk", "An office desk: a top on two side panels with a modesty panel.", 1.6, 0.8, 0.75,
       "wood"},
      {"table", "A table: a top on four legs.", 1.2, 0.8, 0.75, "wood"},
      {"chair", "A chair: seat, four legs and a back; height is the top of the back.", 0.45, 0.45,
       0.9, "wood"},
      {"cabinet", "A cabinet: a closed body on a plinth with two doors.", 0.8, 0.45, 1.2, "wood"},
      {"shelf", "An open shelf unit: two sides, a back and boards.", 0.9, 0.35, 1.8, "wood"},
  };
  for (const Furniture& f : furniture) {
    KindSpec k{f.name,
               "furniture",
               f.doc,
               {
                   level_param(),
                   at_param("centre of the piece's footprint"),
                   yaw_param("rotation about z; the front faces -y at yaw 0"),
                   length("width", f.width, 0.05, 20.0, "extent along x"),
                   length("depth", f.depth, 0.05, 20.0, "extent along y"),
                   length("height", f.height, 0.05, 20.0, "overall height"),
                   material_param(f.material),
               }};
    if (std::string(f.name) == "shelf") {
      k.params.push_back(
          integer("boards", 5.0, 1.0, 100.0, "number of boards, bottom and top included"));
    }
    kinds.push_back(std::move(k));
  }
  kinds.push_back(
      {"model",
       "object",
       "An external mesh (OBJ, DAE, FBX, PLY, STL, glTF, ... anything assimp reads) placed with a "
       "pose and a scale.",
       {
           required(typed("file", ParamType::kFile, {}, "the mesh file")),
           level_param(),
           at_param("where the model's origin is placed"),
           length("base", 0.0, -big, big, "height of the model's origin above the level"),
           yaw_param("rotation about z"),
           angle("pitch", 0.0, -180.0, 180.0, "rotation about y, applied before yaw"),
           angle("roll", 0.0, -180.0, 180.0, "rotation about x, applied before pitch"),
           typed("scale", ParamType::kScale, Value::make_tuple({num(1.0), num(1.0), num(1.0)}),
                 "uniform or per-axis scale", "1"),
           choice("up", {"y", "z"}, "y", "the file's up axis (most mesh formats use y)"),
           reference("material", {"material"}, std::nullopt,
                     "a material replacing the file's materials", "the file's own materials"),
       }});
  kinds.push_back(
      {"view",
       "navigation",
       "A named viewpoint: a camera pose and field of view (navigate view).",
       {
           required(typed("at", ParamType::kPoint3, {}, "camera position; z above the level")),
           reference("level", {"level"}, std::nullopt, "level whose z the camera height adds to",
                     "none: z is absolute"),
           typed("look_at", ParamType::kPoint3, std::nullopt, "a point the camera looks at",
                 "none: use yaw and pitch"),
           angle("yaw", 0.0, -360.0, 360.0, "heading when look_at is not given (0 = +x)"),
           angle("pitch", 0.0, -90.0, 90.0, "elevation when look_at is not given; negative down"),
           angle("fov", 60.0, 1.0, 179.0, "vertical field of view"),
       }});
  kinds.push_back(
      {"path",
       "navigation",
       "A camera path: waypoints walked at a speed at eye height, or a trajectory file.",
       {
           reference("level", {"level"}, std::nullopt, "level of 2D waypoints", "the first level"),
           typed("points", ParamType::kPoints, std::nullopt,
                 "waypoints (x, y) at eye height, or (x, y, z) with z above the level",
                 "none: give file"),
           typed("file", ParamType::kFile, std::nullopt,
                 "trajectory file: lines 'timestamp x y z yaw pitch roll' (s, m, deg)",
                 "none: give points"),
           number("speed", 1.0, 0.01, 100.0, "walking speed along the waypoints, m/s"),
           length("eye", 1.6, 0.0, 100.0, "eye height above the level for 2D waypoints"),
           angle("pitch", 0.0, -90.0, 90.0, "camera elevation along the path"),
           number("fps", 30.0, 1.0, 1000.0, "frame rate at which the path is rendered"),
           angle("fov", 60.0, 1.0, 179.0, "vertical field of view"),
       }});
  return kinds;
}

}  // namespace

const std::vector<KindSpec>& element_kinds() {
  static const std::vector<KindSpec> kinds = make_kinds();
  return kinds;
}

const KindSpec* find_kind(std::string_view name) {
  for (const KindSpec& k : element_kinds()) {
    if (k.name == name) return &k;
  }
  return nullptr;
}

const std::vector<std::string>& builtin_material_names() {
  static const std::vector<std::string> names = {"default", "plaster",  "brick", "wood", "tiles",
                                                 "carpet",  "concrete", "glass", "metal"};
  return names;
}

std::string closest_match(std::string_view word, const std::vector<std::string>& candidates) {
  std::string best;
  std::size_t best_distance = word.size() <= 3 ? 1 : (word.size() <= 6 ? 2 : 3);
  for (const std::string& c : candidates) {
    // Levenshtein distance, two rows.
    std::vector<std::size_t> prev(c.size() + 1), cur(c.size() + 1);
    for (std::size_t j = 0; j <= c.size(); ++j) prev[j] = j;
    for (std::size_t i = 1; i <= word.size(); ++i) {
      cur[0] = i;
      for (std::size_t j = 1; j <= c.size(); ++j) {
        const std::size_t cost = word[i - 1] == c[j - 1] ? 0 : 1;
        cur[j] = std::min({prev[j] + 1, cur[j - 1] + 1, prev[j - 1] + cost});
      }
      std::swap(prev, cur);
    }
    if (prev[c.size()] <= best_distance && (best.empty() || prev[c.size()] < best_distance)) {
      best = c;
      best_distance = prev[c.size()];
    }
  }
  return best;
}

}  // namespace storey::script
