// Construction and printing of scene-language values.
#include "storey/script/value.hpp"

#include <fmt/format.h>

#include <cmath>
#include <numbers>

namespace storey::script {

Value Value::make_number(double number, Dimension dimension) {
  Value v;
  v.type = Type::kNumber;
  v.number = number;
  v.dimension = dimension;
  return v;
}
Value Value::make_string(std::string text) {
  Value v;
  v.type = Type::kString;
  v.text = std::move(text);
  return v;
}
Value Value::make_name(std::string text) {
  Value v;
  v.type = Type::kName;
  v.text = std::move(text);
  return v;
}
Value Value::make_bool(bool value) {
  Value v;
  v.type = Type::kBool;
  v.boolean = value;
  return v;
}
Value Value::make_tuple(std::vector<Value> items) {
  Value v;
  v.type = Type::kTuple;
  v.items = std::move(items);
  return v;
}
Value Value::make_list(std::vector<Value> items) {
  Value v;
  v.type = Type::kList;
  v.items = std::move(items);
  return v;
}

namespace {
std::string number_to_source(double number, Dimension dimension) {
  if (dimension == Dimension::kAngle) {
    // Degrees rounded to a nano-degree: 60deg stored in radians prints as 60deg again.
    const double deg = std::round(number * 180.0 / std::numbers::pi * 1e9) / 1e9;
    return fmt::format("{}deg", deg);
  }
  if (dimension == Dimension::kLength) return fmt::format("{}m", number);
  return fmt::format("{}", number);
}

std::string join(const std::vector<Value>& items) {
  std::string out;
  for (std::size_t i = 0; i < items.size(); ++i) {
    if (i > 0) out += ", ";
    out += items[i].to_source();
  }
  return out;
}
}  // namespace

std::string Value::to_source() const {
  switch (type) {
    case Type::kNumber:
      return number_to_source(number, dimension);
    case Type::kString: {
      std::string out = "\"";
      for (char c : text) {
        if (c == '"' || c == '\\') out += '\\';
        out += c;
      }
      return out + "\"";
    }
    case Type::kName:
      return text;
    case Type::kBool:
      return boolean ? "true" : "false";
    case Type::kTuple:
      return "(" + join(items) + ")";
    case Type::kList:
      return "[" + join(items) + "]";
  }
  return "";
}

bool Value::operator==(const Value& other) const {
  return type == other.type && number == other.number && dimension == other.dimension &&
         text == other.text && boolean == other.boolean && items == other.items;
}

const char* type_name(const Value& value) {
  switch (value.type) {
    case Value::Type::kNumber:
      if (value.dimension == Dimension::kLength) return "length";
      if (value.dimension == Dimension::kAngle) return "angle";
      return "number";
    case Value::Type::kString:
      return "string";
    case Value::Type::kName:
      return "name";
    case Value::Type::kBool:
      return "boolean";
    case Value::Type::kTuple:
      return "tuple";
    case Value::Type::kList:
      return "list";
  }
  return "value";
}

}  // namespace storey::script
