// Generated scene scripts shared by the benchmarks.
#pragma once

#include <fmt/format.h>

#include <string>

namespace storey::bench {

// A building-like script: four levels, rooms of walls on a grid, boxes of varied sizes, and
// desks, chairs and tables (identical pieces share their mesh).
inline std::string generated_building(int elements) {
  std::string s =
      "add level L0 z=0 height=3\nadd level L1 z=3 height=3\nadd level L2 z=6 height=3\nadd level "
      "L3 z=9 height=3\n";
  s.reserve(static_cast<std::size_t>(elements) * 80);
  for (int i = 0; i < elements; ++i) {
    const double x = (i % 300) * 2.0, y = (i / 300 % 400) * 2.0;
    const int level = i / 120000;
    switch (i % 5) {
      case 0:
        s += fmt::format("add wall w{} level=L{} from=({}, {}) to=({}, {}) thickness=0.15\n", i,
                         level, x, y, x + 1.8, y);
        break;
      case 1:
        s += fmt::format("add box b{} level=L{} at=({}, {}) size=({}, 0.5, 0.8)\n", i, level,
                         x + 0.5, y + 0.5, 0.4 + 0.1 * (i % 7));
        break;
      case 2:
        s += fmt::format("add desk d{} level=L{} at=({}, {}) yaw=90\n", i, level, x + 1, y + 1);
        break;
      case 3:
        s += fmt::format("add chair c{} level=L{} at=({}, {}) yaw=180\n", i, level, x + 1.2,
                         y + 1.4);
        break;
      default:
        s += fmt::format("add table t{} level=L{} at=({}, {})\n", i, level, x + 0.8, y + 0.6);
        break;
    }
  }
  return s;
}

}  // namespace storey::bench
