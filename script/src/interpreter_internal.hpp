// The Interpreter, shared by the files that hold its parts: interpreter.cpp (runs statements),
// evaluate.cpp (expressions and ids) and param_values.cpp (a value as its parameter's type).
#pragma once

#include <filesystem>
#include <map>
#include <memory>
#include <numbers>
#include <string>
#include <string_view>
#include <unordered_map>
#include <unordered_set>
#include <vector>

#include "ast.hpp"
#include "checker.hpp"
#include "storey/script/scene.hpp"

namespace storey::script::detail {

struct EvalError {};  // a diagnostic was recorded; the statement is abandoned
struct Abort {};      // a limit was reached; the run stops

// A script file read once; it is parsed, checked and run a statement at a time each time it is
// included.
struct ParsedFile {
  std::string path;  // as shown in diagnostics
  std::filesystem::path directory;
  std::string source;
};

// A whole number without a decimal point (as the script would write it), else as fmt prints it.
std::string format_number(double v);

class Interpreter {
 public:
  Interpreter(const LoadOptions& options, DiagnosticList& diagnostics)
      : options_(options), diagnostics_(diagnostics) {
    scopes_.emplace_back();
    scopes_.front()["pi"] = Value::make_number(std::numbers::pi);
  }

  bool run_main(std::string_view source, const std::string& path);
  Scene take_scene() { return std::move(scene_); }
  const SourceLocation& start_location() const { return start_at_; }
  const std::unordered_set<std::string>& poisoned() const { return poisoned_; }

 private:
  // ---- diagnostics (interpreter.cpp) ------------------------------------------------------
  SourceLocation where(Position at) const { return {current_->path, at.line, at.column}; }
  [[noreturn]] void fail(Position at, std::string message);

  // "Did you mean" costs a scan of candidates; it is worth it only while errors are few.
  bool suggestions_wanted() const { return diagnostics_.error_count() < 50; }

  // ---- expressions and ids (evaluate.cpp) -------------------------------------------------
  const Value* lookup(const std::string& name) const;
  Value eval(const Expr& e);
  std::string name_hint(const std::string& name) const;
  Value numeric_or_fail(const Value& v, Position at);
  Value negate(const Value& v, Position at);
  // Combines two plain numbers with their dimensions; fails on meaningless combinations.
  Value combine(char op, const Value& a_in, const Value& b_in, Position at);
  Value binary(const Expr& e);
  double plain_or_angle(const Value& v, Position at);
  Value call(const Expr& e);
  std::string eval_id(const IdTemplate& id);

  // ---- conversion of a value to a parameter's type (param_values.cpp) --------------------
  Value convert(const Value& v, const ParamSpec& spec, Position at);
  Value to_length(const Value& v, const ParamSpec& spec, Position at, double lo, double hi,
                  const char* what);
  Value to_point(const Value& v, const ParamSpec& spec, Position at, std::size_t n_min,
                 std::size_t n_max, double lo, double hi);
  Value to_polygon(const Value& v, const ParamSpec& spec, Position at);
  // A plain number is in degrees; the range allows for the rounding of degrees to radians.
  Value to_angle(const Value& v, const ParamSpec& spec, Position at);
  // A plain number (kNumber) or a whole one (kInteger).
  Value to_number(const Value& v, const ParamSpec& spec, Position at);
  Value to_enum(const Value& v, const ParamSpec& spec, Position at);
  // One plain factor scales the three axes alike.
  Value to_scale(const Value& v, const ParamSpec& spec, Position at);
  Value to_polygons(const Value& v, const ParamSpec& spec, Position at);
  // A path's points: (x, y) or (x, y, z) each.
  Value to_point_list(const Value& v, const ParamSpec& spec, Position at);
  // "#rrggbb" or "#rrggbbaa", or 3 or 4 components from 0 to 1 (rgb() makes them from 0..255).
  Value to_color(const Value& v, const ParamSpec& spec, Position at);

  // ---- statements (interpreter.cpp) -------------------------------------------------------
  void count_statement(Position at);
  void run_file(ParsedFile& file);
  void run_block(const std::vector<Statement>& statements);
  void run_statement(const Statement& s);
  void run_let(const Statement& s);
  void run_add(const Statement& s, const KindSpec& kind);
  // Reports an unknown id unless an earlier error already explains it.
  [[noreturn]] void unknown_id(const std::string& id, Position at);
  std::string suggest_id(const std::string& id) const;
  void run_remove(const Statement& s);
  void run_set(const Statement& s);
  // change id name+=delta: the current value (given or default) combined with the delta.
  Value apply_change(const Element& element, const ParamSpec& spec, const Param& p,
                     const Value& delta);
  void run_for(const Statement& s);
  void run_include(const Statement& s);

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
};

}  // namespace storey::script::detail
