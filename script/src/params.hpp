// Typed reads of checked element parameters (the schema guarantees each one's type).
#pragma once

#include <Eigen/Core>
#include <filesystem>
#include <string>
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
