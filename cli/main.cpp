// The `storey` command: one subcommand per stage, each in its file under cli/commands/ (see
// command.hpp); here they are only put together, parsed and the chosen one run.
#include <cstdio>
#include <new>

#include "command.hpp"

namespace {

int run(int argc, char** argv) {
  using namespace storey::cli;
  CLI::App app{
      "storey: robot recordings to multi-level semantic 3D building models (scene scripts, glTF)"};
  app.set_version_flag("--version", std::string("storey ") + STOREY_VERSION);
  app.require_subcommand(1);
  CommandList commands;
  add_compile_commands(app, commands);
  add_fmt_command(app, commands);
  add_export_command(app, commands);
  add_kinds_command(app, commands);
  add_render_command(app, commands);
  add_simulate_command(app, commands);
  add_extract_command(app, commands);
  add_train_commands(app, commands);
  add_map_command(app, commands);
  add_eval_commands(app, commands);
  add_generate_command(app, commands);
  add_plan_command(app, commands);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    // --help and --version end here with status 0; a wrong command line is the user's error.
    return app.exit(e) == 0 ? 0 : kInputError;
  }
  for (const Command& command : commands)
    if (command.parser->parsed()) return command.run();
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  // Before any thread starts: a SIGINT or SIGTERM then removes every temporary output.
  storey::remove_temporaries_on_signal();
  try {
    return run(argc, argv);
  } catch (const std::bad_alloc&) {
    std::fprintf(stderr, "storey: error: out of memory\n");
  } catch (const std::exception& e) {
    std::fprintf(stderr, "storey: error: %s\n", e.what());
  }
  return 1;
}
