// Expressions of the scene language evaluated to values: names, tuples and lists, arithmetic
// with units, the built-in functions, and the ids that templates make.
#include <fmt/format.h>

#include <cmath>

#include "interpreter_internal.hpp"
#include "storey/core/angles.hpp"

namespace storey::script::detail {
namespace {

// "a length", "an angle", "a plain number".
std::string with_article(Dimension d);

const char* dimension_name(Dimension d) {
  switch (d) {
    case Dimension::kLength:
      return "length";
    case Dimension::kAngle:
      return "angle";
    case Dimension::kNone:
      return "plain number";
  }
  return "number";
}

std::string with_article(Dimension d) {
  return (d == Dimension::kAngle ? "an " : "a ") + std::string(dimension_name(d));
}

}  // namespace

const Value* Interpreter::lookup(const std::string& name) const {
  for (auto it = scopes_.rbegin(); it != scopes_.rend(); ++it) {
    auto found = it->find(name);
    if (found != it->end()) return &found->second;
  }
  return nullptr;
}

Value Interpreter::eval(const Expr& e) {
  switch (e.kind) {
    case Expr::Kind::kNumber:
      return Value::make_number(e.number, e.dimension);
    case Expr::Kind::kString:
      return Value::make_string(e.string_value);
    case Expr::Kind::kName: {
      if (const Value* v = lookup(e.text)) return *v;
      if (poisoned_constants_.contains(e.text)) throw EvalError{};  // its let already failed
      if (e.text == "true") return Value::make_bool(true);
      if (e.text == "false") return Value::make_bool(false);
      return Value::make_name(e.text);
    }
    case Expr::Kind::kParen:
      return eval(*e.children[0]);
    case Expr::Kind::kTuple: {
      std::vector<Value> items;
      for (const ExprPtr& c : e.children) {
        Value v = eval(*c);
        if (!v.is_number()) {
          fail(c->at, fmt::format("a tuple holds numbers; this is a {}{}", type_name(v),
                                  v.type == Value::Type::kName ? name_hint(v.text) : ""));
        }
        items.push_back(std::move(v));
      }
      return Value::make_tuple(std::move(items));
    }
    case Expr::Kind::kList: {
      std::vector<Value> items;
      for (const ExprPtr& c : e.children) items.push_back(eval(*c));
      return Value::make_list(std::move(items));
    }
    case Expr::Kind::kUnary: {
      Value v = eval(*e.children[0]);
      if (e.text == "+") return numeric_or_fail(v, e.children[0]->at);
      return negate(v, e.children[0]->at);
    }
    case Expr::Kind::kBinary:
      return binary(e);
    case Expr::Kind::kCall:
      return call(e);
  }
  fail(e.at, "cannot evaluate this expression");
}

std::string Interpreter::name_hint(const std::string& name) const {
  return fmt::format(" ('{}' is not a defined constant)", name);
}

Value Interpreter::numeric_or_fail(const Value& v, Position at) {
  if (v.is_number() || v.is_tuple()) return v;
  fail(at, fmt::format("expected a number, found {} {}{}", type_name(v), v.to_source(),
                       v.type == Value::Type::kName ? name_hint(v.text) : ""));
}

Value Interpreter::negate(const Value& v, Position at) {
  Value out = numeric_or_fail(v, at);
  if (out.is_number()) {
    out.number = -out.number;
  } else {
    for (Value& item : out.items) item.number = -item.number;
  }
  return out;
}

Value Interpreter::combine(char op, const Value& a_in, const Value& b_in, Position at) {
  // Added to an angle, a plain number is in degrees like everywhere else: 90deg + 10 is 100deg.
  Value a = a_in, b = b_in;
  if (op == '+' || op == '-' || op == '%') {
    if (a.dimension == Dimension::kAngle && b.dimension == Dimension::kNone)
      b.number *= kRadiansPerDegree;
    if (b.dimension == Dimension::kAngle && a.dimension == Dimension::kNone)
      a.number *= kRadiansPerDegree;
  }
  Dimension d = Dimension::kNone;
  switch (op) {
    case '+':
    case '-':
    case '%':
      if (a.dimension != Dimension::kNone && b.dimension != Dimension::kNone &&
          a.dimension != b.dimension) {
        fail(at, fmt::format("cannot combine {} and {} with '{}'", with_article(a.dimension),
                             with_article(b.dimension), op));
      }
      d = a.dimension != Dimension::kNone ? a.dimension : b.dimension;
      break;
    case '*':
      if (a.dimension != Dimension::kNone && b.dimension != Dimension::kNone) {
        fail(at, fmt::format("cannot multiply {} by {} (only one factor may carry a unit)",
                             with_article(a.dimension), with_article(b.dimension)));
      }
      d = a.dimension != Dimension::kNone ? a.dimension : b.dimension;
      break;
    case '/':
      if (b.dimension != Dimension::kNone && a.dimension != b.dimension) {
        fail(at, fmt::format("cannot divide {} by {}", with_article(a.dimension),
                             with_article(b.dimension)));
      }
      d = b.dimension != Dimension::kNone ? Dimension::kNone : a.dimension;
      break;
  }
  double r = 0.0;
  switch (op) {
    case '+':
      r = a.number + b.number;
      break;
    case '-':
      r = a.number - b.number;
      break;
    case '*':
      r = a.number * b.number;
      break;
    case '/':
      if (b.number == 0.0) fail(at, "division by zero");
      r = a.number / b.number;
      break;
    case '%':
      if (b.number == 0.0) fail(at, "modulo by zero");
      r = std::fmod(a.number, b.number);
      if (r < 0) r += std::fabs(b.number);
      break;
  }
  if (!std::isfinite(r)) fail(at, "the result is not a finite number");
  return Value::make_number(r, d);
}

Value Interpreter::binary(const Expr& e) {
  const Value a = numeric_or_fail(eval(*e.children[0]), e.children[0]->at);
  const Value b = numeric_or_fail(eval(*e.children[1]), e.children[1]->at);
  const char op = e.text[0];
  if (a.is_number() && b.is_number()) return combine(op, a, b, e.at);
  if (a.is_tuple() && b.is_tuple()) {
    if (op != '+' && op != '-') {
      fail(e.at, fmt::format("'{}' between two tuples is not defined (use + or -)", op));
    }
    if (a.items.size() != b.items.size()) {
      fail(e.at, fmt::format("cannot {} tuples of {} and {} numbers",
                             op == '+' ? "add" : "subtract", a.items.size(), b.items.size()));
    }
    std::vector<Value> items;
    for (std::size_t i = 0; i < a.items.size(); ++i) {
      items.push_back(combine(op, a.items[i], b.items[i], e.at));
    }
    return Value::make_tuple(std::move(items));
  }
  // A tuple and a number: scaling only.
  const bool tuple_first = a.is_tuple();
  const Value& t = tuple_first ? a : b;
  const Value& s = tuple_first ? b : a;
  if (op != '*' && !(op == '/' && tuple_first)) {
    fail(e.at, fmt::format("'{}' between a tuple and a number is not defined (tuples scale with "
                           "* and /)",
                           op));
  }
  std::vector<Value> items;
  for (const Value& item : t.items) {
    items.push_back(tuple_first ? combine(op, item, s, e.at) : combine(op, s, item, e.at));
  }
  return Value::make_tuple(std::move(items));
}

double Interpreter::plain_or_angle(const Value& v, Position at) {
  if (!v.is_number()) fail(at, fmt::format("expected an angle, found {}", type_name(v)));
  if (v.dimension == Dimension::kLength) fail(at, "expected an angle, found a length");
  return v.dimension == Dimension::kAngle ? v.number : v.number * kRadiansPerDegree;
}

Value Interpreter::call(const Expr& e) {
  const int arity = function_arity(e.text);
  if (arity == -2 || (arity >= 0 && static_cast<int>(e.children.size()) != arity) ||
      e.children.empty()) {
    throw EvalError{};  // the checker reported it
  }
  std::vector<Value> args;
  for (const ExprPtr& c : e.children) args.push_back(eval(*c));
  const std::string& f = e.text;
  auto number_arg = [&](std::size_t i) -> const Value& {
    if (!args[i].is_number()) {
      fail(e.children[i]->at,
           fmt::format("'{}' takes numbers; this is a {}{}", f, type_name(args[i]),
                       args[i].type == Value::Type::kName ? name_hint(args[i].text) : ""));
    }
    return args[i];
  };
  auto finite = [&](double r, Dimension d) {
    if (!std::isfinite(r)) fail(e.at, fmt::format("'{}' gives no finite number here", f));
    return Value::make_number(r, d);
  };
  if (f == "sin")
    return finite(std::sin(plain_or_angle(args[0], e.children[0]->at)), Dimension::kNone);
  if (f == "cos")
    return finite(std::cos(plain_or_angle(args[0], e.children[0]->at)), Dimension::kNone);
  if (f == "tan")
    return finite(std::tan(plain_or_angle(args[0], e.children[0]->at)), Dimension::kNone);
  if (f == "asin" || f == "acos" || f == "atan") {
    const Value& x = number_arg(0);
    if (x.dimension != Dimension::kNone)
      fail(e.children[0]->at, fmt::format("'{}' takes a plain number", f));
    const double r = f == "asin"   ? std::asin(x.number)
                     : f == "acos" ? std::acos(x.number)
                                   : std::atan(x.number);
    return finite(r, Dimension::kAngle);
  }
  if (f == "atan2") {
    const Value& y = number_arg(0);
    const Value& x = number_arg(1);
    return finite(std::atan2(y.number, x.number), Dimension::kAngle);
  }
  if (f == "hypot") {
    const Value& x = number_arg(0);
    const Value& y = number_arg(1);
    return finite(std::hypot(x.number, y.number),
                  x.dimension != Dimension::kNone ? x.dimension : y.dimension);
  }
  if (f == "sqrt") {
    const Value& x = number_arg(0);
    if (x.dimension != Dimension::kNone) fail(e.children[0]->at, "'sqrt' takes a plain number");
    if (x.number < 0) fail(e.children[0]->at, "'sqrt' of a negative number");
    return Value::make_number(std::sqrt(x.number));
  }
  if (f == "abs" || f == "floor" || f == "ceil" || f == "round") {
    const Value& x = number_arg(0);
    const double r = f == "abs"     ? std::fabs(x.number)
                     : f == "floor" ? std::floor(x.number)
                     : f == "ceil"  ? std::ceil(x.number)
                                    : std::round(x.number);
    return Value::make_number(r, x.dimension);
  }
  if (f == "min" || f == "max") {
    Value best = number_arg(0);
    for (std::size_t i = 1; i < args.size(); ++i) {
      const Value& x = number_arg(i);
      if (x.dimension != best.dimension && x.dimension != Dimension::kNone &&
          best.dimension != Dimension::kNone) {
        fail(e.children[i]->at,
             fmt::format("'{}' of a {} and a {}", f, dimension_name(best.dimension),
                         dimension_name(x.dimension)));
      }
      // Beside an angle a plain number is in degrees.
      Value y = x;
      if (best.dimension == Dimension::kAngle && y.dimension == Dimension::kNone)
        y.number *= kRadiansPerDegree;
      if (y.dimension == Dimension::kAngle && best.dimension == Dimension::kNone)
        best.number *= kRadiansPerDegree;
      const bool better = f == "min" ? y.number < best.number : y.number > best.number;
      const Dimension d = best.dimension != Dimension::kNone ? best.dimension : y.dimension;
      if (better) best = y;
      best.dimension = d;
    }
    return best;
  }
  if (f == "len") {
    if (args[0].type != Value::Type::kList && args[0].type != Value::Type::kTuple) {
      fail(e.children[0]->at, "'len' takes a list or a tuple");
    }
    return Value::make_number(static_cast<double>(args[0].items.size()));
  }
  if (f == "rgb") {
    std::vector<Value> items;
    for (std::size_t i = 0; i < 3; ++i) {
      const Value& c = number_arg(i);
      if (c.dimension != Dimension::kNone || c.number < 0 || c.number > 255) {
        fail(e.children[i]->at, "'rgb' takes three numbers from 0 to 255");
      }
      items.push_back(Value::make_number(c.number / 255.0));
    }
    return Value::make_tuple(std::move(items));
  }
  fail(e.at, fmt::format("unknown function '{}'", f));
}

std::string Interpreter::eval_id(const IdTemplate& id) {
  std::string out;
  for (const IdTemplate::Part& part : id.parts) {
    if (!part.expr) {
      out += part.text;
      continue;
    }
    const Value v = eval(*part.expr);
    if (v.is_number() && v.dimension == Dimension::kNone && v.number == std::floor(v.number) &&
        std::fabs(v.number) < 1e15) {
      out += format_number(v.number);
    } else if (v.type == Value::Type::kName || v.type == Value::Type::kString) {
      out += v.text;
    } else {
      fail(part.expr->at, fmt::format("a part of an id must be a whole number or a name, not {} {}",
                                      type_name(v), v.to_source()));
    }
  }
  if (out.empty()) fail(id.at, "the id is empty");
  for (char c : out) {
    const bool ok = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') ||
                    c == '_' || c == '-';
    if (!ok) fail(id.at, fmt::format("id '{}' may hold only letters, digits, '_' and '-'", out));
  }
  return out;
}

}  // namespace storey::script::detail
