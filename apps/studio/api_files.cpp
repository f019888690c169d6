// Files of the data folders: listings, downloads, uploads into the studio's own area, and
// parameter files saved and loaded (checked against the schema).
#include "api.h"
#include "core/error.h"
#include "core/file_io.h"
#include "procedural/params.h"

namespace anthesis::studio {
namespace fs = std::filesystem;
using nlohmann::json;

namespace {

std::string mime_of(const fs::path& p) {
  const std::string e = p.extension().string();
  if (e == ".glb") return "model/gltf-binary";
  if (e == ".gltf" || e == ".json") return "application/json";
  if (e == ".png") return "image/png";
  if (e == ".jpg" || e == ".jpeg") return "image/jpeg";
  if (e == ".stl") return "model/stl";
  if (e == ".3mf") return "model/3mf";
  if (e == ".obj" || e == ".mtl" || e == ".txt" || e == ".csv") return "text/plain";
  return "application/octet-stream";
}

/// The "path" query parameter; 400 when missing.
std::string path_param(const httplib::Request& req) {
  if (!req.has_param("path")) throw Refused(400, "name the file with ?path=FOLDER/...");
  return req.get_param_value("path");
}

/// Writes `bytes` into the upload area as `name` (temporary file, then rename).
std::string save_upload(Context& ctx, const std::string& name, const std::string& bytes) {
  const fs::path p = ctx.files.upload_path(name);
  core::write_file_atomic(p.string(), std::string_view(bytes));
  return "uploads/" + p.filename().string();
}

}  // namespace

void add_file_routes(httplib::Server& server, Context& ctx) {
  server.Get("/api/files", [&ctx](const httplib::Request& req, httplib::Response& res) {
    const std::string path = req.has_param("path") ? req.get_param_value("path") : "";
    json list = json::array();
    for (const FileEntry& e : ctx.files.list(path)) list.push_back({{"name", e.name}, {"folder", e.folder}, {"bytes", e.bytes}});
    send_json(res, {{"path", path}, {"entries", list}});
  });

  server.Get("/api/files/raw", [&ctx](const httplib::Request& req, httplib::Response& res) {
    const fs::path p = ctx.files.resolve(path_param(req));
    std::error_code ec;
    if (!fs::is_regular_file(p, ec)) throw Refused(400, path_param(req).substr(0, 200) + ": not a file");
    constexpr uint64_t kMax = uint64_t{1} << 30;
    if (fs::file_size(p, ec) > kMax) throw Refused(413, path_param(req).substr(0, 200) + ": larger than the 1 GiB the studio serves");
    send_bytes(res, core::read_file(p.string(), kMax), mime_of(p), p.filename().string());
  });

  server.Post("/api/files/upload", [&ctx](const httplib::Request& req, httplib::Response& res) {
    if (!req.has_param("name")) throw Refused(400, "name the upload with ?name=FILE");
    send_json(res, {{"path", save_upload(ctx, req.get_param_value("name"), req.body)}, {"bytes", req.body.size()}}, 201);
  });

  // A parameter file: checked by the schema before it is written or handed back.
  server.Post("/api/params/save", [&ctx](const httplib::Request& req, httplib::Response& res) {
    if (!req.has_param("name")) throw Refused(400, "name the parameter file with ?name=FILE.json");
    std::string name = req.get_param_value("name");
    if (core::file_extension(name) != "json") name += ".json";
    procedural::ParamSet p;
    p.merge_json(req.body, "the parameters");
    send_json(res, {{"path", save_upload(ctx, name, p.to_json(true))}}, 201);
  });

  server.Get("/api/params/load", [&ctx](const httplib::Request& req, httplib::Response& res) {
    const std::string path = path_param(req);
    const fs::path p = ctx.files.resolve(path);
    procedural::ParamSet set;
    const std::vector<uint8_t> bytes = core::read_file(p.string(), uint64_t{16} << 20);
    set.merge_json(std::string(bytes.begin(), bytes.end()), path);
    send_json(res, {{"path", path}, {"params", json::parse(set.to_json(true))}});
  });
}

}  // namespace anthesis::studio
