// studio: starts the local web studio, the program anthesis-studio built beside this one (it
// carries the HTTP server and the front end; the command line tool stays free of both).
#include <unistd.h>

#include <filesystem>

#include "cli.h"
#include "core/error.h"

namespace anthesis::cli {

namespace {

int run_studio(const std::vector<std::string>& args) {
  namespace fs = std::filesystem;
  std::error_code ec;
  const fs::path self = fs::canonical("/proc/self/exe", ec);
  const fs::path studio = (ec ? fs::path(".") : self.parent_path()) / "anthesis-studio";
  if (!fs::is_regular_file(studio, ec))
    throw IoError("the studio is not installed beside this program (no " + studio.string() + "): build it with `make build`");
  std::vector<std::string> words = {studio.string()};
  words.insert(words.end(), args.begin(), args.end());
  std::vector<char*> argv;
  for (std::string& w : words) argv.push_back(w.data());
  argv.push_back(nullptr);
  execv(studio.c_str(), argv.data());
  throw IoError("cannot start " + studio.string());
}

}  // namespace

void add_studio_command(CLI::App& app, Commands& out) {
  auto* s = app.add_subcommand("studio", "Open the local web studio: `anthesis studio [--port 8080] [--data DIR]...` "
                                         "(`anthesis studio --help` lists its options)");
  s->prefix_command();  // every word after "studio" is the studio's own
  s->set_help_flag();
  out.push_back({s, [s] { return run_studio(s->remaining()); }});
}

}  // namespace anthesis::cli
