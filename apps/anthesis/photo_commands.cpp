// anthesis photo analyse | fit: paper 001 on a photo. analyse: the preprocessing and cone (the
// flower segmented, its centre, petals and tips, the orientation cone), as JSON and drawn over
// the photo; fit: the flower they give, textured from the photo.
#include <cstdio>
#include <memory>
#include <optional>

#include "cli.h"
#include "core/error.h"
#include "core/file_io.h"
#include "core/image.h"
#include "photo/analysis.h"
#include "photo/reconstruct.h"

namespace anthesis::cli {
namespace {

// What both commands read: the photo, its session and the analysis's flags.
struct AnalysisArgs {
  std::string photo;
  std::string session;
  std::string overlay;  ///< the photo with the analysis drawn on it
  bool straight = false;
  bool flip_tilt = false;
  std::string tip = "contour-midpoint";
};

struct PhotoAnalyseArgs {
  AnalysisArgs in;
  std::string output;   ///< the analysis JSON
  photo::AnalysisOptions options;
};

struct PhotoFitArgs {
  AnalysisArgs in;
  std::vector<std::string> outputs;
  std::string write_session;  ///< the session found, for the studio to correct
  std::string analysis;
  std::string petals = "fitted";
  photo::FitOptions options;
};

void add_analysis_flags(CLI::App* c, AnalysisArgs& a, photo::AnalysisOptions& o, const std::string& session_help) {
  c->add_option("photo", a.photo, "The photo (PNG, JPEG, BMP, TGA)")->required();
  c->add_option("--session", a.session, session_help);
  c->add_flag("--straight", a.straight, "Trace petal sides as straight lines from the centre instead of along the photo's edges");
  c->add_flag("--flip-tilt", a.flip_tilt, "The flower faces away from the camera (the cone's other solution)");
  c->add_option("--grabcut-side", o.segment.max_side, "GrabCut runs on the photo scaled to this longer side, pixels (0: full size)")
      ->check(CLI::Range(0, 100000));
  c->add_option("--tip", a.tip, "Where a petal's tip is taken: contour-midpoint (the paper's), silhouette-midpoint, farthest")
      ->check(CLI::IsMember({"contour-midpoint", "silhouette-midpoint", "farthest"}));
  c->add_option("--grabcut-iterations", o.segment.iterations, "GrabCut's iterations")->check(CLI::Range(1, 50));
  c->add_option("--valley-depth", o.partition.valley_depth, "A valley between petals dips at least this fraction of the largest radius")
      ->check(CLI::Range(0.0, 1.0));
}

// The session read (or none) with the flags applied to it and to the options.
std::optional<flower::PhotoSession> apply_analysis_flags(const AnalysisArgs& a, photo::AnalysisOptions& o) {
  std::optional<flower::PhotoSession> session;
  if (!a.session.empty()) session = flower::read_photo_session(a.session);
  o.partition.tip = a.tip == "farthest" ? photo::TipMethod::farthest
                    : a.tip == "silhouette-midpoint" ? photo::TipMethod::silhouette_midpoint : photo::TipMethod::contour_midpoint;
  if (a.straight) o.partition.trace = photo::TraceMethod::straight;
  o.cone.flip_tilt = a.flip_tilt;
  if (session && a.flip_tilt) session->flip_tilt = true;
  return session;
}

void summary(const std::string& photo_path, const photo::Analysis& r) {
  std::printf("%s: flower of %d pixels (%s), centre (%.1f, %.1f)%s, %zu petals", photo_path.c_str(), r.segmentation.pixels,
              r.segmentation.source.c_str(), r.partition.centre.x(), r.partition.centre.y(), r.partition.centre_found ? " found" : " from the session",
              r.partition.petals.size());
  if (r.cone)
    std::printf(", axis (%.3f, %.3f, %.3f) tilted %.1f degrees from the view (uncertainty %.1f), tips %.1f px off the ellipse", r.cone->axis.x(),
                r.cone->axis.y(), r.cone->axis.z(), r.cone->tilt, r.cone->axis_uncertainty, r.cone->rms);
  else
    std::printf(", no cone: %s", r.cone_error.c_str());
}

int run_photo_fit(PhotoFitArgs a) {
  for (const std::string& o : a.outputs) check_output_folder(o);
  const core::Image image = core::read_image(a.in.photo);
  const std::optional<flower::PhotoSession> session = apply_analysis_flags(a.in, a.options.analysis);
  a.options.petals = a.petals == "lifted" ? photo::PetalModel::lifted : photo::PetalModel::fitted;
  const photo::PhotoFit f = photo::fit_photo(image, session ? &*session : nullptr, a.options);
  for (const std::string& o : a.outputs) write_model(f.plant, o);
  if (!a.analysis.empty()) core::write_file_atomic(a.analysis, photo::analysis_json(f.analysis) + "\n");
  if (!a.in.overlay.empty()) core::write_png(photo::draw_analysis(image, f.analysis, photo::fitted_outlines(f)), a.in.overlay);
  if (!a.write_session.empty()) {
    flower::PhotoSession s = session ? *session : flower::PhotoSession{};
    s.width = image.width;
    s.height = image.height;
    s.centre = f.analysis.partition.centre;
    if (!s.rectangle && s.foreground.empty() && s.background.empty()) s.rectangle = flower::PixelRect{f.analysis.segmentation.box_min, f.analysis.segmentation.box_max};
    s.flip_tilt = a.in.flip_tilt || s.flip_tilt;
    flower::write_photo_session(s, a.write_session);
  }
  summary(a.in.photo, f.analysis);
  const std::vector<double>& e = f.surface_fit.errors;
  if (e.size() >= 2)
    std::printf("; the surface of revolution in %d rounds, contour error %.1f to %.1f px", f.surface_fit.rounds, e.front(), e.back());
  const photo::PetalMeshFit& m = f.petal_meshes;
  if (a.options.petals == photo::PetalModel::fitted && !m.joint_errors.empty())
    std::printf("; %d petal meshes fitted (joint fit in %zu rounds, %.1f to %.1f px from the contours; %d rounds one by one",
                f.plant.count(flower::OrganKind::Petal), m.joint_errors.size() - 1, m.joint_errors.front(), m.joint_errors.back(), m.individual_rounds);
  else
    std::printf("; %d petal meshes (%d vertices on the surface, %d filled", f.plant.count(flower::OrganKind::Petal), f.lifted, f.filled);
  if (!f.textures.seen.empty()) {
    double seen = 0, mirrored = 0;
    for (size_t k = 0; k < f.textures.seen.size(); ++k) seen += f.textures.seen[k], mirrored += f.textures.mirrored[k];
    const double n = static_cast<double>(f.textures.seen.size());
    std::printf("; each textured at %d x %d, %.0f%% seen, %.0f%% mirrored, the rest inpainted", f.textures.width, f.textures.height, 100 * seen / n,
                100 * mirrored / n);
  }
  if (f.straightened) std::printf(", %d with straight sides where the traced ones crossed", f.straightened);
  if (f.dropped) std::printf(", %d left out whose outline crossed itself", f.dropped);
  std::printf(") in %.2f s\n", f.seconds);
  return 0;
}

int run_photo_analyse(PhotoAnalyseArgs a) {
  const core::Image image = core::read_image(a.in.photo);
  const std::optional<flower::PhotoSession> session = apply_analysis_flags(a.in, a.options);
  const photo::Analysis r = photo::analyse_photo(image, session ? &*session : nullptr, a.options);
  if (!a.output.empty()) core::write_file_atomic(a.output, photo::analysis_json(r) + "\n");
  if (!a.in.overlay.empty()) core::write_png(photo::draw_analysis(image, r), a.in.overlay);
  summary(a.in.photo, r);
  std::printf(" (%.2f s)\n", r.seconds);
  return 0;
}

}  // namespace

void add_photo_commands(CLI::App& app, Commands& out) {
  auto* ph = app.add_subcommand("photo", "Reconstruct a flower from a single photo (paper 001)");
  ph->require_subcommand(1);
  auto an = std::make_shared<PhotoAnalyseArgs>();
  auto* c = ph->add_subcommand("analyse", "Segment the flower, find its centre, petals and tips, and fit the orientation cone (Sec. 4, 4.1)");
  add_analysis_flags(c, an->in, an->options, "A photo session (anthesis-photo-session): centre, GrabCut box and strokes, tilt");
  c->add_option("-o,--output", an->output, "Write the analysis as JSON (centre, valleys, petal contours and tips, cone)");
  c->add_option("--overlay", an->in.overlay, "Write the photo with the analysis drawn on it (PNG)");
  out.push_back({c, [an] { return run_photo_analyse(*an); }});

  auto fi = std::make_shared<PhotoFitArgs>();
  auto* f = ph->add_subcommand("fit", "Reconstruct the flower in a photo: petals found, the orientation cone, the surface of revolution, the template petal mesh fitted to every petal, textured from the photo; no session needed");
  add_analysis_flags(f, fi->in, fi->options.analysis,
                     "A photo session (anthesis-photo-session): centre, GrabCut box and strokes, tilt; default: all automatic");
  f->add_option("-o,--output", fi->outputs, "Output model (.glb .gltf .obj .ply .stl .json); repeatable")->required();
  f->add_option("--write-session", fi->write_session, "Also write the session used (the centre and box found), for the studio to correct");
  f->add_option("--analysis", fi->analysis, "Also write the analysis as JSON (centre, petals, tips, cone)");
  f->add_option("--overlay", fi->in.overlay, "Also write the photo with the analysis and the fitted petals' outlines (white) drawn on it (PNG)");
  f->add_flag("--cone", [fi](int64_t) { fi->options.refine_surface = false; }, "Keep the cone as the underlying surface (no Sec. 4.2 refinement)");
  f->add_option("--petals", fi->petals, "fitted: the template petal mesh fitted jointly, then to each petal, hidden parts filled (Sec. "
                                        "4.3-4.5); lifted: each petal's seen region lifted onto the surface")
      ->check(CLI::IsMember({"fitted", "lifted"}));
  f->add_option("--diameter", fi->options.diameter, "The flower's diameter across its petal tips, metres (a photo has no scale)")
      ->check(CLI::Range(1e-4, 100.0));
  out.push_back({f, [fi] { return run_photo_fit(*fi); }});
}

}  // namespace anthesis::cli
