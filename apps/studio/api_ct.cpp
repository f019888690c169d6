// The CT panel's routes (paper 000), and its auto mode's job: a volume from a data folder opened once and kept, its cross
// sections (axis slices, planes across b1, ellipsoids about the receptacle top) as grey PNG with
// the physical point of every pixel a click needs, and a session fitted as a job whose result is
// the flower as GLB.
#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <list>
#include <memory>
#include <mutex>
#include <optional>

#include "api.h"
#include "core/base64.h"
#include "core/error.h"
#include "core/image.h"
#include "ct/auto_session.h"
#include "ct/reconstruct.h"
#include "flower/session.h"
#include "io/gltf.h"
#include "volume/slice.h"
#include "volume/volume_io.h"

namespace anthesis::studio {
namespace fs = std::filesystem;
using nlohmann::json;

namespace {

/// A volume and its value range, read once.
struct OpenVolume {
  volume::AnyVolume volume;
  volume::Stats stats;
};

/// The volumes opened lately, by canonical path: a 50 M-voxel scan is read (and its range taken)
/// once, not at every slice. At most `kept` are held.
class OpenVolumes {
 public:
  std::shared_ptr<const OpenVolume> get(const fs::path& path) {
    const std::lock_guard<std::mutex> lock(mutex_);
    for (auto it = open_.begin(); it != open_.end(); ++it)
      if (it->first == path) {
        open_.splice(open_.begin(), open_, it);
        return open_.front().second;
      }
    auto v = std::make_shared<OpenVolume>();
    v->volume = volume::read_volume(path.string());
    v->stats = volume::stats(v->volume);
    open_.emplace_front(path, v);
    while (open_.size() > kept) open_.pop_back();
    return v;
  }

 private:
  static constexpr size_t kept = 2;
  std::mutex mutex_;
  std::list<std::pair<fs::path, std::shared_ptr<const OpenVolume>>> open_;
};

/// The fits of the volume being clicked: its preprocessing at the session's threshold and a
/// SessionFitter, which keeps what an edit leaves as it was, so each organ is fitted as it is
/// clicked; and the last fit's labels, which the sections show. One volume at a time: its
/// preprocessing holds a structure tensor a voxel of V_f.
class CtFits {
 public:
  struct Entry {
    std::mutex mutex;  ///< one fit at a time; guards `fitter`
    std::unique_ptr<ct::SessionFitter> fitter;
  };

  /// The entry for the volume at `path` with the session's threshold: the one kept when both
  /// are the same as the last fit's, else a fresh one (preprocessed by its first fit).
  std::shared_ptr<Entry> entry(const fs::path& path, const std::optional<double>& threshold) {
    const std::lock_guard<std::mutex> lock(mutex_);
    if (!entry_ || path_ != path || threshold_ != threshold) {
      entry_ = std::make_shared<Entry>();
      path_ = path, threshold_ = threshold;
      labels_.reset();
    }
    return entry_;
  }

  /// A number for a fit asked for now: a later request's is larger.
  uint64_t ticket() { return ++tickets_; }

  /// The labels of the fit with `ticket` on `entry` (null: that fit failed, so none are shown):
  /// kept while `entry` is the current one and no later fit has given its own.
  void set_labels(const std::shared_ptr<Entry>& entry, uint64_t ticket, std::shared_ptr<const volume::Volume<uint16_t>> labels) {
    const std::lock_guard<std::mutex> lock(mutex_);
    if (entry != entry_ || ticket < labels_ticket_) return;
    labels_ = std::move(labels);
    labels_ticket_ = ticket;
  }

  /// The last fit's labels on the volume at `path`, or null.
  std::shared_ptr<const volume::Volume<uint16_t>> labels(const fs::path& path) {
    const std::lock_guard<std::mutex> lock(mutex_);
    return path == path_ ? labels_ : nullptr;
  }

