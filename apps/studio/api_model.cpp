// The procedural panel's routes: the parameter schema and presets, a flower or its bloom as
// GLB, exports into the upload area, preset thumbnails, gardens, and the solid as a job.
#include <algorithm>
#include <cctype>
#include <chrono>
#include <cstdio>
#include <filesystem>

#include "api.h"
#include "core/check.h"
#include "core/error.h"
#include "core/file_io.h"
#include "core/image.h"
#include "io/frame.h"
#include "io/gltf.h"
#include "io/mesh_io.h"
#include "io/threemf.h"
#include "procedural/assembly.h"
#include "procedural/garden.h"
#include "procedural/params.h"
#include "procedural/presets.h"
#include "render/render.h"
#include "solid/labels.h"
#include "solid/solid.h"

namespace anthesis::studio {
namespace fs = std::filesystem;
using nlohmann::json;

namespace {

/// A request's flower: {"preset": NAME (optional), "params": {...}, "seed": N, "open": x}.
struct FlowerRequest {
  procedural::ParamSet params;
  uint64_t seed = 1;
  double open = -1.0;
};

FlowerRequest flower_request(const json& j) {
  FlowerRequest r;
  const std::string preset = string_field(j, "preset", "");
  if (!preset.empty()) r.params = procedural::preset_params(preset);
  if (j.contains("params")) {
    if (!j["params"].is_object()) throw InputError("'params' must be an object of parameter values");
    r.params.merge_json(j["params"].dump(), "params");
  }
  r.seed = static_cast<uint64_t>(number_field(j, "seed", 1, 0, 4294967295.0));
  r.open = number_field(j, "open", -1.0, -1.0, 1.0);
  return r;
}

double ms_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}

/// The plant as GLB, with its counts in headers the front end shows.
void send_plant(httplib::Response& res, const flower::Plant& plant, double ms, PngCache& png) {
  const auto t0 = std::chrono::steady_clock::now();
  io::GltfWriteOptions wo;
  wo.encode_png = [&png](const core::Image& image) { return png.encode(image); };
  std::vector<uint8_t> glb = io::gltf_bytes(plant, wo);
  res.set_header("X-Anthesis-Triangles", std::to_string(plant.triangle_count()));
  res.set_header("X-Anthesis-Organs", std::to_string(plant.organs.size()));
  res.set_header("X-Anthesis-Server-Ms", core::format_rounded(ms + ms_since(t0), 3));
  send_bytes(res, std::move(glb), "model/gltf-binary");
}

/// A file name for the upload area: letters, digits, '-', '_' and '.', at most 80.
std::string clean_name(const std::string& name, const std::string& fallback) {
  std::string out;
  for (const char c : name)
    if (std::isalnum(static_cast<unsigned char>(c)) || c == '-' || c == '_') out += c;
  if (out.empty()) out = fallback;
  return out.substr(0, 80);
}

json schema_groups() {
  const json all = json::parse(procedural::schema_json());
  json groups = json::array();
  for (const procedural::ParamGroup& g : procedural::parameter_groups()) {
    json params = json::array();
    for (const json& p : all)
      if (p["name"].get<std::string>().rfind(g.name + ".", 0) == 0) params.push_back(p);
    groups.push_back({{"name", g.name}, {"meaning", g.meaning}, {"source", g.source}, {"params", params}});
  }
  return groups;
}

/// The solid of a flower request in the print frame (mm, +Z up, on the bed), as 3MF with one
/// colour per organ kind or as STL.
JobOutput solid_job(const FlowerRequest& r, solid::SolidOptions opt, const std::string& format, const fs::path& save_as,
                    const core::ProgressFn& progress) {
  const flower::Plant plant = procedural::generate_flower(r.params, r.seed, {r.open});
  opt.progress = progress;
  const solid::SolidResult s = solid::make_solid(plant, opt);
  if (!s.ok()) throw FormatError("solid: " + s.failure);
  const core::TriangleMesh out = io::mm_to_print_frame(s.mesh, io::Up::Z);
  JobOutput o;
  if (format == "3mf") {
    o.bytes = io::threemf_bytes(out, "flower", io::organ_materials(plant, solid::triangle_organs(plant, s.mesh, opt.scale)));
    o.mime = "model/3mf";
  } else {
    const fs::path tmp = save_as.string() + ".part.stl";
    io::write_stl(out, tmp.string());
    o.bytes = core::read_file(tmp.string());
    fs::remove(tmp);
    o.mime = "model/stl";
  }
  core::write_file_atomic(save_as.string(), o.bytes);
  o.filename = save_as.filename().string();
  const core::Vec3 e = out.bounds().extent();
  char size[96];
  std::snprintf(size, sizeof size, "%.1f x %.1f x %.1f mm", e.x(), e.y(), e.z());
  o.summary = "one solid of " + std::to_string(out.triangle_count()) + " triangles, " + size + " (" + s.method + "), saved as uploads/" +
              o.filename;
  return o;
}

void add_output_routes(httplib::Server& server, Context& ctx);

}  // namespace

