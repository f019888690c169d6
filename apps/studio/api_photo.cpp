// The photo panel's route (paper 001): a photo of a data folder fitted at once (it takes about a
// second), answered with the analysis (centre, valleys, petal contours and tips, the cone), the
// photo with the analysis drawn over it, and the flower as GLB. The panel's clicked centre,
// when it sends one, replaces the session's (or the automatic one).
#include <filesystem>
#include <optional>

#include "api.h"
#include "core/base64.h"
#include "core/error.h"
#include "core/image.h"
#include "flower/session.h"
#include "io/gltf.h"
#include "photo/reconstruct.h"

namespace anthesis::studio {
namespace fs = std::filesystem;
using nlohmann::json;

void add_photo_routes(httplib::Server& server, Context& ctx) {
  server.Post("/api/photo/fit", [&ctx](const httplib::Request& req, httplib::Response& res) {
    const json j = body_object(req);
    const std::string path = string_field(j, "path", "");
    const fs::path file = ctx.files.resolve(path);
    const core::Image image = core::read_image(file.string());
    // The session: the one given, or the session.json beside the photo (synth photo writes the
    // careful user's), or none; a centre in the request takes the place of its centre.
    std::optional<flower::PhotoSession> session;
    if (j.contains("session") && j["session"].is_object()) {
      session = flower::photo_session_from_json(j["session"].dump(), "session");
    } else if (j.value("use_session_file", true) && fs::exists(file.parent_path() / "session.json")) {
      session = flower::read_photo_session((file.parent_path() / "session.json").string());
    }
    if (j.contains("centre")) {
      const json& c = j["centre"];
      if (!c.is_array() || c.size() != 2 || !c[0].is_number() || !c[1].is_number()) throw InputError("centre must be [x, y] in pixels");
      if (!session) session = flower::PhotoSession{};
      session->width = image.width;
      session->height = image.height;
      session->centre = core::Vec2(c[0].get<double>(), c[1].get<double>());
    }
    photo::FitOptions opt;
    if (j.value("straight", false)) opt.analysis.partition.trace = photo::TraceMethod::straight;
    const photo::PhotoFit f = photo::fit_photo(image, session ? &*session : nullptr, opt);
    const photo::Analysis& a = f.analysis;
    json out{{"path", path},
             {"width", image.width},
             {"height", image.height},
             {"analysis", json::parse(photo::analysis_json(a))},
             {"overlay_png", core::base64_encode(ctx.png.encode(photo::draw_analysis(image, a, photo::fitted_outlines(f))))},
             {"glb", core::base64_encode(io::gltf_bytes(f.plant))},
             {"petals", f.plant.count(flower::OrganKind::Petal)},
             {"session_used", session ? "given" : "automatic"},
             {"seconds", f.seconds}};
    if (f.surface_fit.errors.size() >= 2) out["contour_error"] = {f.surface_fit.errors.front(), f.surface_fit.errors.back()};
    send_json(res, out);
  });
}

}  // namespace anthesis::studio
