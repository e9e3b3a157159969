// A value converted to its parameter's type: units, ranges, shapes of points and polygons,
// choices, colours; each error names the parameter and what it expects.
#include <fmt/format.h>

#include <cmath>

#include "interpreter_internal.hpp"
#include "storey/core/angles.hpp"

namespace storey::script::detail {
namespace {

int hex_digit(char c) {
  if (c >= '0' && c <= '9') return c - '0';
  if (c >= 'a' && c <= 'f') return c - 'a' + 10;
  if (c >= 'A' && c <= 'F') return c - 'A' + 10;
  return -1;
}

}  // namespace

Value Interpreter::convert(const Value& v, const ParamSpec& spec, Position at) {
  switch (spec.type) {
    case ParamType::kLength:
      return to_length(v, spec, at, spec.min, spec.max, "a length");
    case ParamType::kAngle:
      return to_angle(v, spec, at);
    case ParamType::kNumber:
    case ParamType::kInteger:
      return to_number(v, spec, at);
    case ParamType::kBool:
      if (v.type != Value::Type::kBool) {
        fail(at, fmt::format("'{}' expects true or false, found {}", spec.name, v.to_source()));
      }
      return v;
    case ParamType::kString:
      if (v.type != Value::Type::kString) {
        fail(at, fmt::format("'{}' expects a string in double quotes, found {}", spec.name,
                             type_name(v)));
      }
      return v;
    case ParamType::kFile: {
      if (v.type != Value::Type::kString) {
        fail(at, fmt::format("'{}' expects a file name in double quotes, found {}", spec.name,
                             type_name(v)));
      }
      // Kept as written (the glTF must not depend on the directory storey ran in); it is
      // resolved against the script that gave it when it is read (see resolve_file).
      return v;
    }
    case ParamType::kEnum:
      return to_enum(v, spec, at);
    case ParamType::kReference:
      if (v.type != Value::Type::kName && v.type != Value::Type::kString) {
        fail(at, fmt::format("'{}' expects the id of a {}, found {} {}", spec.name,
                             fmt::join(spec.reference_kinds, " or "), type_name(v), v.to_source()));
      }
      return Value::make_name(v.text);
    case ParamType::kPoint2:
      return to_point(v, spec, at, 2, 2, spec.min, spec.max);
    case ParamType::kPoint3:
      return to_point(v, spec, at, 3, 3, spec.min, spec.max);
    case ParamType::kSize2:
      return to_point(v, spec, at, 2, 2, spec.min, spec.max);
    case ParamType::kSize3:
      return to_point(v, spec, at, 3, 3, spec.min, spec.max);
    case ParamType::kScale:
      return to_scale(v, spec, at);
    case ParamType::kPolygon:
      return to_polygon(v, spec, at);
    case ParamType::kPolygons:
      return to_polygons(v, spec, at);
    case ParamType::kPoints:
      return to_point_list(v, spec, at);
    case ParamType::kColor:
      return to_color(v, spec, at);
  }
  fail(at, "unsupported parameter type");
}

Value Interpreter::to_length(const Value& v, const ParamSpec& spec, Position at, double lo,
                             double hi, const char* what) {
  if (!v.is_number()) {
    fail(at, fmt::format("'{}' expects {}, found {} {}{}", spec.name, what, type_name(v),
                         v.to_source(), v.type == Value::Type::kName ? name_hint(v.text) : ""));
  }
  if (v.dimension == Dimension::kAngle) {
    fail(at, fmt::format("'{}' is a length; {} is an angle (use m, cm or mm)", spec.name,
                         v.to_source()));
  }
  if (v.number < lo || v.number > hi) {
    fail(at, fmt::format("'{}' = {} m is out of range [{}, {}] m", spec.name,
                         format_number(v.number), format_number(lo), format_number(hi)));
  }
  return Value::make_number(v.number, Dimension::kLength);
}

Value Interpreter::to_point(const Value& v, const ParamSpec& spec, Position at, std::size_t n_min,
                            std::size_t n_max, double lo, double hi) {
  if (!v.is_tuple() || v.items.size() < n_min || v.items.size() > n_max) {
    const std::string shape = n_min == n_max
                                  ? fmt::format("a tuple of {} lengths", n_min)
                                  : fmt::format("a tuple of {} or {} lengths", n_min, n_max);
    fail(at, fmt::format("'{}' expects {}, found {} {}{}", spec.name, shape, type_name(v),
                         v.to_source(), v.type == Value::Type::kName ? name_hint(v.text) : ""));
  }
  std::vector<Value> items;
  for (const Value& item : v.items) items.push_back(to_length(item, spec, at, lo, hi, "lengths"));
  return Value::make_tuple(std::move(items));
}

Value Interpreter::to_polygon(const Value& v, const ParamSpec& spec, Position at) {
  if (v.type != Value::Type::kList) {
    fail(at, fmt::format("'{}' expects a list of points [(x, y), ...], found {}", spec.name,
                         type_name(v)));
  }
  if (v.items.size() < 3)
    fail(at, fmt::format("'{}' needs at least 3 points, has {}", spec.name, v.items.size()));
  if (v.items.size() > options_.limits.max_polygon_points) {
    fail(at, fmt::format("'{}' has {} points; at most {} are allowed", spec.name, v.items.size(),
                         options_.limits.max_polygon_points));
  }
  std::vector<Value> items;
  for (const Value& p : v.items) items.push_back(to_point(p, spec, at, 2, 2, spec.min, spec.max));
  return Value::make_list(std::move(items));
}

Value Interpreter::to_angle(const Value& v, const ParamSpec& spec, Position at) {
  if (!v.is_number()) {
    fail(at, fmt::format("'{}' expects an angle, found {} {}{}", spec.name, type_name(v),
                         v.to_source(), v.type == Value::Type::kName ? name_hint(v.text) : ""));
  }
  if (v.dimension == Dimension::kLength) {
    fail(at, fmt::format("'{}' is an angle; {} is a length (use deg or rad)", spec.name,
                         v.to_source()));
  }
  const double r = v.dimension == Dimension::kAngle ? v.number : v.number * kRadiansPerDegree;
  if (r < spec.min - 1e-12 || r > spec.max + 1e-12) {
    fail(at, fmt::format("'{}' = {} deg is out of range [{}, {}] deg", spec.name,
                         format_number(r / kRadiansPerDegree),
                         format_number(spec.min / kRadiansPerDegree),
                         format_number(spec.max / kRadiansPerDegree)));
  }
  return Value::make_number(r, Dimension::kAngle);
}

Value Interpreter::to_number(const Value& v, const ParamSpec& spec, Position at) {
  if (!v.is_number()) {
    fail(at, fmt::format("'{}' expects a number, found {} {}{}", spec.name, type_name(v),
                         v.to_source(), v.type == Value::Type::kName ? name_hint(v.text) : ""));
  }
  if (v.dimension != Dimension::kNone) {
    fail(at, fmt::format("'{}' is a plain number; {} carries a unit", spec.name, v.to_source()));
  }
  if (spec.type == ParamType::kInteger && v.number != std::floor(v.number)) {
    fail(at, fmt::format("'{}' must be a whole number, not {}", spec.name, v.number));
  }
  if (v.number < spec.min || v.number > spec.max) {
    fail(at, fmt::format("'{}' = {} is out of range [{}, {}]", spec.name, format_number(v.number),
                         format_number(spec.min), format_number(spec.max)));
  }
  return Value::make_number(v.number);
}

Value Interpreter::to_enum(const Value& v, const ParamSpec& spec, Position at) {
  if (v.type != Value::Type::kName && v.type != Value::Type::kString) {
    fail(at, fmt::format("'{}' expects one of {}, found {}", spec.name,
                         fmt::join(spec.choices, ", "), v.to_source()));
  }
  for (const std::string& c : spec.choices) {
    if (c == v.text) return Value::make_name(v.text);
  }
  const std::string m = closest_match(v.text, spec.choices);
  fail(at, fmt::format("'{}' cannot be '{}': expected one of {}{}", spec.name, v.text,
                       fmt::join(spec.choices, ", "),
                       m.empty() ? "" : fmt::format(" (did you mean '{}'?)", m)));
}

Value Interpreter::to_scale(const Value& v, const ParamSpec& spec, Position at) {
  if (v.is_number()) {
    if (v.dimension != Dimension::kNone) fail(at, fmt::format("'{}' is a plain factor", spec.name));
    if (v.number < spec.min || v.number > spec.max) {
      fail(at, fmt::format("'{}' = {} is out of range [{}, {}]", spec.name, v.number, spec.min,
                           spec.max));
    }
    return Value::make_tuple(
        {Value::make_number(v.number), Value::make_number(v.number), Value::make_number(v.number)});
  }
  if (!v.is_tuple() || v.items.size() != 3) {
    fail(at, fmt::format("'{}' expects a number or (sx, sy, sz)", spec.name));
  }
  for (const Value& item : v.items) {
    if (item.dimension != Dimension::kNone || item.number < spec.min || item.number > spec.max) {
      fail(at, fmt::format("'{}' factors must be plain numbers in [{}, {}]", spec.name, spec.min,
                           spec.max));
    }
  }
  return v;
}

Value Interpreter::to_polygons(const Value& v, const ParamSpec& spec, Position at) {
  if (v.type != Value::Type::kList) {
    fail(at, fmt::format("'{}' expects a list of polygons [[(x, y), ...], ...]", spec.name));
  }
  std::vector<Value> items;
  for (const Value& poly : v.items) items.push_back(to_polygon(poly, spec, at));
  return Value::make_list(std::move(items));
}

Value Interpreter::to_point_list(const Value& v, const ParamSpec& spec, Position at) {
  if (v.type != Value::Type::kList) {
    fail(at, fmt::format("'{}' expects a list of points [(x, y), ...]", spec.name));
  }
  if (v.items.size() > options_.limits.max_path_points) {
    fail(at,
         fmt::format("'{}' has more than {} points", spec.name, options_.limits.max_path_points));
  }
  std::vector<Value> items;
  for (const Value& p : v.items) items.push_back(to_point(p, spec, at, 2, 3, spec.min, spec.max));
  return Value::make_list(std::move(items));
}

Value Interpreter::to_color(const Value& v, const ParamSpec& spec, Position at) {
  if (v.type == Value::Type::kString) {
    const std::string& s = v.text;
    if ((s.size() == 7 || s.size() == 9) && s[0] == '#') {
      std::vector<Value> items;
      bool ok = true;
      for (std::size_t i = 1; i < s.size(); i += 2) {
        const int hi = hex_digit(s[i]);
        const int lo = hex_digit(s[i + 1]);
        ok = ok && hi >= 0 && lo >= 0;
        items.push_back(Value::make_number((hi * 16 + lo) / 255.0));
      }
      if (ok) return Value::make_tuple(std::move(items));
    }
    fail(at, fmt::format("'{}' expects a colour \"#rrggbb\", found \"{}\"", spec.name, s));
  }
  if (v.is_tuple() && (v.items.size() == 3 || v.items.size() == 4)) {
    for (const Value& c : v.items) {
      if (c.dimension != Dimension::kNone || c.number < 0.0 || c.number > 1.0) {
        fail(at, fmt::format("'{}' components are plain numbers from 0 to 1 (or use rgb(r, g, b) "
                             "with 0..255)",
                             spec.name));
      }
    }
    return v;
  }
  fail(at, fmt::format("'{}' expects a colour \"#rrggbb\" or (r, g, b), found {}", spec.name,
                       v.to_source()));
}

}  // namespace storey::script::detail
