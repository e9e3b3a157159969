// The schema's defaults: the element builders read a parameter that a script leaves out from
// its default as they read a written one after conversion, so every default must already have
// the converted shape (a scale default of 1 read as (sx, sy, sz) was a crash).
#include <gtest/gtest.h>

#include <string>

#include "storey/script/schema.hpp"
#include "storey/script/value.hpp"

namespace storey::script {
namespace {

bool numbers(const Value& v, std::size_t lo, std::size_t hi) {
  if (!v.is_tuple() || v.items.size() < lo || v.items.size() > hi) return false;
  for (const Value& item : v.items) {
    if (!item.is_number()) return false;
  }
  return true;
}

// Whether `v` has the shape that converting a written value of `type` gives.
bool has_converted_shape(ParamType type, const Value& v) {
  switch (type) {
    case ParamType::kLength:
    case ParamType::kAngle:
    case ParamType::kNumber:
    case ParamType::kInteger:
      return v.is_number();
    case ParamType::kBool:
      return v.type == Value::Type::kBool;
    case ParamType::kString:
    case ParamType::kFile:
      return v.type == Value::Type::kString;
    case ParamType::kEnum:
    case ParamType::kReference:
      return v.type == Value::Type::kName;
    case ParamType::kPoint2:
    case ParamType::kSize2:
      return numbers(v, 2, 2);
    case ParamType::kPoint3:
    case ParamType::kSize3:
    case ParamType::kScale:
      return numbers(v, 3, 3);
    case ParamType::kColor:
      return numbers(v, 3, 4);
    case ParamType::kPolygon:
    case ParamType::kPolygons:
    case ParamType::kPoints:
      return v.type == Value::Type::kList;
  }
  return false;
}

TEST(Schema, EveryDefaultHasTheShapeOfAConvertedValue) {
  int checked = 0;
  for (const KindSpec& kind : element_kinds()) {
    for (const ParamSpec& p : kind.params) {
      if (!p.default_value) continue;
      ++checked;
      EXPECT_TRUE(has_converted_shape(p.type, *p.default_value))
          << kind.name << "." << p.name << " (" << param_type_name(p.type) << ") defaults to "
          << p.default_value->to_source();
    }
  }
  EXPECT_GT(checked, 50);
}

}  // namespace
}  // namespace storey::script