void add_model_routes(httplib::Server& server, Context& ctx) {
  server.Get("/api/info", [&ctx](const httplib::Request&, httplib::Response& res) {
    json folders = json::array();
    for (const DataFolder& f : ctx.files.folders()) folders.push_back({{"label", f.label}, {"writable", f.writable}});
    send_json(res, {{"name", "Anthesis studio"}, {"version", ANTHESIS_VERSION}, {"folders", folders},
                    {"max_body", ctx.options.max_body}, {"max_garden", ctx.options.max_garden}});
  });

  server.Get("/api/schema", [](const httplib::Request&, httplib::Response& res) {
    static const json schema = {{"groups", schema_groups()},
                                {"note", "Lengths in 'scene' units: a length of 1 is flower.scale metres."}};
    send_json(res, schema);
  });

  server.Get("/api/presets", [](const httplib::Request&, httplib::Response& res) {
    json list = json::array();
    for (const procedural::Preset& p : procedural::presets()) list.push_back({{"name", p.name}, {"description", p.description}});
    send_json(res, list);
  });

  server.Get(R"(/api/presets/([a-z0-9-]{1,40}))", [](const httplib::Request& req, httplib::Response& res) {
    const procedural::ParamSet p = procedural::preset_params(req.matches[1]);
    send_json(res, {{"name", req.matches[1]}, {"params", json::parse(p.to_json())}});
  });

  server.Get(R"(/api/presets/([a-z0-9-]{1,40})/thumbnail\.png)", [&ctx](const httplib::Request& req, httplib::Response& res) {
    const std::string name = req.matches[1];
    {
      std::lock_guard<std::mutex> lock(ctx.thumbnails.mutex);
      const auto it = ctx.thumbnails.png.find(name);
      if (it != ctx.thumbnails.png.end()) return send_bytes(res, it->second, "image/png");
    }
    const flower::Plant plant = procedural::generate_flower(procedural::preset_params(name));
    render::RenderOptions ro;
    ro.width = ro.height = 192;
    ro.frame_flowers = true;
    ro.elevation = 40.0;
    ro.ao_samples = 8;
    ro.shadow_samples = 2;
    ro.background = core::Vec4(0.81, 0.84, 0.81, 1.0);
    std::vector<uint8_t> png = core::encode_png(render::render_plant(plant, ro));
    {
      std::lock_guard<std::mutex> lock(ctx.thumbnails.mutex);
      ctx.thumbnails.png[name] = png;
    }
    send_bytes(res, std::move(png), "image/png");
  });

  server.Post("/api/flower", [&ctx](const httplib::Request& req, httplib::Response& res) {
    const auto t0 = std::chrono::steady_clock::now();
    const FlowerRequest r = flower_request(body_object(req));
    const flower::Plant plant = procedural::generate_flower(r.params, r.seed, {r.open});
    send_plant(res, plant, ms_since(t0), ctx.png);
  });

  server.Post("/api/bloom", [&ctx](const httplib::Request& req, httplib::Response& res) {
    const auto t0 = std::chrono::steady_clock::now();
    const json j = body_object(req);
    const FlowerRequest r = flower_request(j);
    procedural::BloomOptions bo;
    bo.frames = int_field(j, "frames", 0, 0, 100);
    send_plant(res, procedural::generate_bloom(r.params, r.seed, bo), ms_since(t0), ctx.png);
  });

  add_output_routes(server, ctx);
}

