// The interpreter: runs a checked scene file statement by statement — constants, loops,
// includes, add/remove/set/change/navigate — and builds the Scene.
#include <fmt/format.h>

#include <cmath>
#include <map>
#include <numbers>
#include <unordered_set>

#include "checker.hpp"
#include "interpreter.hpp"
#include "params.hpp"
#include "parser.hpp"
#include "storey/core/file_io.hpp"

#include "storey/core/angles.hpp"

namespace storey::script::detail {
namespace {

struct EvalError {};  // a diagnostic was recorded; the statement is abandoned
struct Abort {};      // a limit was reached; the run stops

// A script file read once; it is parsed, checked and run a statement at a time each time it is
// included.
struct ParsedFile {
  std::string path;  // as shown in diagnostics
  std::filesystem::path directory;
  std::string source;
};

std::string format_number(double v) {
  if (v == std::floor(v) && std::fabs(v) < 1e15)
    return fmt::format("{}", static_cast<long long>(v));
  return fmt::format("{}", v);
}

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

class Interpreter {
 public:
  Interpreter(const LoadOptions& options, DiagnosticList& diagnostics)
      : options_(options), diagnostics_(diagnostics) {
    scopes_.emplace_back();
    scopes_.front()["pi"] = Value::make_number(std::numbers::pi);
  }

  bool run_main(std::string_view source, const std::string& path) {
    std::filesystem::path p(path);
    scene_.set_base_directory(p.parent_path());
    auto file = std::make_unique<ParsedFile>();
    file->path = path;
    file->directory = p.parent_path();
    file->source = std::string(source);
    std::error_code ec;
    const std::string key = std::filesystem::weakly_canonical(p, ec).string();
    include_stack_.push_back(key.empty() ? path : key);
    ParsedFile* raw = file.get();
    files_[include_stack_.back()] = std::move(file);
    try {
      run_file(*raw);
    } catch (const Abort&) {
    }
    scene_.compact();
    return !diagnostics_.has_errors();
  }

  Scene take_scene() { return std::move(scene_); }

 private:
  // ---- diagnostics -------------------------------------------------------------------------
  SourceLocation where(Position at) const { return {current_->path, at.line, at.column}; }
  [[noreturn]] void fail(Position at, std::string message) {
    // Inside loops, a place that failed once is not reported again with other values.
    SourceLocation location = where(at);
    if (loop_depth_ == 0 || failed_in_loops_
                                .insert(location.path + ":" + std::to_string(location.line) + ":" +
                                        std::to_string(location.column))
                                .second) {
      diagnostics_.error(std::move(location), std::move(message));
    }
    throw EvalError{};
  }

  // "Did you mean" costs a scan of candidates; it is worth it only while errors are few.
  bool suggestions_wanted() const { return diagnostics_.error_count() < 50; }

  // ---- expressions -------------------------------------------------------------------------
  const Value* lookup(const std::string& name) const {
    for (auto it = scopes_.rbegin(); it != scopes_.rend(); ++it) {
      auto found = it->find(name);
      if (found != it->end()) return &found->second;
    }
    return nullptr;
  }

