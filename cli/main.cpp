// The `storey` command: one subcommand per stage. Only here do diagnostics become text and
// exit statuses (0 success, 2 an error in the input, 1 `fmt --check` found unformatted files).
#include <fmt/format.h>
#include <CLI/CLI.hpp>

#include <cmath>
#include <cstdio>
#include <iostream>

#include "config.hpp"
#include "storey/core/file_io.hpp"
#include "storey/core/progress.hpp"
#include "storey/script/compile.hpp"
#include "storey/script/export.hpp"
#include "storey/script/format.hpp"
#include "storey/script/scene.hpp"
#include "storey/script/schema.hpp"

namespace {

constexpr int kInputError = 2;

int report(const storey::DiagnosticList& diagnostics) {
  std::fputs(diagnostics.to_string().c_str(), stderr);
  return diagnostics.has_errors() ? kInputError : 0;
}

int fail(const std::string& path, const std::string& message) {
  std::fprintf(stderr, "%s: error: %s\n", path.c_str(), message.c_str());
  return kInputError;
}

// Loads and compiles a script, with a progress bar on a terminal. The bar is gone (its line
// cleared) when this returns, before any diagnostic is printed.
std::optional<storey::script::GltfAsset> compile_script(const std::string& input,
                                                        const storey::cli::CompileConfig& config,
                                                        storey::DiagnosticList& diagnostics) {
  storey::ProgressBar bar("storey", storey::ProgressBar::terminal_attached());
  storey::script::LoadOptions load = config.load;
  load.progress = [&](double f) { bar.update("reading", f); };
  std::optional<storey::script::Scene> scene = storey::script::load_scene(input, load, diagnostics);
  if (!scene) return std::nullopt;
  storey::script::CompileOptions options = config.compile;
  options.progress = [&](double f) { bar.update("building", f); };
  return storey::script::compile_scene(*scene, options, diagnostics);
}

std::string default_text(const storey::script::ParamSpec& p) {
  if (!p.default_text.empty()) return p.default_text;
  return p.default_value ? p.default_value->to_source() : "none";
}

std::string range_text(const storey::script::ParamSpec& p) {
  using storey::script::ParamType;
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
  const double f = angle ? 180.0 / 3.14159265358979323846 : 1.0;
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
  for (const storey::script::KindSpec& kind : storey::script::element_kinds()) {
    std::printf(
        "### %s\n\n%s\n\n| parameter | type | default | valid | meaning |\n|---|---|---|---|---|\n",
        kind.name.c_str(), kind.doc.c_str());
    for (const storey::script::ParamSpec& p : kind.params) {
      std::printf("| `%s` | %s | %s | %s | %s |\n", p.name.c_str(),
                  storey::script::param_type_name(p.type), default_text(p).c_str(),
                  range_text(p).c_str(), p.doc.c_str());
    }
    std::printf("\n");
  }
}

void print_kinds() {
  for (const storey::script::KindSpec& kind : storey::script::element_kinds()) {
    std::printf("%s (%s): %s\n", kind.name.c_str(), kind.category.c_str(), kind.doc.c_str());
    for (const storey::script::ParamSpec& p : kind.params) {
      std::string def = p.default_text;
      if (def.empty() && p.default_value) def = p.default_value->to_source();
      std::printf("  %-16s %-16s %-14s %s\n", p.name.c_str(),
                  storey::script::param_type_name(p.type), def.c_str(), p.doc.c_str());
    }
  }
}

}  // namespace

int run(int argc, char** argv);

int main(int argc, char** argv) {
  try {
    return run(argc, argv);
  } catch (const std::bad_alloc&) {
    std::fprintf(stderr, "storey: error: out of memory\n");
  } catch (const std::exception& e) {
    std::fprintf(stderr, "storey: error: %s\n", e.what());
  }
  return 1;
}

