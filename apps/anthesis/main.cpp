// anthesis: the command-line tool. Each command group registers its subcommands (one file a
// group); this file parses the line, runs the one given and turns errors into one line.
#include <iostream>

#include "cli.h"
#include "core/error.h"
#include "core/progress.h"

namespace {
int fail(const std::string& msg) {
  std::cerr << "anthesis: error: " << msg << "\n";
  return 1;
}
}  // namespace

int main(int argc, char** argv) {
  using namespace anthesis;
  CLI::App app{"Anthesis: 3D flowers, made, reconstructed, written out.", "anthesis"};
  app.set_version_flag("--version", std::string("anthesis ") + ANTHESIS_VERSION);
  app.require_subcommand(1);
  cli::Commands commands;
  cli::add_procedural_commands(app, commands);
  cli::add_model_commands(app, commands);
  cli::add_structure_commands(app, commands);
  cli::add_volume_commands(app, commands);
  cli::add_synth_commands(app, commands);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& err) {
    return app.exit(err);
  }
  try {
    for (const cli::Command& c : commands)
      if (c.app->parsed()) return c.run();
  } catch (const InputError& err) {
    return fail(err.what());
  } catch (const FormatError& err) {
    return fail(err.what());
  } catch (const IoError& err) {
    return fail(err.what());
  } catch (const core::Cancelled&) {
    return fail("cancelled");
  } catch (const std::exception& err) {
    return fail(std::string("internal: ") + err.what());
  }
  return 1;
}