  Value eval(const Expr& e) {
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

  std::string name_hint(const std::string& name) const {
    return fmt::format(" ('{}' is not a defined constant)", name);
  }

  Value numeric_or_fail(const Value& v, Position at) {
    if (v.is_number() || v.is_tuple()) return v;
    fail(at, fmt::format("expected a number, found {} {}{}", type_name(v), v.to_source(),
                         v.type == Value::Type::kName ? name_hint(v.text) : ""));
  }

  Value negate(const Value& v, Position at) {
    Value out = numeric_or_fail(v, at);
    if (out.is_number()) {
      out.number = -out.number;
    } else {
      for (Value& item : out.items) item.number = -item.number;
    }
    return out;
  }

  // Combines two plain numbers with their dimensions; fails on meaningless combinations.
  Value combine(char op, const Value& a_in, const Value& b_in, Position at) {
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

  Value binary(const Expr& e) {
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

  double plain_or_angle(const Value& v, Position at) {
    if (!v.is_number()) fail(at, fmt::format("expected an angle, found {}", type_name(v)));
    if (v.dimension == Dimension::kLength) fail(at, "expected an angle, found a length");
    return v.dimension == Dimension::kAngle ? v.number : v.number * kRadiansPerDegree;
  }

  Value call(const Expr& e) {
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

  // ---- ids ---------------------------------------------------------------------------------
  std::string eval_id(const IdTemplate& id) {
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
        fail(part.expr->at,
             fmt::format("a part of an id must be a whole number or a name, not {} {}",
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

  // ---- conversion of a value to a parameter's type ---------------------------------------
  Value to_length(const Value& v, const ParamSpec& spec, Position at, double lo, double hi,
                  const char* what) {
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

  Value to_point(const Value& v, const ParamSpec& spec, Position at, std::size_t n_min,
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

  Value to_polygon(const Value& v, const ParamSpec& spec, Position at) {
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

  static int hex_digit(char c) {
    if (c >= '0' && c <= '9') return c - '0';
    if (c >= 'a' && c <= 'f') return c - 'a' + 10;
    if (c >= 'A' && c <= 'F') return c - 'A' + 10;
    return -1;
  }

  // A plain number is in degrees; the range allows for the rounding of degrees to radians.
  Value to_angle(const Value& v, const ParamSpec& spec, Position at) {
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

  // A plain number (kNumber) or a whole one (kInteger).
  Value to_number(const Value& v, const ParamSpec& spec, Position at) {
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

  Value to_enum(const Value& v, const ParamSpec& spec, Position at) {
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

  // One plain factor scales the three axes alike.
  Value to_scale(const Value& v, const ParamSpec& spec, Position at) {
    if (v.is_number()) {
      if (v.dimension != Dimension::kNone)
        fail(at, fmt::format("'{}' is a plain factor", spec.name));
      if (v.number < spec.min || v.number > spec.max) {
        fail(at, fmt::format("'{}' = {} is out of range [{}, {}]", spec.name, v.number, spec.min,
                             spec.max));
      }
      return Value::make_tuple({Value::make_number(v.number), Value::make_number(v.number),
                                Value::make_number(v.number)});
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

  Value to_polygons(const Value& v, const ParamSpec& spec, Position at) {
    if (v.type != Value::Type::kList) {
      fail(at, fmt::format("'{}' expects a list of polygons [[(x, y), ...], ...]", spec.name));
    }
    std::vector<Value> items;
    for (const Value& poly : v.items) items.push_back(to_polygon(poly, spec, at));
    return Value::make_list(std::move(items));
  }

  // A path's points: (x, y) or (x, y, z) each.
  Value to_point_list(const Value& v, const ParamSpec& spec, Position at) {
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

  // "#rrggbb" or "#rrggbbaa", or 3 or 4 components from 0 to 1 (rgb() makes them from 0..255).
  Value to_color(const Value& v, const ParamSpec& spec, Position at) {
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

  Value convert(const Value& v, const ParamSpec& spec, Position at) {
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
          fail(at,
               fmt::format("'{}' expects the id of a {}, found {} {}", spec.name,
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

  // ---- statements --------------------------------------------------------------------------
  void count_statement(Position at) {
    if (++statements_run_ > options_.limits.max_statements) {
      diagnostics_.error(where(at), fmt::format("the script runs more than {} statements; "
                                                "is a loop far larger than meant?",
                                                options_.limits.max_statements));
      throw Abort{};
    }
  }

  void run_file(ParsedFile& file) {
    ParsedFile* saved_file = current_;
    const CheckResult* saved_check = check_;
    current_ = &file;
    StatementStream statements(file.source, file.path, diagnostics_);
    Statement s;
    const bool main_file = saved_file == nullptr;
    std::size_t count = 0;
    while (statements.next(s)) {
      const CheckResult result = check(s, file.path, diagnostics_);
      check_ = &result;
      run_statement(s);
      if (main_file && options_.progress && ++count % 1024 == 0 && !file.source.empty()) {
        options_.progress(static_cast<double>(statements.offset()) /
                          static_cast<double>(file.source.size()));
      }
    }
    current_ = saved_file;
    check_ = saved_check;
  }

  void run_block(const std::vector<Statement>& statements) {
    for (const Statement& s : statements) run_statement(s);
  }

  void run_statement(const Statement& s) {
    count_statement(s.at);
    if (check_->rejected.contains(&s)) {
      // Later statements naming this element must not report it missing.
      try {
        for (const IdTemplate& id : s.ids) poisoned_.insert(eval_id(id));
      } catch (const EvalError&) {
      }
      return;
    }
    try {
      switch (s.kind) {
        case Statement::Kind::kLet:
          run_let(s);
          break;
        case Statement::Kind::kAdd:
          run_add(s, *find_kind(s.subject));
          break;
        case Statement::Kind::kNavigate:
          if (s.subject == "start") {
            scene_.set_start(eval_id(s.ids.front()));
            start_at_ = where(s.ids.front().at);
          } else {
            run_add(s, *find_kind(s.subject));
          }
          break;
        case Statement::Kind::kRemove:
          run_remove(s);
          break;
        case Statement::Kind::kSet:
          run_set(s);
          break;
        case Statement::Kind::kFor:
          run_for(s);
          break;
        case Statement::Kind::kInclude:
          run_include(s);
          break;
      }
    } catch (const EvalError&) {
    }
  }

  void run_let(const Statement& s) {
    Value v;
    try {
      v = eval(*s.value);
    } catch (const EvalError&) {
      poisoned_constants_.insert(s.name);
      throw;
    }
    auto& scope = scopes_.back();
    if (s.name == "true" || s.name == "false" || s.name == "pi") {
      fail(s.name_at, fmt::format("'{}' is built in and cannot be redefined", s.name));
    }
    if (lookup(s.name) != nullptr) {
      fail(s.name_at,
           fmt::format("constant '{}' is already defined; constants cannot change or be hidden",
                       s.name));
    }
    if (find_kind(s.name) != nullptr) {
      fail(s.name_at, fmt::format("'{}' is an element kind and cannot name a constant", s.name));
    }
    scope.emplace(s.name, std::move(v));
  }

  void run_add(const Statement& s, const KindSpec& kind) {
    const std::string id = eval_id(s.ids.front());
    const Position id_at = s.ids.front().at;
    if (scene_.find(id) != nullptr) {
      const Element* old = scene_.find(id);
      fail(id_at, fmt::format("id '{}' is already used by a {} at {}:{}", id, old->kind(),
                              old->location().path, old->location().line));
    }
    if (scene_.size() >= options_.limits.max_elements) {
      diagnostics_.error(where(id_at), fmt::format("more than {} elements; the scene is too large",
                                                   options_.limits.max_elements));
      throw Abort{};
    }
    Element element(kind, id, where(id_at));
    bool failed = false;
    for (const Param& p : s.params) {
      if (check_->ignored.contains(&p)) continue;
      try {
        element.set_given(p.name, convert(eval(*p.value), *kind.find(p.name), p.value->at),
                          where(p.value->at));
      } catch (const EvalError&) {
        failed = true;  // reported; the element is still added so that later edits find it
      }
    }
    if (failed || check_->incomplete.contains(&s)) poisoned_.insert(id);
    removed_at_.erase(id);
    scene_.add(std::move(element));
  }

  // Reports an unknown id unless an earlier error already explains it.
  [[noreturn]] void unknown_id(const std::string& id, Position at) {
    if (poisoned_.contains(id)) throw EvalError{};
    auto removed = removed_at_.find(id);
    if (removed != removed_at_.end()) {
      fail(at, fmt::format("no element '{}': it was removed at {}:{}", id, removed->second.path,
                           removed->second.line));
    }
    for (const std::string& m : builtin_material_names()) {
      if (m == id) {
        fail(at,
             fmt::format("'{}' is a built-in material and cannot be edited; 'add material {} ...' "
                         "replaces it",
                         id, id));
      }
    }
    fail(at, fmt::format("no element '{}'{}", id, suggest_id(id)));
  }

  std::string suggest_id(const std::string& id) const {
    std::vector<std::string> ids;
    // Suggestions are worth their cost only for a reasonable number of candidates.
    if (scene_.elements().size() <= 20000 && suggestions_wanted()) {
      for (const Element& e : scene_.elements()) {
        if (scene_.find(e.id()) == &e) ids.push_back(e.id());
      }
    }
    const std::string m = closest_match(id, ids);
    return m.empty() ? "" : fmt::format(" (did you mean '{}'?)", m);
  }

  void run_remove(const Statement& s) {
    for (const IdTemplate& t : s.ids) {
      const std::string id = eval_id(t);
      if (!scene_.remove(id)) unknown_id(id, t.at);
      removed_at_[id] = where(t.at);
    }
  }

  void run_set(const Statement& s) {
    const std::string id = eval_id(s.ids.front());
    Element* element = scene_.find(id);
    if (element == nullptr) unknown_id(id, s.ids.front().at);
    const KindSpec& kind = element->spec();
    for (const Param& p : s.params) {
      if (check_->ignored.contains(&p)) continue;
      try {
        const ParamSpec* spec = kind.find(p.name);
        if (spec == nullptr) {
          std::vector<std::string> names;
          for (const ParamSpec& q : kind.params) names.push_back(q.name);
          const std::string m = closest_match(p.name, names);
          fail(p.at, fmt::format("{} '{}' has no parameter '{}'{}", kind.name, id, p.name,
                                 m.empty() ? "" : fmt::format(" (did you mean '{}'?)", m)));
        }
        Value v = eval(*p.value);
        if (p.op != TokenKind::kEqual) v = apply_change(*element, *spec, p, v);
        element->set_given(p.name, convert(v, *spec, p.value->at), where(p.value->at));
      } catch (const EvalError&) {
      }
    }
  }

  // change id name+=delta: the current value (given or default) combined with the delta.
  Value apply_change(const Element& element, const ParamSpec& spec, const Param& p,
                     const Value& delta) {
    const Value* current = element.value(spec.name);
    Value derived;
    if (current == nullptr && spec.name == "height") {
      // The wall's, column's or ceiling's height defaults to its level's height.
      derived = level_height(scene_, element);
      current = &derived;
    }
    if (current == nullptr) {
      fail(p.at, fmt::format("'{}' of '{}' has no value yet to change; give one with '='",
                             spec.name, element.id()));
    }
    const char op = p.op == TokenKind::kPlusEqual    ? '+'
                    : p.op == TokenKind::kMinusEqual ? '-'
                                                     : '*';
    if (!current->is_number() && !current->is_tuple()) {
      fail(p.at, fmt::format("'{}' is a {}; only numbers and points can be changed by '{}='",
                             spec.name, type_name(*current), op));
    }
    // The delta is in the parameter's unit: a plain number is metres or degrees.
    Value d = delta;
    auto to_internal = [&](Value& x) {
      if (x.is_number() && x.dimension == Dimension::kNone && op != '*') {
        if (spec.type == ParamType::kAngle)
          x = Value::make_number(x.number * kRadiansPerDegree, Dimension::kAngle);
      }
    };
    to_internal(d);
    for (Value& item : d.items) to_internal(item);
    if (current->is_number() && d.is_number()) return combine(op, *current, d, p.value->at);
    if (current->is_tuple() && d.is_tuple()) {
      if (op == '*') fail(p.value->at, "'*=' scales by a number, not a tuple");
      if (d.items.size() != current->items.size()) {
        fail(p.value->at, fmt::format("'{}' has {} coordinates; the change has {}", spec.name,
                                      current->items.size(), d.items.size()));
      }
      std::vector<Value> items;
      for (std::size_t i = 0; i < d.items.size(); ++i)
        items.push_back(combine(op, current->items[i], d.items[i], p.value->at));
      return Value::make_tuple(std::move(items));
    }
    if (current->is_tuple() && d.is_number() && op == '*') {
      std::vector<Value> items;
      for (std::size_t i = 0; i < current->items.size(); ++i) {
        // Scaling a colour makes it darker or lighter; its alpha stays.
        const bool alpha = spec.type == ParamType::kColor && i == 3;
        items.push_back(alpha ? current->items[i]
                              : combine('*', current->items[i], d, p.value->at));
      }
      return Value::make_tuple(std::move(items));
    }
    fail(p.value->at, fmt::format("cannot change '{}' ({}) by {} {}", spec.name,
                                  type_name(*current), type_name(d), d.to_source()));
  }

  void run_for(const Statement& s) {
    const Value begin = numeric_or_fail(eval(*s.range_begin), s.range_begin->at);
    const Value end = numeric_or_fail(eval(*s.range_end), s.range_end->at);
    Value step = Value::make_number(1.0, begin.dimension);
    if (s.range_step) step = numeric_or_fail(eval(*s.range_step), s.range_step->at);
    if (!begin.is_number() || !end.is_number() || !step.is_number()) {
      fail(s.range_begin->at, "a loop range takes numbers, not tuples");
    }
    if (step.number == 0.0) fail(s.range_step->at, "the loop step is zero");
    // Beside angles, plain numbers in the range are degrees.
    const bool angles = begin.dimension == Dimension::kAngle ||
                        end.dimension == Dimension::kAngle || step.dimension == Dimension::kAngle;
    const bool lengths = begin.dimension == Dimension::kLength ||
                         end.dimension == Dimension::kLength ||
                         step.dimension == Dimension::kLength;
    if (angles && lengths) fail(s.range_begin->at, "a loop range mixes lengths and angles");
    Value first = begin, last = end;
    if (angles) {
      for (Value* v : {&first, &last, &step}) {
        if (v->dimension == Dimension::kNone) v->number *= kRadiansPerDegree;
      }
    }
    const double span = (last.number - first.number) / step.number;
    const double count = span <= 0 ? 0.0 : std::ceil(span - 1e-9);
    if (count > static_cast<double>(options_.limits.max_loop_iterations)) {
      fail(s.range_begin->at,
           fmt::format("the loop runs {} times; at most {} are allowed", format_number(count),
                       options_.limits.max_loop_iterations));
    }
    if (lookup(s.name) != nullptr) {
      fail(s.name_at,
           fmt::format("loop variable '{}' would hide the constant of that name", s.name));
    }
    const Dimension d =
        angles ? Dimension::kAngle : (lengths ? Dimension::kLength : Dimension::kNone);
    ++loop_depth_;
    struct Leave {
      int& depth;
      ~Leave() { --depth; }
    } leave{loop_depth_};
    for (long long i = 0; i < static_cast<long long>(count); ++i) {
      scopes_.emplace_back();
      scopes_.back()[s.name] =
          Value::make_number(first.number + static_cast<double>(i) * step.number, d);
      run_block(s.body);
      scopes_.pop_back();
    }
  }

  void run_include(const Statement& s) {
    std::filesystem::path p(s.path);
    if (p.is_relative()) p = current_->directory / p;
    p = p.lexically_normal();
    std::error_code ec;
    std::string key = std::filesystem::weakly_canonical(p, ec).string();
    if (key.empty()) key = p.string();
    for (const std::string& open : include_stack_) {
      if (open == key) {
        fail(s.subject_at, fmt::format("include cycle: '{}' is already being included", s.path));
      }
    }
    if (include_stack_.size() >= options_.limits.max_include_depth) {
      fail(s.subject_at,
           fmt::format("includes nested deeper than {}", options_.limits.max_include_depth));
    }
    auto found = files_.find(key);
    if (found == files_.end()) {
      std::string error;
      std::optional<std::string> text = read_file(p, &error);
      if (!text) fail(s.subject_at, fmt::format("cannot include '{}': {}", s.path, error));
      auto file = std::make_unique<ParsedFile>();
      file->path = p.string();
      file->directory = p.parent_path();
      file->source = std::move(*text);
      found = files_.emplace(key, std::move(file)).first;
    }
    include_stack_.push_back(key);
    run_file(*found->second);
    include_stack_.pop_back();
  }

  const LoadOptions& options_;
  DiagnosticList& diagnostics_;
  Scene scene_;
  std::vector<std::unordered_map<std::string, Value>> scopes_;
  std::map<std::string, std::unique_ptr<ParsedFile>> files_;
  std::vector<std::string> include_stack_;
  std::unordered_set<std::string> poisoned_;
  std::unordered_set<std::string> poisoned_constants_;  // constants whose let failed
  int loop_depth_ = 0;
  std::unordered_set<std::string> failed_in_loops_;  // places already reported inside loops
  std::unordered_map<std::string, SourceLocation> removed_at_;
  std::size_t statements_run_ = 0;
  ParsedFile* current_ = nullptr;
  const CheckResult* check_ = nullptr;  // of the top-level statement being run
  SourceLocation start_at_;

 public:
  const SourceLocation& start_location() const { return start_at_; }
  const std::unordered_set<std::string>& poisoned() const { return poisoned_; }
};

}  // namespace

std::optional<Scene> interpret(std::string_view source, const std::string& path,
                               const LoadOptions& options, DiagnosticList& diagnostics,
                               InterpretInfo* info) {
  Interpreter interpreter(options, diagnostics);
  interpreter.run_main(source, path);
  if (info != nullptr) {
    info->start_location = interpreter.start_location();
    info->poisoned = interpreter.poisoned();
  }
  return interpreter.take_scene();
}

}  // namespace storey::script::detail
