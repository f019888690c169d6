#include "server.h"

#include <arpa/inet.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <random>

#include "api.h"
#include "core/error.h"

namespace anthesis::studio {
namespace fs = std::filesystem;

bool is_loopback(const std::string& host) {
  if (host == "localhost" || host == "::1") return true;
  in_addr a{};
  if (inet_pton(AF_INET, host.c_str(), &a) == 1) return (ntohl(a.s_addr) >> 24) == 127;
  return false;
}

namespace {

/// The front end built beside the binary: <bin>/../web.
std::string default_web() {
  std::error_code ec;
  const fs::path exe = fs::canonical("/proc/self/exe", ec);
  return ec ? std::string("web") : (exe.parent_path().parent_path() / "web").string();
}

std::string fresh_work_folder() {
  std::random_device rd;
  const fs::path p = fs::temp_directory_path() / ("anthesis-studio-" + std::to_string(getpid()) + "-" + std::to_string(rd() % 100000));
  return p.string();
}

/// The status and message an exception from a route becomes.
void answer_exception(httplib::Response& res, std::exception_ptr ep) {
  try {
    std::rethrow_exception(ep);
  } catch (const Refused& e) {
    send_error(res, e.status(), e.what());
  } catch (const InputError& e) {
    send_error(res, 400, e.what());
  } catch (const FormatError& e) {
    send_error(res, 400, e.what());
  } catch (const nlohmann::json::exception& e) {
    send_error(res, 400, std::string("malformed request: ") + e.what());
  } catch (const std::bad_alloc&) {
    send_error(res, 503, "out of memory for this request");
  } catch (const std::exception& e) {
    send_error(res, 500, std::string("internal: ") + e.what());
  } catch (...) {
    send_error(res, 500, "internal error");
  }
}

}  // namespace

struct Studio::Impl {
  StudioOptions opt;
  DataFolders files;
  Jobs jobs;
  Thumbnails thumbnails;
  PngCache png;
  Context ctx;
  httplib::Server server;
  int port = 0;

