// Typed reads of checked element parameters (the schema guarantees each one's type).
#pragma once

#include <Eigen/Core>
#include <algorithm>
#include <filesystem>
#include <string>
#include <utility>
#include <vector>

#include "storey/script/scene.hpp"

namespace storey::script::detail {

inline bool has(const Element& e, std::string_view name) {
  return e.value(name) != nullptr;
}
inline double number(const Element& e, std::string_view name) {
  return e.value(name)->number;
}
inline const std::string& text(const Element& e, std::string_view name) {
  return e.value(name)->text;
}
inline Eigen::Vector2d point2(const Value& v) {
  return {v.items[0].number, v.items[1].number};
}
inline Eigen::Vector3d point3(const Value& v) {
  return {v.items[0].number, v.items[1].number, v.items.size() > 2 ? v.items[2].number : 0.0};
}
inline Eigen::Vector2d point2(const Element& e, std::string_view name) {
  return point2(*e.value(name));
}
inline Eigen::Vector3d point3(const Element& e, std::string_view name) {
  return point3(*e.value(name));
}
// The z of the level with this id; 0 for the implicit level (or an id that is not a level,
// which validation reports).
inline double level_z(const Scene& scene, std::string_view id) {
  const Element* level = scene.find(id);
  return level != nullptr && level->kind() == "level" ? number(*level, "z") : 0.0;
}

// The storey height of the level an element stands on: the default of walls, columns and
// ceilings. The implicit level has the schema's default height.
inline const Value& level_height(const Scene& scene, const Element& e) {
  const Element* level = level_element(scene, e);
  return level != nullptr ? *level->value("height")
                          : *find_kind("level")->find("height")->default_value;
}

// The heights (above the level) between which a door or window opens its wall: a door from
// the floor (or the wall's base, if that is higher) up to its height, a window from its sill.
inline std::pair<double, double> opening_heights(const Element& opening, const Element& wall) {
  const double v0 =
      opening.kind() == "door" ? std::max(0.0, number(wall, "base")) : number(opening, "sill");
  const double v1 =
      opening.kind() == "door" ? number(opening, "height") : v0 + number(opening, "height");
  return {v0, v1};
}

// A file parameter as a path to open: relative names are relative to the script that gave them.
inline std::string resolve_file(const Element& e, std::string_view name) {
  std::filesystem::path p(e.value(name)->text);
  if (p.is_relative()) p = std::filesystem::path(e.location_of(name).path).parent_path() / p;
  return p.lexically_normal().string();
}

inline std::vector<Eigen::Vector2d> polygon(const Value& v) {
  std::vector<Eigen::Vector2d> out;
  out.reserve(v.items.size());
  for (const Value& p : v.items) out.push_back(point2(p));
  return out;
}

}  // namespace storey::script::detail