int run(int argc, char** argv) {
  CLI::App app{
      "storey: robot recordings to multi-level semantic 3D building models (scene scripts, glTF)"};
  app.set_version_flag("--version", std::string("storey ") + STOREY_VERSION);
  app.require_subcommand(1);

  std::string compile_input, compile_output, layout_name = "elements";
  CLI::App* compile =
      app.add_subcommand("compile", "Compile a scene script into glTF 2.0 (.glb or .gltf + .bin)");
  compile->add_option("FILE", compile_input, "scene script");
  compile->add_option("-o,--output", compile_output,
                      "output .glb or .gltf (default: FILE with .glb)");
  std::string config_file;
  bool print_config = false;
  compile->add_option("--config", config_file, "YAML file of compile options (see --print-config)");
  compile->add_flag("--print-config", print_config, "print the effective options as YAML and exit");
  CLI::Option* layout_option =
      compile
          ->add_option(
              "--layout", layout_name,
              "elements: a mesh per element (shared when identical); merged: one mesh per level, "
              "a primitive per material")
          ->check(CLI::IsMember({"elements", "merged"}));

  std::string check_input;
  CLI::App* check =
      app.add_subcommand("check", "Check a scene script and print its diagnostics; writes nothing");
  check->add_option("FILE", check_input, "scene script")->required();

  std::vector<std::string> fmt_inputs;
  bool fmt_in_place = false, fmt_check = false;
  CLI::App* format = app.add_subcommand("fmt", "Print scene scripts in the canonical layout");
  format->add_option("FILE", fmt_inputs, "scene scripts")->required();
  format->add_flag("-i,--in-place", fmt_in_place, "rewrite the files instead of printing them");
  format->add_flag("--check", fmt_check, "print nothing; exit 1 if a file is not formatted");

  std::string export_input, export_output;
  CLI::App* exporter =
      app.add_subcommand("export", "Export a scene script or a .glb to OBJ, Collada, STL or PLY");
  exporter->add_option("FILE", export_input, "scene script or .glb")->required();
  exporter->add_option("-o,--output", export_output, "output .obj, .dae, .stl or .ply")->required();

  bool kinds_markdown = false;
  CLI::App* kinds = app.add_subcommand("kinds", "List the element kinds and their parameters");
  kinds->add_flag("--markdown", kinds_markdown,
                  "print the parameter tables of docs/scene-language.md");

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    // --help and --version end here with status 0; a wrong command line is the user's error.
    return app.exit(e) == 0 ? 0 : kInputError;
  }

  if (*compile) {
    storey::cli::CompileConfig config;
    if (!config_file.empty()) {
      storey::DiagnosticList diagnostics;
      if (!storey::cli::read_config(config_file, &config, diagnostics)) return report(diagnostics);
    }
    if (layout_option->count() > 0) {  // the command line wins over the file
      config.compile.layout = layout_name == "merged" ? storey::script::GltfLayout::kMerged
                                                      : storey::script::GltfLayout::kElements;
    }
    if (print_config) {
      std::fputs(storey::cli::print_config(config).c_str(), stdout);
      return 0;
    }
    if (compile_input.empty()) {
      std::fprintf(stderr, "storey compile: error: FILE is required\n");
      return kInputError;
    }
    std::filesystem::path out = compile_output;
    if (out.empty()) out = std::filesystem::path(compile_input).replace_extension(".glb");
    if (out.extension() != ".glb" && out.extension() != ".gltf") {
      return fail(out.string(), "the output must end in .glb or .gltf");
    }
    storey::DiagnosticList diagnostics;
    const std::optional<storey::script::GltfAsset> asset =
        compile_script(compile_input, config, diagnostics);
    if (!asset) return report(diagnostics);
    report(diagnostics);  // warnings
    std::string error;
    if (!storey::script::write_gltf(*asset, out, &error)) return fail(out.string(), error);
    return 0;
  }
  if (*check) {
    storey::DiagnosticList diagnostics;
    compile_script(check_input, {}, diagnostics);  // building finds unreadable files too
    return report(diagnostics);
  }
  if (*format) {
    int status = 0;
    for (const std::string& input : fmt_inputs) {
      std::string error;
      std::optional<std::string> source = storey::read_file(input, &error);
      if (!source) {
        status = fail(input, error);
        continue;
      }
      storey::DiagnosticList diagnostics;
      std::optional<std::string> formatted =
          storey::script::format_script(*source, input, diagnostics);
      if (!formatted) {
        status = report(diagnostics);
        continue;
      }
      if (fmt_check) {
        if (*formatted != *source) {
          std::fprintf(stderr, "%s: not formatted\n", input.c_str());
          if (status == 0) status = 1;
        }
      } else if (fmt_in_place) {
        if (*formatted != *source && !storey::write_file_atomically(input, *formatted, &error)) {
          status = fail(input, error);
        }
      } else {
        std::fwrite(formatted->data(), 1, formatted->size(), stdout);
      }
    }
    return status;
  }
  if (*exporter) {
    std::string glb;
    const std::string input_ext = std::filesystem::path(export_input).extension().string();
    if (input_ext == ".glb" || input_ext == ".gltf") {
      std::string error;
      if (!std::filesystem::exists(export_input))
        return fail(export_input, "cannot open: no such file");
      if (!storey::script::export_gltf_file(export_input, export_output, &error))
        return fail(export_output, error);
      return 0;
    } else {
      storey::DiagnosticList diagnostics;
      const std::optional<storey::script::GltfAsset> asset =
          compile_script(export_input, {}, diagnostics);
      if (!asset) return report(diagnostics);
      glb = storey::script::encode_glb(*asset);
    }
    std::string error;
    if (!storey::script::export_mesh(glb, export_output, &error)) return fail(export_output, error);
    return 0;
  }
  if (*kinds) {
    if (kinds_markdown) {
      print_kinds_markdown();
    } else {
      print_kinds();
    }
    return 0;
  }
  return 0;
}
