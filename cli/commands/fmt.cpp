// storey fmt: scene scripts in the canonical layout, printed, rewritten (-i) or checked.
#include <cstdio>

#include "../command.hpp"
#include "storey/core/file_io.hpp"
#include "storey/script/format.hpp"

namespace storey::cli {
namespace {

struct FmtArgs {
  std::vector<std::string> inputs;
  bool in_place = false, check = false;
};

int run_fmt(const FmtArgs& args) {
  int status = 0;
  for (const std::string& input : args.inputs) {
    std::string error;
    std::optional<std::string> source = read_file(input, &error);
    if (!source) {
      status = fail(input, error);
      continue;
    }
    DiagnosticList diagnostics;
    std::optional<std::string> formatted = script::format_script(*source, input, diagnostics);
    if (!formatted) {
      status = report(diagnostics);
      continue;
    }
    if (args.check) {
      if (*formatted != *source) {
        std::fprintf(stderr, "%s: not formatted\n", input.c_str());
        if (status == 0) status = 1;
      }
    } else if (args.in_place) {
      if (*formatted != *source && !write_file_atomically(input, *formatted, &error))
        status = fail(input, error);
    } else {
      std::fwrite(formatted->data(), 1, formatted->size(), stdout);
    }
  }
  return status;
}

}  // namespace

void add_fmt_command(CLI::App& app, CommandList& commands) {
  auto args = std::make_shared<FmtArgs>();
  CLI::App* format = app.add_subcommand("fmt", "Print scene scripts in the canonical layout");
  format->add_option("FILE", args->inputs, "scene scripts")->required();
  format->add_flag("-i,--in-place", args->in_place, "rewrite the files instead of printing them");
  format->add_flag("--check", args->check, "print nothing; exit 1 if a file is not formatted");
  commands.push_back({format, [args] { return run_fmt(*args); }});
}

}  // namespace storey::cli
