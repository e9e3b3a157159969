// storey compile (a scene script to glTF) and storey check (its diagnostics, nothing written).
#include <cstdio>

#include "../command.hpp"
#include "storey/script/compile.hpp"

namespace storey::cli {
namespace {

struct CompileArgs {
  std::string input, output, layout = "elements", config_file;
  bool print_config = false;
  CLI::Option* layout_option = nullptr;
};

int run_compile(const CompileArgs& args) {
  CompileConfig config;
  if (!args.config_file.empty()) {
    DiagnosticList diagnostics;
    if (!read_config(args.config_file, &config, diagnostics)) return report(diagnostics);
  }
  if (args.layout_option->count() > 0) {  // the command line wins over the file
    config.compile.layout =
        args.layout == "merged" ? script::GltfLayout::kMerged : script::GltfLayout::kElements;
  }
  if (args.print_config) {
    std::fputs(print_config(config).c_str(), stdout);
    return 0;
  }
  if (args.input.empty()) return usage_error("compile", "FILE is required");
  std::filesystem::path out = args.output;
  if (out.empty()) out = std::filesystem::path(args.input).replace_extension(".glb");
  if (out.extension() != ".glb" && out.extension() != ".gltf")
    return fail(out.string(), "the output must end in .glb or .gltf");
  DiagnosticList diagnostics;
  std::vector<std::filesystem::path> inputs;
  const std::optional<script::GltfAsset> asset =
      compile_script(args.input, config, diagnostics, &inputs);
  if (!asset) return report(diagnostics);
  report(diagnostics);  // warnings
  if (!args.config_file.empty()) inputs.emplace_back(args.config_file);
  std::filesystem::path bin = out;
  bin.replace_extension(".bin");  // a .gltf's buffer beside it
  for (const std::filesystem::path& written : {out, bin}) {
    if (written == bin && out.extension() != ".gltf") continue;
    if (const int refused = refuse_destroying_inputs(written, OutputKind::kFile, inputs))
      return refused;
  }
  DiagnosticList written;
  if (!script::write_gltf(*asset, out, written)) return report(written);
  return 0;
}

}  // namespace

void add_compile_commands(CLI::App& app, CommandList& commands) {
  auto args = std::make_shared<CompileArgs>();
  CLI::App* compile =
      app.add_subcommand("compile", "Compile a scene script into glTF 2.0 (.glb or .gltf + .bin)");
  compile->add_option("FILE", args->input, "scene script");
  compile->add_option("-o,--output", args->output,
                      "output .glb or .gltf (default: FILE with .glb)");
  compile->add_option("--config", args->config_file,
                      "YAML file of compile options (see --print-config)");
  compile->add_flag("--print-config", args->print_config,
                    "print the effective options as YAML and exit");
  args->layout_option =
      compile
          ->add_option(
              "--layout", args->layout,
              "elements: a mesh per element (shared when identical); merged: one mesh per level, "
              "a primitive per material")
          ->check(CLI::IsMember({"elements", "merged"}));
  commands.push_back({compile, [args] { return run_compile(*args); }});

  auto check_input = std::make_shared<std::string>();
  CLI::App* check =
      app.add_subcommand("check", "Check a scene script and print its diagnostics; writes nothing");
  check->add_option("FILE", *check_input, "scene script")->required();
  commands.push_back({check, [check_input] {
                        DiagnosticList diagnostics;
                        // building finds unreadable files too
                        compile_script(*check_input, {}, diagnostics);
                        return report(diagnostics);
                      }});
}

}  // namespace storey::cli
