// The label colour of each element kind: the colours of label images and their labels.json.
#include <cstdint>
#include <string_view>

#include "storey/renderer/renderer.hpp"

namespace storey::renderer {
namespace {

std::uint32_t fnv1a(std::string_view s) {
  std::uint32_t h = 2166136261u;
  for (char c : s) {
    h ^= static_cast<std::uint8_t>(c);
    h *= 16777619u;
  }
  return h;
}

}  // namespace

Eigen::Matrix<std::uint8_t, 3, 1> label_color(std::string_view kind) {
  struct Entry {
    std::string_view kind;
    std::uint8_t r, g, b;
  };
  static constexpr Entry kTable[] = {
      {"other", 128, 128, 128},    {"level", 64, 64, 64},    {"floor", 140, 100, 60},
      {"ceiling", 220, 220, 160},  {"wall", 230, 25, 75},    {"door", 60, 180, 75},
      {"window", 0, 130, 200},     {"stairs", 245, 130, 48}, {"ramp", 145, 30, 180},
      {"step", 70, 240, 240},      {"column", 240, 50, 230}, {"box", 210, 245, 60},
      {"desk", 250, 190, 212},     {"table", 0, 128, 128},   {"chair", 220, 190, 255},
      {"cabinet", 170, 110, 40},   {"shelf", 255, 250, 200}, {"model", 128, 0, 0},
      {"obstacle", 170, 255, 195}, {"view", 128, 128, 0},    {"path", 255, 215, 180}};
  for (const Entry& e : kTable)
    if (e.kind == kind) return {e.r, e.g, e.b};
  const std::uint32_t h = fnv1a(kind);
  // Bright enough never to be black: each channel in 48..255.
  return {static_cast<std::uint8_t>(48 + (h & 0xff) % 208),
          static_cast<std::uint8_t>(48 + (h >> 8 & 0xff) % 208),
          static_cast<std::uint8_t>(48 + (h >> 16 & 0xff) % 208)};
}

}  // namespace storey::renderer
