#pragma once
/// `anthesis studio`: a local web studio. The server binds 127.0.0.1 unless --host names another
/// address, serves the bundled front end and a JSON/binary HTTP API (meshes as GLB), streams the
/// progress of long work as server-sent events, and reads files only inside its data folders.
#include <cstddef>
#include <memory>
#include <string>
#include <vector>

namespace anthesis::studio {

struct StudioOptions {
  std::string host = "127.0.0.1";
  int port = 8080;                ///< 0: any free port
  std::vector<std::string> data;  ///< folders the studio may read
  std::string work;               ///< its upload area; "" a fresh folder in the temporary directory
  std::string web;                ///< the bundled front end; "" the one built beside the binary
  size_t max_body = size_t{64} << 20;  ///< bytes a request body may hold
  int max_jobs = 2;               ///< long jobs running at once
  int max_garden = 2000;          ///< flowers a garden request may ask for
};

/// True for 127.0.0.0/8, ::1 and "localhost".
bool is_loopback(const std::string& host);

class Studio {
 public:
  /// Throws InputError on options that cannot serve (no front end, a data folder missing).
  explicit Studio(StudioOptions opt);
  ~Studio();
  Studio(const Studio&) = delete;
  Studio& operator=(const Studio&) = delete;

  /// Binds the port and returns it (the one chosen, for port 0); throws IoError when it cannot.
  int bind();
  /// Serves until stop() (from another thread or a signal handler's thread).
  void run();
  void stop();
  std::string url() const;
  const StudioOptions& options() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace anthesis::studio