 private:
  std::mutex mutex_;
  fs::path path_;
  std::optional<double> threshold_;
  std::shared_ptr<Entry> entry_;
  std::shared_ptr<const volume::Volume<uint16_t>> labels_;
  uint64_t labels_ticket_ = 0;
  std::atomic<uint64_t> tickets_{0};
};

/// The fitted organs on a section: each pixel's nearest voxel's label in its organ's colour,
/// half transparent, and clear where no organ is.
core::Image label_overlay(const volume::Section& s, const volume::Volume<uint16_t>& labels) {
  static constexpr uint8_t palette[8][3] = {{230, 80, 60},  {70, 160, 230}, {250, 200, 40}, {90, 200, 110},
                                            {200, 90, 210}, {40, 210, 200}, {250, 140, 40}, {160, 120, 250}};
  core::Image img(s.width, s.height);
  const auto& d = labels.grid.dims;
  for (int y = 0; y < s.height; ++y)
    for (int x = 0; x < s.width; ++x) {
      const core::Vec3 q = labels.grid.index_of(s.point(x, y));
      std::array<int64_t, 3> i{};
      bool inside = true;
      for (int k = 0; k < 3; ++k) {
        if (!(q[k] > -0.5 && q[k] < static_cast<double>(d[static_cast<size_t>(k)]) - 0.5)) inside = false;
        else i[static_cast<size_t>(k)] = static_cast<int64_t>(q[k] + 0.5);
      }
      if (!inside) continue;
      const uint16_t l = labels.data[static_cast<size_t>(i[0] + d[0] * (i[1] + d[1] * i[2]))];
      if (l == 0) continue;
      uint8_t* p = img.pixel(x, y);
      const uint8_t* c = palette[(l - 1) % 8];
      p[0] = c[0], p[1] = c[1], p[2] = c[2], p[3] = 150;
    }
  return img;
}

json vec3_json(const core::Vec3& v) { return json::array({v.x(), v.y(), v.z()}); }

core::Vec3 vec3_field(const json& j, const char* key) {
  if (!j.contains(key) || !j[key].is_array() || j[key].size() != 3)
    throw InputError(std::string("'") + key + "' must be an array of 3 numbers");
  core::Vec3 v;
  for (int k = 0; k < 3; ++k) {
    if (!j[key][static_cast<size_t>(k)].is_number()) throw InputError(std::string("'") + key + "' must be an array of 3 numbers");
    v[k] = j[key][static_cast<size_t>(k)].get<double>();
    if (!std::isfinite(v[k]) || std::abs(v[k]) > 1e7) throw InputError(std::string("'") + key + "' holds a number out of range");
  }
  return v;
}

/// The section a request asks for: {"axis": 0-2, "index": N}, or {"plane": {"center", "right",
/// "down", "width", "height", "pitch"}}, or {"ellipsoid": {"center", "b1", "b2", "radii",
/// "width", "height", "max_polar"}}.
volume::Section section_of(const volume::AnyVolume& v, const json& j) {
  const volume::Grid& g = volume::grid_of(v);
  if (j.contains("plane")) {
    const json& p = j["plane"];
    if (!p.is_object()) throw InputError("'plane' must be an object");
    volume::PlaneSection s;
    s.center = vec3_field(p, "center");
    s.right = vec3_field(p, "right");
    s.down = vec3_field(p, "down");
    if (s.right.norm() < 1e-9 || s.down.norm() < 1e-9) throw InputError("'plane' right and down must not be zero");
    s.right.normalize(), s.down.normalize();
    s.width = int_field(p, "width", 256, 8, 2048);
    s.height = int_field(p, "height", 256, 8, 2048);
    s.pitch = number_field(p, "pitch", g.spacing.minCoeff(), 1e-4, 1e4);
    return volume::plane_section(v, s);
  }
  if (j.contains("ellipsoid")) {
    const json& e = j["ellipsoid"];
    if (!e.is_object()) throw InputError("'ellipsoid' must be an object");
    volume::EllipsoidSection s;
    s.center = vec3_field(e, "center");
    s.b1 = vec3_field(e, "b1");
    s.b2 = vec3_field(e, "b2");
    s.radii = vec3_field(e, "radii");
    if (s.b1.norm() < 1e-9 || s.b2.norm() < 1e-9) throw InputError("'ellipsoid' b1 and b2 must not be zero");
    if (!(s.radii.minCoeff() > 0)) throw InputError("'ellipsoid' radii must be positive");
    s.width = int_field(e, "width", 512, 8, 4096);
    s.height = int_field(e, "height", 128, 8, 2048);
    s.max_polar = number_field(e, "max_polar", 120, 1, 180);
    return volume::ellipsoid_section(v, s);
  }
  const int axis = int_field(j, "axis", 2, 0, 2);
  const int64_t middle = g.dims[static_cast<size_t>(axis)] / 2;
  const int index = int_field(j, "index", static_cast<int>(middle), 0, static_cast<int>(g.dims[static_cast<size_t>(axis)] - 1));
  return volume::axis_slice(v, axis, index);
}

/// The volume's own routes: open, sections (with the fitted organs over them) and points.
void add_section_routes(httplib::Server& server, Context& ctx, const std::shared_ptr<OpenVolumes>& volumes,
                        const std::shared_ptr<CtFits>& fits) {

  // A volume's grid (the physical direction of each index axis too) and range, and the session
  // file beside it, if any (synth ct writes one).
  server.Post("/api/ct/open", [&ctx, volumes](const httplib::Request& req, httplib::Response& res) {
    const json j = body_object(req);
    const std::string path = string_field(j, "path", "");
    const fs::path file = ctx.files.resolve(path);
    const auto v = volumes->get(file);
    const volume::Grid& g = volume::grid_of(v->volume);
    const volume::Stats& st = v->stats;
    json out{{"path", path},
             {"dims", {g.dims[0], g.dims[1], g.dims[2]}},
             {"spacing", vec3_json(g.spacing)},
             {"origin", vec3_json(g.origin)},
             {"direction", {vec3_json(g.direction.col(0)), vec3_json(g.direction.col(1)), vec3_json(g.direction.col(2))}},
             {"type", volume::to_string(volume::type_of(v->volume))},
             {"min", st.min},
             {"max", st.max}};
    const fs::path session = file.parent_path() / "session.json";
    if (fs::exists(session)) {
      const std::string folder = path.substr(0, path.find_last_of('/') == std::string::npos ? 0 : path.find_last_of('/') + 1);
      out["session"] = folder + "session.json";
    }
    send_json(res, out);
  });

  // A cross section as grey PNG (base64) with the physical point (mm) of its corner pixels and
  // the steps a pixel right and down, which place a click on a plane or an axis slice; an
  // ellipsoid's pixels are not a plane's, so each click asks for its point (below).
  server.Post("/api/ct/section", [&ctx, volumes, fits](const httplib::Request& req, httplib::Response& res) {
    const json j = body_object(req);
    const fs::path file = ctx.files.resolve(string_field(j, "path", ""));
    const auto v = volumes->get(file);
    const volume::Section s = section_of(v->volume, j);
    const volume::Stats& st = v->stats;
    const double lo = number_field(j, "low", st.min, -1e12, 1e12), hi = number_field(j, "high", st.max, -1e12, 1e12);
    if (!(hi > lo)) throw InputError("'high' must be above 'low'");
    json out{{"width", s.width}, {"height", s.height}, {"png", core::base64_encode(ctx.png.encode(volume::to_image(s, lo, hi)))}};
    out["origin"] = vec3_json(s.point(0, 0));
    if (s.width > 1) out["right"] = vec3_json(s.point(1, 0) - s.point(0, 0));
    if (s.height > 1) out["down"] = vec3_json(s.point(0, 1) - s.point(0, 0));
    // "labels": the last fit's organs on the same pixels, when the volume has been fitted.
    if (j.contains("labels") && j["labels"].is_boolean() && j["labels"].get<bool>())
      if (const auto labels = fits->labels(file)) out["labels_png"] = core::base64_encode(ctx.png.encode(label_overlay(s, *labels)));
    send_json(res, out);
  });

  // The physical point of a pixel of a section (any kind), for a click.
  server.Post("/api/ct/point", [&ctx, volumes](const httplib::Request& req, httplib::Response& res) {
    const json j = body_object(req);
    const auto v = volumes->get(ctx.files.resolve(string_field(j, "path", "")));
    const volume::Section s = section_of(v->volume, j);
    const int x = int_field(j, "x", 0, 0, s.width - 1), y = int_field(j, "y", 0, 0, s.height - 1);
    send_json(res, {{"point", vec3_json(s.point(x, y))}, {"value", s.value(x, y)}});
  });

}

/// The fits as jobs: a session (kept between fits), and the auto mode.
void add_job_routes(httplib::Server& server, Context& ctx, const std::shared_ptr<OpenVolumes>& volumes,
                    const std::shared_ptr<CtFits>& fits) {
  // A session fitted on a volume (ct fit) as a job; its result is the flower as GLB. The volume's
  // fits are kept, so a session edited since the last fit has only what changed fitted again.
  server.Post("/api/jobs/ct-fit", [&ctx, volumes, fits](const httplib::Request& req, httplib::Response& res) {
    const json j = body_object(req);
    const fs::path file = ctx.files.resolve(string_field(j, "path", ""));
    const auto v = volumes->get(file);
    if (!j.contains("session") || !j["session"].is_object()) throw InputError("'session' must be an anthesis-ct-session object");
    const flower::CtSession session = flower::ct_session_from_json(j["session"].dump());
    const auto entry = fits->entry(file, session.threshold);
    const uint64_t ticket = fits->ticket();
    const std::string id = ctx.jobs.start("ct-fit", [v, session, entry, fits, ticket](const core::ProgressFn& progress) {
      const std::lock_guard<std::mutex> lock(entry->mutex);
      const core::Progress p(progress);
      ct::RefitCounts counts;
      ct::Reconstruction r;
      try {
        if (!entry->fitter) {
          ct::PreprocessOptions po;
          po.input_threshold = session.threshold;  // the volume's own units
          po.progress = p.sub(0.0, 0.6).callback();
          entry->fitter = std::make_unique<ct::SessionFitter>(std::make_shared<const ct::Preprocessed>(ct::preprocess(v->volume, po)));
        }
        r = entry->fitter->fit(session, &counts, p.sub(0.6, 1.0).callback());
      } catch (...) {
        fits->set_labels(entry, ticket, nullptr);  // a failed fit takes the labels off the sections
        throw;
      }
      fits->set_labels(entry, ticket, std::make_shared<const volume::Volume<uint16_t>>(std::move(r.labels)));
      JobOutput o;
      o.bytes = io::gltf_bytes(r.plant);
      o.mime = "model/gltf-binary";
      o.filename = "ct-fit.glb";
      o.summary = std::to_string(r.organs.size()) + (r.organs.size() == 1 ? " organ" : " organs") + " (" + std::to_string(counts.fitted) +
                  " fitted now, " + std::to_string(counts.kept) + " kept)";
      for (const std::string& n : r.notes) o.summary += "; " + n;
      return o;
    });
    if (id.empty()) return send_error(res, 429, "too many jobs are running; wait for one to finish");
    send_json(res, {{"id", id}}, 202);
  });

  // The auto mode (ct auto) as a job: its result is JSON with the session found (for the panel
  // to show and the user to correct), each organ's confidence, the notes, and the fitted flower
  // as base64 GLB.
  server.Post("/api/jobs/ct-auto", [&ctx, volumes](const httplib::Request& req, httplib::Response& res) {
    const json j = body_object(req);
    const std::string path = string_field(j, "path", "");
    const auto v = volumes->get(ctx.files.resolve(path));
    const std::string id = ctx.jobs.start("ct-auto", [v, path](const core::ProgressFn& progress) {
      const core::Progress p(progress);
      ct::PreprocessOptions po;
      po.background_sigmas = ct::AutoOptions{}.background_sigmas;
      po.progress = p.sub(0.0, 0.4).callback();
      const ct::Preprocessed pre = ct::preprocess(v->volume, po);
      ct::AutoSession found = ct::auto_session(pre);
      found.session.volume = fs::path(path).filename().string();
      p.report(0.5);
      ct::FitOptions opt;
      opt.progress = p.sub(0.5, 1.0).callback();
      opt.skip_failed = true;
      const ct::Reconstruction r = ct::reconstruct(pre, found.session, opt);
      json organs = json::array();
      for (const ct::AutoOrgan& o : found.organs)
        organs.push_back({{"name", o.name}, {"kind", std::string(flower::organ_kind_name(o.kind))}, {"confidence", o.confidence}, {"basis", o.basis}});
      std::vector<std::string> notes = found.notes;
      notes.insert(notes.end(), r.notes.begin(), r.notes.end());
      const json result{{"session", json::parse(flower::ct_session_to_json(found.session))},
                        {"found", organs},
                        {"notes", notes},
                        {"glb", core::base64_encode(io::gltf_bytes(r.plant))}};
      JobOutput o;
      const std::string text = result.dump();
      o.bytes.assign(text.begin(), text.end());
      o.mime = "application/json";
      o.filename = "ct-auto.json";
      o.summary = "found " + std::to_string(found.session.pistils.size() + found.session.stamens.size()) + " shafts and " +
                  std::to_string(found.session.petals.size()) + " sheets; " + std::to_string(r.organs.size()) + " organs fitted";
      return o;
    });
    if (id.empty()) return send_error(res, 429, "too many jobs are running; wait for one to finish");
    send_json(res, {{"id", id}}, 202);
  });
}

}  // namespace

void add_ct_routes(httplib::Server& server, Context& ctx) {
  auto volumes = std::make_shared<OpenVolumes>();
  auto fits = std::make_shared<CtFits>();
  add_section_routes(server, ctx, volumes, fits);
  add_job_routes(server, ctx, volumes, fits);
}

}  // namespace anthesis::studio
