// storey kinds: every element kind with its parameters, as text or as the Markdown tables of
// docs/scene-language.md.
#include <fmt/format.h>

#include <cmath>
#include <cstdio>

#include "../command.hpp"
#include "storey/core/angles.hpp"
#include "storey/script/schema.hpp"

namespace storey::cli {
namespace {

std::string default_text(const script::ParamSpec& p) {
  if (!p.default_text.empty()) return p.default_text;
  return p.default_value ? p.default_value->to_source() : "none";
}

std::string range_text(const script::ParamSpec& p) {
  using script::ParamType;
  if (p.type == ParamType::kEnum) {
    std::string out;
    for (const std::string& c : p.choices) out += (out.empty() ? "" : ", ") + c;
    return out;
  }
  if (p.type == ParamType::kReference) {
    std::string out;
    for (const std::string& c : p.reference_kinds) out += (out.empty() ? "a " : " or ") + c;
    return out;
  }
  if (p.min < -1e299 && p.max > 1e299) return "";
  const bool angle = p.type == ParamType::kAngle;
  const double f = angle ? kDegreesPerRadian : 1.0;
  const char* unit = p.type == ParamType::kLength || p.type == ParamType::kPoint2 ||
                             p.type == ParamType::kPoint3 || p.type == ParamType::kSize2 ||
                             p.type == ParamType::kSize3 || p.type == ParamType::kPolygon ||
                             p.type == ParamType::kPolygons || p.type == ParamType::kPoints
                         ? " m"
                         : (angle ? " deg" : "");
  auto number = [](double v) {
    return v == std::floor(v) && std::fabs(v) < 1e15 ? fmt::format("{}", static_cast<long long>(v))
                                                     : fmt::format("{:g}", v);
  };
  return fmt::format("{} .. {}{}", number(p.min * f), number(p.max * f), unit);
}

// The parameter tables of docs/scene-language.md.
void print_kinds_markdown() {
  for (const script::KindSpec& kind : script::element_kinds()) {
    std::printf(
        "### %s\n\n%s\n\n| parameter | type | default | valid | meaning |\n|---|---|---|---|---|\n",
        kind.name.c_str(), kind.doc.c_str());
    for (const script::ParamSpec& p : kind.params) {
      std::printf("| `%s` | %s | %s | %s | %s |\n", p.name.c_str(), script::param_type_name(p.type),
                  default_text(p).c_str(), range_text(p).c_str(), p.doc.c_str());
    }
    std::printf("\n");
  }
}

void print_kinds() {
  for (const script::KindSpec& kind : script::element_kinds()) {
    std::printf("%s (%s): %s\n", kind.name.c_str(), kind.category.c_str(), kind.doc.c_str());
    for (const script::ParamSpec& p : kind.params) {
      std::string def = p.default_text;
      if (def.empty() && p.default_value) def = p.default_value->to_source();
      std::printf("  %-16s %-16s %-14s %s\n", p.name.c_str(), script::param_type_name(p.type),
                  def.c_str(), p.doc.c_str());
    }
  }
}

}  // namespace

void add_kinds_command(CLI::App& app, CommandList& commands) {
  auto markdown = std::make_shared<bool>(false);
  CLI::App* kinds = app.add_subcommand("kinds", "List the element kinds and their parameters");
  kinds->add_flag("--markdown", *markdown, "print the parameter tables of docs/scene-language.md");
  commands.push_back({kinds, [markdown] {
                        if (*markdown)
                          print_kinds_markdown();
                        else
                          print_kinds();
                        return 0;
                      }});
}

}  // namespace storey::cli
