// storey export: a scene script or a .glb to OBJ, Collada, STL or PLY (assimp).
#include "storey/script/export.hpp"

#include "../command.hpp"

namespace storey::cli {
namespace {

struct ExportArgs {
  std::string input, output;
};

int run_export(const ExportArgs& args) {
  const std::string input_ext = std::filesystem::path(args.input).extension().string();
  if (input_ext == ".glb" || input_ext == ".gltf") {
    if (!std::filesystem::exists(args.input)) return fail(args.input, "cannot open: no such file");
    DiagnosticList exported;
    return script::export_gltf_file(args.input, args.output, exported) ? 0 : report(exported);
  }
  DiagnosticList diagnostics;
  std::vector<std::filesystem::path> inputs;
  const std::optional<script::GltfAsset> asset =
      compile_script(args.input, {}, diagnostics, &inputs);
  if (!asset) return report(diagnostics);
  DiagnosticList exported;  // the compiler's warnings are not printed, as before
  return script::export_mesh(script::encode_glb(*asset), args.output, exported, inputs)
             ? 0
             : report(exported);
}

}  // namespace

void add_export_command(CLI::App& app, CommandList& commands) {
  auto args = std::make_shared<ExportArgs>();
  CLI::App* exporter =
      app.add_subcommand("export", "Export a scene script or a .glb to OBJ, Collada, STL or PLY");
  exporter->add_option("FILE", args->input, "scene script or .glb")->required();
  exporter->add_option("-o,--output", args->output, "output .obj, .dae, .stl or .ply")->required();
  commands.push_back({exporter, [args] { return run_export(*args); }});
}

}  // namespace storey::cli