namespace {

// Exports, gardens and solids: what leaves the studio as files.
void add_output_routes(httplib::Server& server, Context& ctx) {
  // The flower written into the upload area as FORMAT (glb, gltf, obj with its MTL and
  // textures, stl in mm +Z up, ply); the answer names the files, for download from there.
  server.Post("/api/export", [&ctx](const httplib::Request& req, httplib::Response& res) {
    const json j = body_object(req);
    const std::string format = string_field(j, "format", "glb");
    if (format != "glb" && format != "gltf" && format != "obj" && format != "stl" && format != "ply")
      throw InputError("'format' must be glb, gltf, obj, stl or ply (3mf is the solid: POST /api/jobs/solid)");
    const FlowerRequest r = flower_request(j);
    const std::string name = clean_name(string_field(j, "name", "flower"), "flower");
    const flower::Plant plant = procedural::generate_flower(r.params, r.seed, {r.open});
    const fs::path path = ctx.files.upload_path(name + "." + format);
    io::write_plant(plant, path.string());
    json files = json::array();
    for (const auto& e : fs::directory_iterator(path.parent_path())) {
      const std::string f = e.path().filename().string();
      if (f == path.filename().string() || (f.rfind(name + "_texture", 0) == 0) || f == name + ".mtl") files.push_back("uploads/" + f);
    }
    send_json(res, {{"files", files}, {"main", "uploads/" + path.filename().string()}, {"bytes", fs::file_size(path)}});
  });

  server.Post("/api/garden", [&ctx](const httplib::Request& req, httplib::Response& res) {
    const auto t0 = std::chrono::steady_clock::now();
    const json j = body_object(req);
    procedural::GardenOptions g;
    g.count = int_field(j, "count", 60, 1, ctx.options.max_garden);
    g.seed = static_cast<uint64_t>(number_field(j, "seed", 1, 0, 4294967295.0));
    g.variants = int_field(j, "variants", 3, 1, 12);
    if (j.contains("presets")) {
      if (!j["presets"].is_array() || j["presets"].empty() || j["presets"].size() > 16)
        throw InputError("'presets' must be a list of 1 to 16 preset names");
      g.presets.clear();
      for (const json& p : j["presets"]) {
        if (!p.is_string()) throw InputError("'presets' must hold preset names");
        (void)procedural::preset_params(p.get<std::string>());  // names the unknown one
        g.presets.push_back(p.get<std::string>());
      }
    }
    const flower::Scene scene = procedural::make_garden(g);
    // A node an instance: the viewer instances them itself (and names each flower).
    std::vector<uint8_t> glb = io::scene_gltf_bytes(scene, true, false);
    const auto flowers = std::count_if(scene.instances.begin(), scene.instances.end(), [](const auto& i) { return i.name != "ground"; });
    res.set_header("X-Anthesis-Flowers", std::to_string(flowers));
    res.set_header("X-Anthesis-Instances", std::to_string(scene.instances.size()));
    res.set_header("X-Anthesis-Prototypes", std::to_string(scene.prototypes.size()));
    res.set_header("X-Anthesis-Server-Ms", core::format_rounded(ms_since(t0), 3));
    send_bytes(res, std::move(glb), "model/gltf-binary");
  });

  // The solid of a flower (paper 002's one closed solid) as a job: 3MF (colours per organ kind)
  // or STL, millimetres, +Z up on the bed; saved into the upload area as well.
  server.Post("/api/jobs/solid", [&ctx](const httplib::Request& req, httplib::Response& res) {
    const json j = body_object(req);
    const FlowerRequest r = flower_request(j);
    const std::string format = string_field(j, "format", "3mf");
    if (format != "3mf" && format != "stl") throw InputError("'format' of a solid must be 3mf or stl");
    solid::SolidOptions opt;
    opt.scale = number_field(j, "scale", 1.0, 0.01, 100.0);
    opt.min_thickness = number_field(j, "min_thickness", opt.min_thickness, 0.05, 100.0);
    opt.force_volumetric = j.value("volumetric", false);
    const fs::path save_as = ctx.files.upload_path(clean_name(string_field(j, "name", "flower-solid"), "flower-solid") + "." + format);
    const std::string id = ctx.jobs.start("solid", [r, opt, format, save_as](const core::ProgressFn& progress) {
      return solid_job(r, opt, format, save_as, progress);
    });
    if (id.empty()) return send_error(res, 429, "the studio is busy with other long jobs; cancel one or wait");
    send_json(res, {{"id", id}}, 202);
  });
}

}  // namespace

}  // namespace anthesis::studio
