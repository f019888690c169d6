// anthesis: the command-line tool. Each command group registers its subcommands (one file a
// group); this file parses the line, runs the one given and turns errors into one line.
#include <tbb/global_control.h>

#include <cstdlib>
#include <iostream>
#include <memory>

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
  // Every --help shows each option's default; subcommands inherit this.
  app.option_defaults()->always_capture_default();
  // Every output is the same bytes at any thread count (tests/test_threads), so this only
  // bounds how many cores a run takes: a cluster job passes its allocation.
  int threads = 0;
  if (const char* env = std::getenv("ANTHESIS_THREADS")) threads = std::atoi(env);
  app.add_option("--threads", threads, "Worker threads, 0 = every core (also ANTHESIS_THREADS)")
      ->check(CLI::Range(0, 1024));
  cli::Commands commands;
  cli::add_procedural_commands(app, commands);
  cli::add_model_commands(app, commands);
  cli::add_measure_commands(app, commands);
  cli::add_structure_commands(app, commands);
  cli::add_volume_commands(app, commands);
  cli::add_synth_commands(app, commands);
  cli::add_ct_commands(app, commands);
  cli::add_photo_commands(app, commands);
  cli::add_studio_command(app, commands);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& err) {
    // --help and --version exit 0; a wrong option or value is a usage error: 2, as for any tool.
    return app.exit(err) == 0 ? 0 : 2;
  }
  if (threads < 0 || threads > 1024) return fail("ANTHESIS_THREADS must be 0-1024, got " + std::to_string(threads));
  std::unique_ptr<tbb::global_control> limit;
  if (threads > 0)
    limit = std::make_unique<tbb::global_control>(tbb::global_control::max_allowed_parallelism, static_cast<size_t>(threads));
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
