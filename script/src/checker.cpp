// Static checks of a parsed scene file (see checker.hpp).
#include "checker.hpp"

#include <fmt/format.h>

#include "storey/script/schema.hpp"

namespace storey::script::detail {
namespace {

struct Function {
  const char* name;
  int arity;
};
constexpr Function kFunctions[] = {
    {"sin", 1},   {"cos", 1},  {"tan", 1},   {"asin", 1},  {"acos", 1}, {"atan", 1},
    {"atan2", 2}, {"sqrt", 1}, {"abs", 1},   {"floor", 1}, {"ceil", 1}, {"round", 1},
    {"min", -1},  {"max", -1}, {"hypot", 2}, {"len", 1},   {"rgb", 3},
};

std::vector<std::string> kind_names() {
  std::vector<std::string> names;
  for (const KindSpec& k : element_kinds()) {
    if (k.category != "navigation") names.push_back(k.name);
  }
  return names;
}

std::vector<std::string> param_names(const KindSpec& kind) {
  std::vector<std::string> names;
  for (const ParamSpec& p : kind.params) names.push_back(p.name);
  return names;
}

std::string did_you_mean(const std::string& word, const std::vector<std::string>& candidates) {
  const std::string match = closest_match(word, candidates);
  return match.empty() ? "" : fmt::format(" (did you mean '{}'?)", match);
}

class Checker {
 public:
  Checker(const std::string& path, DiagnosticList& diagnostics)
      : path_(path), diagnostics_(diagnostics) {}

  CheckResult run(const Statement& statement) {
    check_statement(statement);
    return std::move(result_);
  }

 private:
  void error(Position at, std::string message) {
    diagnostics_.error({path_, at.line, at.column}, std::move(message));
  }

  void check_expr(const Expr& e) {
    if (e.kind == Expr::Kind::kCall) {
      const int arity = function_arity(e.text);
      if (arity == -2) {
        error(e.at, fmt::format("unknown function '{}'{}", e.text,
                                did_you_mean(e.text, function_names())));
      } else if (arity >= 0 && static_cast<int>(e.children.size()) != arity) {
        error(e.at, fmt::format("function '{}' takes {} argument{}, not {}", e.text, arity,
                                arity == 1 ? "" : "s", e.children.size()));
      } else if (arity == -1 && e.children.empty()) {
        error(e.at, fmt::format("function '{}' needs at least one argument", e.text));
      }
    }
    for (const ExprPtr& c : e.children) check_expr(*c);
  }

  void check_id(const IdTemplate& id) {
    for (const IdTemplate::Part& part : id.parts) {
      if (part.expr) check_expr(*part.expr);
    }
  }

  // Parameters of an add or navigate statement against the kind's schema.
  void check_params(const Statement& s, const KindSpec& kind) {
    std::unordered_set<std::string> seen;
    for (const Param& p : s.params) {
      check_expr(*p.value);
      if (p.op != TokenKind::kEqual) {
        error(p.at, fmt::format("{} changes an existing value; '{}' gives one: use '='",
                                token_kind_name(p.op), s.keyword));
        result_.ignored.insert(&p);
        continue;
      }
      if (kind.find(p.name) == nullptr) {
        error(p.at, fmt::format("unknown parameter '{}' for {}{}", p.name, kind.name,
                                did_you_mean(p.name, param_names(kind))));
        result_.ignored.insert(&p);
        continue;
      }
      if (!seen.insert(p.name).second) {
        error(p.at, fmt::format("parameter '{}' is given twice", p.name));
        result_.ignored.insert(&p);
      }
    }
    for (const ParamSpec& spec : kind.params) {
      if (spec.required && !seen.contains(spec.name)) {
        result_.incomplete.insert(&s);
        error(s.subject_at.line ? s.ids.front().at : s.at,
              fmt::format("{} '{}' needs parameter '{}' ({})", kind.name,
                          s.ids.front().is_literal() ? s.ids.front().parts[0].text : "...",
                          spec.name, spec.doc));
      }
    }
  }

  void check_statement(const Statement& s) {
    for (const IdTemplate& id : s.ids) check_id(id);
    switch (s.kind) {
      case Statement::Kind::kAdd: {
        const KindSpec* kind = find_kind(s.subject);
        if (kind == nullptr || kind->category == "navigation") {
          std::string hint = kind != nullptr ? fmt::format(" ('{}' is written 'navigate {} ...')",
                                                           s.subject, s.subject)
                                             : did_you_mean(s.subject, kind_names());
          error(s.subject_at, fmt::format("unknown element kind '{}'{}", s.subject, hint));
          result_.rejected.insert(&s);
          for (const Param& p : s.params) check_expr(*p.value);
          return;
        }
        check_params(s, *kind);
        return;
      }
      case Statement::Kind::kNavigate:
        if (s.subject != "start") check_params(s, *find_kind(s.subject));
        return;
      case Statement::Kind::kSet: {
        std::unordered_set<std::string> seen;
        for (const Param& p : s.params) {
          check_expr(*p.value);
          if (!seen.insert(p.name).second) {
            error(p.at, fmt::format("parameter '{}' is given twice", p.name));
            result_.ignored.insert(&p);
          }
        }
        if (s.params.empty()) {
          error(s.ids.front().at,
                fmt::format("'{}' needs at least one parameter (name=value)", s.keyword));
        }
        return;
      }
      case Statement::Kind::kLet:
        check_expr(*s.value);
        return;
      case Statement::Kind::kFor:
        check_expr(*s.range_begin);
        check_expr(*s.range_end);
        if (s.range_step) check_expr(*s.range_step);
        for (const Statement& b : s.body) check_statement(b);
        return;
      case Statement::Kind::kRemove:
      case Statement::Kind::kInclude:
        return;
    }
  }

  const std::string& path_;
  DiagnosticList& diagnostics_;
  CheckResult result_;
};

}  // namespace

int function_arity(const std::string& name) {
  for (const Function& f : kFunctions) {
    if (name == f.name) return f.arity;
  }
  return -2;
}

const std::vector<std::string>& function_names() {
  static const std::vector<std::string> names = [] {
    std::vector<std::string> out;
    for (const Function& f : kFunctions) out.emplace_back(f.name);
    return out;
  }();
  return names;
}

CheckResult check(const Statement& statement, const std::string& path,
                  DiagnosticList& diagnostics) {
  return Checker(path, diagnostics).run(statement);
}

}  // namespace storey::script::detail
