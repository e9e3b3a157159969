// The helpers every subcommand of `storey` shares (command.hpp).
#include "command.hpp"

#include <fmt/format.h>

#include <cstdio>
#include <opencv2/imgcodecs.hpp>

#include "storey/core/file_io.hpp"
#include "storey/core/progress.hpp"
#include "storey/script/scene.hpp"

namespace storey::cli {

int report(const DiagnosticList& diagnostics) {
  std::fputs(diagnostics.to_string().c_str(), stderr);
  return diagnostics.has_errors() ? kInputError : 0;
}

int fail(const std::string& path, const std::string& message) {
  std::fprintf(stderr, "%s: error: %s\n", path.c_str(), message.c_str());
  return kInputError;
}

int usage_error(const std::string& command, const std::string& message) {
  std::fprintf(stderr, "storey %s: error: %s\n", command.c_str(), message.c_str());
  return kInputError;
}

int refuse_destroying_inputs(const std::filesystem::path& output, OutputKind kind,
                             const std::vector<std::filesystem::path>& inputs) {
  const std::optional<std::filesystem::path> input = input_destroyed_by(output, kind, inputs);
  if (!input) return 0;
  if (kind == OutputKind::kDirectory)
    return fail(output.string(),
                fmt::format("the output directory would replace the input '{}' (storey never "
                            "writes over its input: choose another output)",
                            input->string()));
  return fail(output.string(),
              fmt::format("is the input '{}' (storey never writes over its input: choose another "
                          "output)",
                          input->string()));
}

CLI::Validator seed_check() {
  return CLI::Validator(
      [](std::string& text) -> std::string {
        const bool digits = !text.empty() && text.size() <= 20 &&
                            text.find_first_not_of("0123456789") == std::string::npos;
        // 20 digits fit only up to 18446744073709551615.
        if (digits && (text.size() < 20 || text <= "18446744073709551615")) return "";
        return "a seed is a whole number from 0 to 18446744073709551615, not '" + text + "'";
      },
      "SEED");
}

bool write_png(const std::filesystem::path& file, const cv::Mat& image, std::string* why) {
  std::vector<unsigned char> png;
  *why = "cannot encode the image";
  return !image.empty() && cv::imencode(".png", image, png) &&
         write_file_atomically(
             file, std::string_view(reinterpret_cast<const char*>(png.data()), png.size()), why);
}

std::optional<script::GltfAsset> compile_script(const std::string& input,
                                                const CompileConfig& config,
                                                DiagnosticList& diagnostics,
                                                std::vector<std::filesystem::path>* inputs) {
  ProgressBar bar("storey", ProgressBar::terminal_attached());
  script::LoadOptions load = config.load;
  load.progress = [&](double f) { bar.update("reading", f); };
  std::optional<script::Scene> scene = script::load_scene(input, load, diagnostics);
  if (!scene) return std::nullopt;
  if (inputs != nullptr) *inputs = script::input_files(*scene);
  script::CompileOptions options = config.compile;
  options.progress = [&](double f) { bar.update("building", f); };
  return script::compile_scene(*scene, options, diagnostics);
}

std::optional<semantics::GroundClassifier> ground_classifier(const std::string& path) {
  if (path.empty()) return semantics::GroundClassifier::builtin();
  DiagnosticList diagnostics;
  std::optional<semantics::GroundClassifier> model =
      semantics::GroundClassifier::read(path, diagnostics);
  if (!model) report(diagnostics);
  return model;
}

}  // namespace storey::cli
