// anthesis-studio (also run as `anthesis studio`): the local web studio's server.
#include <CLI/CLI.hpp>
#include <csignal>
#include <cstdio>
#include <iostream>
#include <thread>

#include "core/error.h"
#include "server.h"

int main(int argc, char** argv) {
  using namespace anthesis;
  CLI::App app{"Anthesis studio: make and edit flowers in the browser (a local server).", "anthesis studio"};
  app.option_defaults()->always_capture_default();
  studio::StudioOptions opt;
  std::string host;
  app.add_option("--port", opt.port, "Port to serve on; 0 takes any free port")->check(CLI::Range(0, 65535));
  app.add_option("--host", host,
                 "Address to bind; the studio binds 127.0.0.1 unless this names another (it has no login: only "
                 "name an address on a network you trust)");
  app.add_option("--data", opt.data, "A folder the studio may read (repeat for more); nothing outside them is served")
      ->check(CLI::ExistingDirectory);
  app.add_option("--work", opt.work, "The studio's own folder for uploads and exports (default: a new temporary folder)");
  app.add_option("--web", opt.web, "The bundled front end (default: the one built beside this binary)");
  app.add_option("--max-body", opt.max_body, "Bytes a request may carry")->check(CLI::Range(size_t{1024}, size_t{1} << 32));
  app.add_option("--max-jobs", opt.max_jobs, "Long jobs (solids) running at once")->check(CLI::Range(1, 16));
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? 0 : 2;
  }
  if (!host.empty()) opt.host = host;
  // Ctrl-C and SIGTERM end the server cleanly: a thread waits for them (no work in a handler).
  sigset_t stop_signals;
  sigemptyset(&stop_signals);
  sigaddset(&stop_signals, SIGINT);
  sigaddset(&stop_signals, SIGTERM);
  pthread_sigmask(SIG_BLOCK, &stop_signals, nullptr);
  try {
    studio::Studio s(opt);
    s.bind();
    if (!studio::is_loopback(opt.host))
      std::fprintf(stderr, "anthesis studio: warning: listening on %s as --host asks: anyone who can reach this address can use "
                   "the studio and read its data folders\n", opt.host.c_str());
    std::printf("Anthesis studio: open %s in a browser (Ctrl-C to stop)\n", s.url().c_str());
    for (const std::string& d : opt.data) std::printf("  data folder: %s\n", d.c_str());
    std::printf("  uploads and exports: %s\n", s.options().work.c_str());
    std::fflush(stdout);
    std::thread waiter([&s, stop_signals] {
      int sig = 0;
      sigwait(&stop_signals, &sig);
      s.stop();
    });
    s.run();
    pthread_kill(waiter.native_handle(), SIGTERM);
    waiter.join();
  } catch (const InputError& e) {
    std::cerr << "anthesis studio: error: " << e.what() << "\n";
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "anthesis studio: error: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
