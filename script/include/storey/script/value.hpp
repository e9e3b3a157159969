// Values of the scene language: what an expression evaluates to, and what an element keeps as a
// parameter. Lengths are metres and angles radians inside the code (degrees in scripts).
#pragma once

#include <array>
#include <string>
#include <vector>

namespace storey::script {

// The physical dimension a number carries. A plain number (kNone) takes the unit of the
// parameter it is given to: metres for a length, degrees for an angle.
enum class Dimension { kNone, kLength, kAngle };

struct Value {
  enum class Type { kNumber, kString, kName, kBool, kTuple, kList };

  Type type = Type::kNumber;
  double number = 0.0;  // kNumber; metres or radians when dimension says so
  Dimension dimension = Dimension::kNone;
  std::string text;          // kString, kName
  bool boolean = false;      // kBool
  std::vector<Value> items;  // kTuple (numbers), kList (any values)

  static Value make_number(double number, Dimension dimension = Dimension::kNone);
  static Value make_string(std::string text);
  static Value make_name(std::string text);
  static Value make_bool(bool value);
  static Value make_tuple(std::vector<Value> items);
  static Value make_list(std::vector<Value> items);

  bool is_number() const { return type == Type::kNumber; }
  bool is_tuple() const { return type == Type::kTuple; }
  // The language's spelling of the value, as `storey fmt` and error messages print it.
  std::string to_source() const;
  bool operator==(const Value& other) const;
};

// "number", "length", "list", ... for messages.
const char* type_name(const Value& value);

}  // namespace storey::script
