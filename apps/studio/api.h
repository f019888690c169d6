#pragma once
/// What the studio's routes share: the server's state and the helpers that read a request and
/// write an answer. Each api_*.cpp adds one panel's routes.
// Eigen before httplib: httplib includes <resolv.h>, whose `_res` macro breaks Eigen's product
// kernels (a parameter of that name) when they are parsed after it.
#include "core/image.h"  // NOLINT(build/include_order)

#include <httplib.h>

#include <map>
#include <mutex>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "data_folders.h"
#include "jobs.h"
#include "server.h"

namespace anthesis::studio {

/// Renders kept for the session (the gallery's thumbnails), by name.
struct Thumbnails {
  std::mutex mutex;
  std::map<std::string, std::vector<uint8_t>> png;
};

/// The PNG bytes of textures encoded before, by their pixels: while a slider moves, most
/// textures do not change, and encoding them is most of a preview's time.
class PngCache {
 public:
  std::vector<uint8_t> encode(const core::Image& image);

 private:
  std::mutex mutex_;
  std::map<uint64_t, std::vector<uint8_t>> png_;
  std::vector<uint64_t> order_;  ///< oldest first; at most 64 kept
};

struct Context {
  const StudioOptions& options;
  DataFolders& files;
  Jobs& jobs;
  Thumbnails& thumbnails;
  PngCache& png;
};

/// The body as JSON (an object); throws InputError naming what is wrong.
nlohmann::json body_object(const httplib::Request& req);
/// A field of an object as a number/integer/string in a range, or its default when absent;
/// throws InputError naming the field.
double number_field(const nlohmann::json& j, const char* key, double def, double lo, double hi);
int int_field(const nlohmann::json& j, const char* key, int def, int lo, int hi);
std::string string_field(const nlohmann::json& j, const char* key, const std::string& def);

void send_json(httplib::Response& res, const nlohmann::json& j, int status = 200);
void send_error(httplib::Response& res, int status, const std::string& message);
void send_bytes(httplib::Response& res, std::vector<uint8_t> bytes, const std::string& mime, const std::string& filename = "");

void add_model_routes(httplib::Server& server, Context& ctx);
void add_structure_routes(httplib::Server& server, Context& ctx);
void add_file_routes(httplib::Server& server, Context& ctx);
void add_job_routes(httplib::Server& server, Context& ctx);
void add_ct_routes(httplib::Server& server, Context& ctx);
void add_photo_routes(httplib::Server& server, Context& ctx);

}  // namespace anthesis::studio
