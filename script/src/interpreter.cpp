// The interpreter: runs a checked scene file statement by statement — constants, loops,
// includes, add/remove/set/change/navigate — and builds the Scene. Expressions are evaluated in
// evaluate.cpp, and values converted to their parameters' types in param_values.cpp.
#include <fmt/format.h>

#include <cmath>
#include <map>
#include <unordered_set>

#include "checker.hpp"
#include "interpreter.hpp"
#include "interpreter_internal.hpp"
#include "params.hpp"
#include "parser.hpp"
#include "storey/core/file_io.hpp"

#include "storey/core/angles.hpp"

namespace storey::script::detail {

std::string format_number(double v) {
  if (v == std::floor(v) && std::fabs(v) < 1e15)
    return fmt::format("{}", static_cast<long long>(v));
  return fmt::format("{}", v);
}

bool Interpreter::run_main(std::string_view source, const std::string& path) {
  std::filesystem::path p(path);
  scene_.set_base_directory(p.parent_path());
  scene_.add_script(p);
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

void Interpreter::fail(Position at, std::string message) {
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

void Interpreter::count_statement(Position at) {
  if (++statements_run_ > options_.limits.max_statements) {
    diagnostics_.error(where(at), fmt::format("the script runs more than {} statements; "
                                              "is a loop far larger than meant?",
                                              options_.limits.max_statements));
    throw Abort{};
  }
}

void Interpreter::run_file(ParsedFile& file) {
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

void Interpreter::run_block(const std::vector<Statement>& statements) {
  for (const Statement& s : statements) run_statement(s);
}

void Interpreter::run_statement(const Statement& s) {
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

void Interpreter::run_let(const Statement& s) {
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

void Interpreter::run_add(const Statement& s, const KindSpec& kind) {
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

void Interpreter::unknown_id(const std::string& id, Position at) {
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

std::string Interpreter::suggest_id(const std::string& id) const {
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

void Interpreter::run_remove(const Statement& s) {
  for (const IdTemplate& t : s.ids) {
    const std::string id = eval_id(t);
    if (!scene_.remove(id)) unknown_id(id, t.at);
    removed_at_[id] = where(t.at);
  }
}

void Interpreter::run_set(const Statement& s) {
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

Value Interpreter::apply_change(const Element& element, const ParamSpec& spec, const Param& p,
                                const Value& delta) {
  const Value* current = element.value(spec.name);
  Value derived;
  if (current == nullptr && spec.name == "height") {
    // The wall's, column's or ceiling's height defaults to its level's height.
    derived = level_height(scene_, element);
    current = &derived;
  }
  if (current == nullptr) {
    fail(p.at, fmt::format("'{}' of '{}' has no value yet to change; give one with '='", spec.name,
                           element.id()));
  }
  const char op = p.op == TokenKind::kPlusEqual ? '+' : p.op == TokenKind::kMinusEqual ? '-' : '*';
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
      items.push_back(alpha ? current->items[i] : combine('*', current->items[i], d, p.value->at));
    }
    return Value::make_tuple(std::move(items));
  }
  fail(p.value->at, fmt::format("cannot change '{}' ({}) by {} {}", spec.name, type_name(*current),
                                type_name(d), d.to_source()));
}

void Interpreter::run_for(const Statement& s) {
  const Value begin = numeric_or_fail(eval(*s.range_begin), s.range_begin->at);
  const Value end = numeric_or_fail(eval(*s.range_end), s.range_end->at);
  Value step = Value::make_number(1.0, begin.dimension);
  if (s.range_step) step = numeric_or_fail(eval(*s.range_step), s.range_step->at);
  if (!begin.is_number() || !end.is_number() || !step.is_number()) {
    fail(s.range_begin->at, "a loop range takes numbers, not tuples");
  }
  if (step.number == 0.0) fail(s.range_step->at, "the loop step is zero");
  // Beside angles, plain numbers in the range are degrees.
  const bool angles = begin.dimension == Dimension::kAngle || end.dimension == Dimension::kAngle ||
                      step.dimension == Dimension::kAngle;
  const bool lengths = begin.dimension == Dimension::kLength ||
                       end.dimension == Dimension::kLength || step.dimension == Dimension::kLength;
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
    fail(s.range_begin->at, fmt::format("the loop runs {} times; at most {} are allowed",
                                        format_number(count), options_.limits.max_loop_iterations));
  }
  if (lookup(s.name) != nullptr) {
    fail(s.name_at, fmt::format("loop variable '{}' would hide the constant of that name", s.name));
  }
  const Dimension d =
      angles ? Dimension::kAngle : (lengths ? Dimension::kLength : Dimension::kNone);
  ++loop_depth_;
  struct Leave {
    int& depth;
    ~Leave() { --depth; }
  } leave{loop_depth_};
  for (long long i = 0; i < static_cast<long long>(count); ++i) {
    // Each iteration counts, so that loops with empty bodies, nested, still end.
    count_statement(s.name_at);
    scopes_.emplace_back();
    scopes_.back()[s.name] =
        Value::make_number(first.number + static_cast<double>(i) * step.number, d);
    run_block(s.body);
    scopes_.pop_back();
  }
}

void Interpreter::run_include(const Statement& s) {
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
    scene_.add_script(p);
  }
  include_stack_.push_back(key);
  run_file(*found->second);
  include_stack_.pop_back();
}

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