  explicit Impl(StudioOptions o)
      : opt(std::move(o)), files(opt.data, opt.work), jobs(opt.max_jobs), ctx{opt, files, jobs, thumbnails, png} {}
};

Studio::Studio(StudioOptions opt) {
  if (opt.web.empty()) opt.web = default_web();
  if (!fs::is_regular_file(fs::path(opt.web) / "index.html"))
    throw InputError("the studio's front end is not in " + opt.web + " (no index.html): build it with `make build`, or pass --web DIR");
  if (opt.work.empty()) opt.work = fresh_work_folder();
  if (opt.port < 0 || opt.port > 65535) throw InputError("--port must be in [0, 65535], got " + std::to_string(opt.port));
  if (opt.max_body < 1024) throw InputError("--max-body must be at least 1024 bytes");
  try {
    impl_ = std::make_unique<Impl>(std::move(opt));
  } catch (const std::invalid_argument& e) {
    throw InputError(e.what());
  }
  httplib::Server& s = impl_->server;
  s.set_payload_max_length(impl_->opt.max_body);
  s.set_read_timeout(10, 0);
  s.set_write_timeout(30, 0);
  s.set_keep_alive_max_count(1000);
  s.set_tcp_nodelay(true);  // a preview is one small response: no waiting on Nagle and delayed ACKs
  s.set_exception_handler([](const httplib::Request&, httplib::Response& res, std::exception_ptr ep) { answer_exception(res, ep); });
  s.set_error_handler([](const httplib::Request& req, httplib::Response& res) {
    // httplib's own refusals (413 too large, 400 malformed, 404 no route) get a JSON body too.
    if (!res.body.empty()) return;
    const std::string what = res.status == 413 ? "the request body is larger than the studio accepts (--max-body)"
                             : res.status == 404 ? "no such route or file: " + req.path.substr(0, 200)
                                                 : "the request was refused";
    send_error(res, res.status, what);
  });
  // No page of the studio may be framed or sniffed; the API answers only its own origin.
  s.set_default_headers({{"X-Content-Type-Options", "nosniff"}, {"X-Frame-Options", "DENY"},
                         {"Cache-Control", "no-store"}});
  s.set_file_extension_and_mimetype_mapping("mjs", "text/javascript");
  add_model_routes(s, impl_->ctx);
  add_structure_routes(s, impl_->ctx);
  add_file_routes(s, impl_->ctx);
  add_job_routes(s, impl_->ctx);
  add_ct_routes(s, impl_->ctx);
  add_photo_routes(s, impl_->ctx);
  if (!s.set_mount_point("/", impl_->opt.web)) throw InputError("cannot serve the front end from " + impl_->opt.web);
}

Studio::~Studio() { stop(); }

int Studio::bind() {
  httplib::Server& s = impl_->server;
  const std::string& host = impl_->opt.host;
  if (impl_->opt.port == 0) {
    impl_->port = s.bind_to_any_port(host);
    if (impl_->port <= 0) throw IoError("cannot bind " + host + " to any port");
  } else {
    if (!s.bind_to_port(host, impl_->opt.port))
      throw IoError("cannot bind " + host + ":" + std::to_string(impl_->opt.port) + " (in use? pass --port N, or --port 0 for any free one)");
    impl_->port = impl_->opt.port;
  }
  return impl_->port;
}

void Studio::run() { impl_->server.listen_after_bind(); }

void Studio::stop() {
  if (impl_) impl_->server.stop();
}

std::string Studio::url() const {
  const std::string& h = impl_->opt.host;
  const std::string shown = h == "0.0.0.0" ? "127.0.0.1" : (h.find(':') != std::string::npos ? "[" + h + "]" : h);
  return "http://" + shown + ":" + std::to_string(impl_->port) + "/";
}

const StudioOptions& Studio::options() const { return impl_->opt; }

// ---- helpers shared by the routes

std::vector<uint8_t> PngCache::encode(const core::Image& image) {
  // FNV-1a over the size and pixels: collisions would show a wrong texture, at 2^-64 odds.
  uint64_t h = 1469598103934665603ull;
  const auto mix = [&h](uint8_t b) { h = (h ^ b) * 1099511628211ull; };
  for (const int v : {image.width, image.height})
    for (int k = 0; k < 4; ++k) mix(static_cast<uint8_t>(v >> (8 * k)));
  for (const uint8_t b : image.rgba) mix(b);
  {
    std::lock_guard<std::mutex> lock(mutex_);
    const auto it = png_.find(h);
    if (it != png_.end()) return it->second;
  }
  std::vector<uint8_t> bytes = core::encode_png(image);
  std::lock_guard<std::mutex> lock(mutex_);
  if (png_.emplace(h, bytes).second) order_.push_back(h);
  while (order_.size() > 64) {
    png_.erase(order_.front());
    order_.erase(order_.begin());
  }
  return bytes;
}

nlohmann::json body_object(const httplib::Request& req) {
  if (req.body.empty()) return nlohmann::json::object();
  nlohmann::json j = nlohmann::json::parse(req.body, nullptr, false);
  if (j.is_discarded()) throw InputError("the request body is not JSON");
  if (!j.is_object()) throw InputError("the request body must be a JSON object");
  return j;
}

double number_field(const nlohmann::json& j, const char* key, double def, double lo, double hi) {
  if (!j.contains(key) || j[key].is_null()) return def;
  if (!j[key].is_number()) throw InputError(std::string("'") + key + "' must be a number");
  const double v = j[key].get<double>();
  if (!(v >= lo && v <= hi)) throw InputError(std::string("'") + key + "' = " + std::to_string(v) + " is outside [" + std::to_string(lo) + ", " + std::to_string(hi) + "]");
  return v;
}

int int_field(const nlohmann::json& j, const char* key, int def, int lo, int hi) {
  if (!j.contains(key) || j[key].is_null()) return def;
  if (!j[key].is_number_integer()) throw InputError(std::string("'") + key + "' must be a whole number");
  const int64_t v = j[key].get<int64_t>();
  if (v < lo || v > hi) throw InputError(std::string("'") + key + "' = " + std::to_string(v) + " is outside [" + std::to_string(lo) + ", " + std::to_string(hi) + "]");
  return static_cast<int>(v);
}

std::string string_field(const nlohmann::json& j, const char* key, const std::string& def) {
  if (!j.contains(key) || j[key].is_null()) return def;
  if (!j[key].is_string()) throw InputError(std::string("'") + key + "' must be a string");
  return j[key].get<std::string>();
}

void send_json(httplib::Response& res, const nlohmann::json& j, int status) {
  res.status = status;
  res.set_content(j.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace), "application/json");
}

void send_error(httplib::Response& res, int status, const std::string& message) { send_json(res, {{"error", message}}, status); }

void send_bytes(httplib::Response& res, std::vector<uint8_t> bytes, const std::string& mime, const std::string& filename) {
  res.status = 200;
  res.set_content(reinterpret_cast<const char*>(bytes.data()), bytes.size(), mime);
  if (!filename.empty()) res.set_header("Content-Disposition", "attachment; filename=\"" + filename + "\"");
}

}  // namespace anthesis::studio
