// What the subcommands of `storey` share: how each is registered and run, and how diagnostics
// become text and an exit status (0 success, 2 an error in the input, 1 a failure of ours or
// `fmt --check` finding unformatted files). Only the command line prints diagnostics.
#pragma once

#include <CLI/CLI.hpp>

#include <cmath>
#include <filesystem>
#include <functional>
#include <opencv2/core/mat.hpp>
#include <optional>
#include <string>
#include <vector>

#include "compile_config.hpp"
#include "storey/core/diagnostic.hpp"
#include "storey/core/output_safety.hpp"
#include "storey/script/compile.hpp"
#include "storey/semantics/ground_classifier.hpp"

namespace storey::cli {

constexpr int kInputError = 2;

// A subcommand: its parser, and what runs when the command line chose it. The options it parses
// into live in the closure `run`.
struct Command {
  CLI::App* parser = nullptr;
  std::function<int()> run;
};
using CommandList = std::vector<Command>;

// Each file under cli/commands/ adds its subcommands to `app` and their runs to `commands`.
void add_compile_commands(CLI::App& app, CommandList& commands);  // compile, check
void add_fmt_command(CLI::App& app, CommandList& commands);
void add_export_command(CLI::App& app, CommandList& commands);
void add_kinds_command(CLI::App& app, CommandList& commands);
void add_render_command(CLI::App& app, CommandList& commands);
void add_simulate_command(CLI::App& app, CommandList& commands);
void add_extract_command(CLI::App& app, CommandList& commands);
void add_train_commands(CLI::App& app, CommandList& commands);  // train ground-classifier
void add_map_command(CLI::App& app, CommandList& commands);
void add_eval_commands(CLI::App& app, CommandList& commands);     // eval slam, eval semantics
void add_generate_command(CLI::App& app, CommandList& commands);  // generate building
void add_plan_command(CLI::App& app, CommandList& commands);

// A number option's check: CLI::Range lets NaN through (every comparison with it is false), so
// a real option takes finite_range, which refuses NaN and the infinities as well.
inline CLI::Validator finite_range(double min, double max) {
  CLI::Validator range = CLI::Range(min, max);
  return CLI::Validator(
      [range](std::string& text) {
        double v = 0.0;
        if (!CLI::detail::lexical_cast(text, v) || !std::isfinite(v))
          return "Value " + text + " is not a finite number";
        std::string copy = text;
        return range(copy);
      },
      range.get_description());
}

// Prints the diagnostics; kInputError when one is an error, else 0.
int report(const DiagnosticList& diagnostics);

// Prints `path: error: message`; kInputError.
int fail(const std::string& path, const std::string& message);

// Prints `storey COMMAND: error: message` (a wrong command line); kInputError.
int usage_error(const std::string& command, const std::string& message);

// kInputError, the reason printed, when writing `output` would destroy one of `inputs` (the
// same file, or an input inside a directory output); 0 when it destroys none. Every command
// checks its outputs so before it writes.
int refuse_destroying_inputs(const std::filesystem::path& output, OutputKind kind,
                             const std::vector<std::filesystem::path>& inputs);
// A CLI11 check for seeds: a whole number of decimal digits from 0 to 2^64 - 1 (CLI11 itself
// read -1 and 1e23 as 2^64 - 1 and said nothing).
CLI::Validator seed_check();
// An image as a PNG file, written whole or not at all.
bool write_png(const std::filesystem::path& file, const cv::Mat& image, std::string* why);

// Loads and compiles a script, with a progress bar on a terminal. The bar is gone (its line
// cleared) when this returns, before any diagnostic is printed. `inputs`, when given, receives
// the files the scene was made from (script::input_files).
std::optional<script::GltfAsset> compile_script(
    const std::string& input, const CompileConfig& config, DiagnosticList& diagnostics,
    std::vector<std::filesystem::path>* inputs = nullptr);

// The stairs and ramps model: the built-in one, or the file `path` (--classifier); nullopt,
// the error printed, when that file is no model.
std::optional<semantics::GroundClassifier> ground_classifier(const std::string& path);

}  // namespace storey::cli
