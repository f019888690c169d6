#include "ct/reconstruct.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <map>
#include <optional>
#include <string>

#include "core/closest_point.h"
#include "core/error.h"
#include "ct/organ_mask.h"
#include "ct/session_index.h"

namespace anthesis::ct {
namespace {

using flower::OrganKind;
using Clock = std::chrono::steady_clock;

double seconds_since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

/// An index-space mesh as a plant organ: CT millimetres, then the plant's metres, +Y up.
flower::Organ to_organ(const Preprocessed& pre, const OrganFit& fit) {
  flower::Organ o = ct_organ(pre.grid, fit.mesh, fit.kind, fit.name);
  if (fit.axis.size() >= 2) {
    core::Polyline axis;
    for (const Vec3& p : fit.axis) axis.points.push_back(flower::plant_point_from_ct(pre.grid.point_of(p)));
    o.skeleton = axis;
  }
  if (fit.mean_radius > 0) o.attributes["mean_radius_mm"] = fit.mean_radius * pre.grid.spacing.mean();
  return o;
}

}  // namespace

/// A sheet as the last fit of a SessionFitter left it: its input, and its fit with the voxels
/// it asked for (or the note that left it off), to be laid into the mask again as they were.
struct SheetMemo {
  flower::CtSheet input;
  std::optional<OrganFit> fit;
  std::vector<int64_t> voxels;
  std::string note;
};

/// What a SessionFitter keeps of its last fit: the inputs of the stages before the sheets, the
/// state they left (mask, organs, d^r), and each sheet's memo.
struct FitMemo {
  bool valid = false;
  flower::CtStem stem;
  std::vector<flower::CtShaft> pistils, stamens;
  double w_dist_mm = 0;
  flower::CtFrame frame;
  std::vector<uint16_t> mask;
  Reconstruction out;
  std::vector<float> dr;
  std::vector<SheetMemo> sheets;
};

namespace {

/// The organs fitted so far, their mask, and what later fits need from them.
struct Fitter {
  const Preprocessed& pre;
  const FitOptions& opt;
  Metric shaft_metric;
  OrganMask mask;
  Reconstruction out;
  std::vector<float> dr;  ///< d^r, empty until a receptacle is fitted

  Fitter(const Preprocessed& p, const FitOptions& o, const MetricOptions& mo)
      : pre(p), opt(o), shaft_metric(p, MetricKind::Shaft, mo), mask(p.grid.voxel_count()) {}

  void add(OrganFit fit, const std::vector<int64_t>& voxels) {
    fit.voxels = mask.add(voxels, static_cast<uint16_t>(out.organs.size() + 1));
    out.plant.add(to_organ(pre, fit));
    out.organs.push_back(std::move(fit));
  }

  /// The mid-surfaces of the sheets in the mask, by label.
  std::map<uint16_t, core::SurfaceQuery> sheet_surfaces;

  /// A sheet's voxels: those no organ holds, and those an earlier sheet holds but whose centre
  /// is nearer this sheet's mid-surface. Where two pressed petals' solids overlap, the shared
  /// voxels split along the middle between them instead of all going to the first, which
  /// would leave holes in the second's label wherever the first's solid covers its mid-surface.
  void add_sheet(OrganFit fit, const std::vector<int64_t>& voxels) {
    const auto label = static_cast<uint16_t>(out.organs.size() + 1);
    core::SurfaceQuery mine(fit.mid_surface);
    int64_t n = 0;
    for (const int64_t v : voxels) {
      uint16_t& l = mask.label[static_cast<size_t>(v)];
      if (l != 0) {
        const auto other = sheet_surfaces.find(l);
        if (other == sheet_surfaces.end()) continue;
        const Vec3 c = pre.centre(v);
        if (mine.distance(c) >= other->second.distance(c)) continue;
        --out.organs[static_cast<size_t>(l - 1)].voxels;
      }
      l = label, ++n;
    }
    fit.voxels = n;
    out.plant.add(to_organ(pre, fit));
    out.organs.push_back(std::move(fit));
    sheet_surfaces.emplace(label, std::move(mine));
  }

  /// Sec. 4.1: the stem and receptacle, control points sorted by height (the volume's superior
  /// axis, along which the CT frame stands the plant), then d^r from the receptacle.
  void stem(const flower::CtStem& s) {
    const auto ts = Clock::now();
    const std::vector<Vec3> control = session_points_to_index(pre, s.control_points, "stem.control_points");
    const Vec3 up = pre.grid.direction.transpose() * flower::ct_vector(Vec3::UnitY());  // superior, index space
    StemOptions so;
    so.split = s.split;
    so.top_radius = s.top_radius_mm ? *s.top_radius_mm / pre.grid.spacing.mean() : -1.0;
    const StemModel model = fit_stem(shaft_metric, control, up, so, opt.shaft);
    const double secs = seconds_since(ts);
    const auto split = model.shaft.axis.begin() + static_cast<std::ptrdiff_t>(model.split_index);
    if (!model.stem.triangles.empty()) {
      OrganFit f;
      f.name = "stem", f.kind = OrganKind::Stem, f.mesh = model.stem, f.seconds = secs;
      f.axis.assign(model.shaft.axis.begin(), split + 1);
      f.mean_radius = model.shaft.mean_radius();
      add(f, voxels_of(f.mesh, pre.grid.dims));
    }
    OrganFit r;
    r.name = "receptacle", r.kind = OrganKind::Receptacle, r.mesh = model.receptacle, r.seconds = secs;
    r.axis.assign(split, model.shaft.axis.end());
    r.mean_radius = model.shaft.mean_radius();
    add(r, voxels_of(r.mesh, pre.grid.dims));
    // "all voxels touching the receptacle" seed d^r: those inside it and a voxel about.
    dr = distance_within_foreground(pre, voxels_of(model.receptacle, pre.grid.dims, 1.0));
  }

  double receptacle_distance(const Vec3& q) const {
    if (dr.empty()) return 0.0;
    const float d = dr[static_cast<size_t>(shaft_metric.voxel_of(q))];
    return std::isfinite(d) ? static_cast<double>(d) : 1e30;
  }

  /// Sec. 4.2: a pistil's or stamen's shaft, control points sorted by d^r.
  OrganFit shaft(const flower::CtShaft& s, bool pistil, size_t index, std::vector<int64_t>& voxels) const {
    const std::string field = std::string(pistil ? "pistils" : "stamens") + "[" + std::to_string(index) + "]";
    const auto ts = Clock::now();
    std::vector<Vec3> control = session_points_to_index(pre, s.control_points, field + ".control_points");
    std::stable_sort(control.begin(), control.end(),
                     [&](const Vec3& a, const Vec3& b) { return receptacle_distance(a) < receptacle_distance(b); });
    Shaft fitted;
    try {
      fitted = fit_shaft(shaft_metric, control, opt.shaft, &mask);
    } catch (const InputError& e) {
      throw InputError("session." + field + ": " + e.what());
    }
    OrganFit f;
    f.kind = pistil ? OrganKind::Pistil : OrganKind::Stamen;
    f.name = shaft_name(s, pistil, index);
    f.mesh = shaft_mesh(fitted, opt.shaft.segments);
    f.axis = fitted.axis;
    f.mean_radius = fitted.mean_radius();
    voxels = voxels_of(f.mesh, pre.grid.dims);
    f.seconds = seconds_since(ts);
    return f;
  }

  /// Every pistil and stamen: the shafts, then the heads grown together (competing, so touching
  /// anthers split between their seeds), each head fused to its shaft as a second closed part
  /// of the same organ's mesh (a solid unites the two).
  void shafts(const flower::CtSession& session, const core::Progress& progress) {
    std::vector<OrganFit> fits;
    std::vector<std::vector<int64_t>> voxels;
    std::vector<std::vector<Vec3>> seeds;
    std::vector<HeadOptions> head_opt;
    std::vector<size_t> with_head;
    const size_t total = session.pistils.size() + session.stamens.size();
    for (const bool pistil : {true, false}) {
      const auto& group = pistil ? session.pistils : session.stamens;
      for (size_t i = 0; i < group.size(); ++i) {
        voxels.emplace_back();
        try {
          fits.push_back(shaft(group[i], pistil, i, voxels.back()));
        } catch (const InputError& e) {
          if (!opt.skip_failed) throw;
          out.notes.push_back(std::string("left off: ") + e.what());
          voxels.pop_back();
          continue;
        }
        progress.report(0.8 * static_cast<double>(fits.size()) / static_cast<double>(total));
        if (group[i].head_seeds.empty()) continue;
        const std::string field = std::string(pistil ? "pistils" : "stamens") + "[" + std::to_string(i) + "].head_seeds";
        try {
          seeds.push_back(session_points_to_index(pre, group[i].head_seeds, field));
        } catch (const InputError& e) {
          if (!opt.skip_failed) throw;
          out.notes.push_back(fits.back().name + "'s head left off: " + e.what());
          continue;
        }
        HeadOptions ho = opt.head;
        if (group[i].head_threshold) ho.threshold = pre.to_8bit(*group[i].head_threshold) - pre.to_8bit(0.0);
        head_opt.push_back(ho);
        with_head.push_back(fits.size() - 1);
      }
    }
    if (!seeds.empty() && opt.skip_failed) {
      // A head none of whose seeds finds an open voxel, or seeded where an earlier one is, is left
      // off (its shaft stays), not fatal.
      for (size_t h = seeds.size(); h-- > 0;) {
        std::string why;
        for (size_t e = 0; e < h && why.empty(); ++e)
          if ((seeds[e].front() - seeds[h].front()).norm() < 2.0) why = "seeded where " + fits[with_head[e]].name + "'s is";
        if (why.empty()) {
          try {
            (void)grow_head(pre, seeds[h], &mask, [&] { HeadOptions one = head_opt[h]; one.max_voxels = 1; return one; }());
          } catch (const InputError& e) {
            why = e.what();
          }
        }
        if (why.empty()) continue;
        out.notes.push_back(fits[with_head[h]].name + "'s head left off: " + why);
        seeds.erase(seeds.begin() + static_cast<std::ptrdiff_t>(h));
        head_opt.erase(head_opt.begin() + static_cast<std::ptrdiff_t>(h));
        with_head.erase(with_head.begin() + static_cast<std::ptrdiff_t>(h));
      }
    }
    std::vector<Head> heads;
    const auto th = Clock::now();
    if (!seeds.empty()) {
      try {
        heads = grow_heads(pre, seeds, &mask, head_opt);
      } catch (const InputError& e) {
        if (!opt.skip_failed) throw;
        out.notes.push_back(std::string("the heads left off: ") + e.what());
        seeds.clear();
      }
    }
    if (!seeds.empty()) {
      const double share = seconds_since(th) / static_cast<double>(heads.size());
      for (size_t h = 0; h < heads.size(); ++h) {
        OrganFit& f = fits[with_head[h]];
        f.mesh.append(heads[h].mesh);
        f.head_voxels = static_cast<int64_t>(heads[h].voxels.size());
        f.head_capped = heads[h].capped;
        f.seconds += share;
        std::vector<int64_t>& v = voxels[with_head[h]];
        v.insert(v.end(), heads[h].voxels.begin(), heads[h].voxels.end());
      }
    }
    for (size_t k = 0; k < fits.size(); ++k) add(std::move(fits[k]), voxels[k]);
    progress.report(1.0);
  }

  /// A session's section (mm) in index space.
  Section section(const flower::CtSection& cs, const flower::CtFrame& frame) const {
    const volume::Grid& g = pre.grid;
    const double pitch = g.spacing.mean();
    const Vec3 c = g.index_of(cs.point);
    if (cs.type == flower::CtSection::Type::Plane) return plane_section(c, g.direction.transpose() * cs.normal.normalized());
    const Vec3 radii = cs.radii / pitch;
    return ellipsoid_section(c, {g.direction.transpose() * frame.b1, g.direction.transpose() * frame.b2, g.direction.transpose() * frame.b3},
                             radii);
  }

  /// Sec. 4.3: each petal and sepal, as the session orders them, each seeing the ones before.
  /// With a memo, the leading sheets whose input it holds unchanged are laid in from it instead
  /// of fitted, and it is left holding this session's sheets.
  void sheets(const flower::CtSession& session, const MetricOptions& mo, const core::Progress& progress, std::vector<SheetMemo>* memo,
              RefitCounts& counts) {
    if (session.petals.empty()) return;
    Metric beam(pre, MetricKind::Beam, mo), bound(pre, MetricKind::Bound, mo), surface(pre, MetricKind::Beam, mo);
    if (!dr.empty()) {
      beam.set_receptacle_distance(&dr);
      bound.set_receptacle_distance(&dr);
      surface.set_receptacle_distance(&dr);
    }
    SheetFrame frame;
    frame.top = pre.grid.index_of(session.frame.receptacle_top);
    frame.b1 = (pre.grid.direction.transpose() * session.frame.b1).normalized();
    frame.b2 = (pre.grid.direction.transpose() * session.frame.b2).normalized();
    frame.b3 = frame.b1.cross(frame.b2).normalized();
    // d^r orders the beams and the boundary's points; with no receptacle fitted (a session of
    // petals alone) the straight distance from the frame's receptacle top stands in for it.
    if (dr.empty()) {
      const Vec3 top = frame.top, spacing = pre.grid.spacing;
      frame.receptacle_distance = [top, spacing](const Vec3& q) { return (q - top).cwiseProduct(spacing).norm() / spacing.mean(); };
    } else {
      frame.receptacle_distance = [this](const Vec3& q) { return receptacle_distance(q); };
    }
    for (size_t i = 0; i < session.petals.size(); ++i) {
      const flower::CtSheet& sh = session.petals[i];
      if (memo && i < memo->size() && (*memo)[i].input == sh) {
        const SheetMemo& m = (*memo)[i];
        if (m.fit) add_sheet(*m.fit, m.voxels);
        else out.notes.push_back(m.note);
        ++counts.kept;
        continue;
      }
      if (memo) {
        memo->resize(i);
        memo->push_back({sh, std::nullopt, {}, {}});
      }
      const std::string field = "petals[" + std::to_string(i) + "]";
      const auto ts = Clock::now();
      std::vector<BeamInput> beams;
      for (size_t b = 0; b < sh.beam_curves.size(); ++b)
        beams.push_back({session_points_to_index(pre, sh.beam_curves[b].points, field + ".beam_curves[" + std::to_string(b) + "].points"),
                         section(sh.beam_curves[b].section, session.frame)});
      const std::vector<Vec3> tops = session_points_to_index(pre, sh.sheet_top_points, field + ".sheet_top_points");
      SheetFit fit;
      try {
        fit = fit_sheet(beam, bound, surface, beams, tops, frame, &mask, opt.sheet);
      } catch (const InputError& e) {
        if (!opt.skip_failed) throw InputError("session." + field + ": " + e.what());
        out.notes.push_back("left off: session." + field + ": " + e.what());
        if (memo) memo->back().note = out.notes.back();
        continue;
      }
      OrganFit f;
      f.kind = sh.kind;
      f.name = sheet_name(sh, i);
      f.mesh = fit.solid;
      f.mid_surface = fit.surface;
      f.surface_vertices = static_cast<int>(fit.surface.positions.size());
      f.iterations = fit.iterations;
      double t = 0;
      for (size_t v = 0; v < fit.front.size(); ++v) t += fit.front[v] + fit.back[v];
      f.mean_thickness = fit.front.empty() ? 0.0 : t / static_cast<double>(fit.front.size());
      f.seconds = seconds_since(ts);
      std::vector<int64_t> voxels = voxels_of(f.mesh, pre.grid.dims);
      if (memo) memo->back().fit = f, memo->back().voxels = voxels;
      add_sheet(std::move(f), voxels);
      ++counts.fitted;
      progress.report(static_cast<double>(i + 1) / static_cast<double>(session.petals.size()));
    }
  }
};

}  // namespace

Reconstruction reconstruct(const volume::AnyVolume& input, const flower::CtSession& session, const FitOptions& opt) {
  const core::Progress progress(opt.progress);
  const auto t0 = Clock::now();
  PreprocessOptions pre_opt = opt.preprocess;
  pre_opt.progress = progress.sub(0.0, 0.6).callback();
  if (session.threshold) pre_opt.input_threshold = session.threshold;  // the volume's own units
  const Preprocessed pre = preprocess(input, pre_opt);
  const double seconds = seconds_since(t0);
  FitOptions rest = opt;
  rest.progress = progress.sub(0.6, 1.0).callback();
  Reconstruction out = reconstruct(pre, session, rest);
  out.preprocess_seconds = seconds;
  return out;
}

namespace {

/// The session's fit, with `memo` (may be null) holding and taking what stays between fits.
Reconstruction fit_session(const Preprocessed& pre, const flower::CtSession& session, const FitOptions& opt, FitMemo* memo,
                           RefitCounts& counts) {
  const core::Progress progress(opt.progress);
  MetricOptions metric_opt = opt.metric;
  if (session.w_dist_mm > 0) metric_opt.w_dist = session.w_dist_mm / pre.grid.spacing.mean();
  Fitter fitter(pre, opt, metric_opt);
  fitter.out.threshold_8bit = pre.threshold;
  const bool same = memo && memo->valid && memo->stem == session.stem && memo->pistils == session.pistils &&
                    memo->stamens == session.stamens && memo->w_dist_mm == session.w_dist_mm;
  if (same) {
    fitter.mask.label = memo->mask;
    fitter.out = memo->out;
    fitter.dr = memo->dr;
    counts.kept += static_cast<int>(fitter.out.organs.size());
  } else {
    if (session.stem.control_points.size() >= 2) {
      try {
        fitter.stem(session.stem);
      } catch (const InputError& e) {
        if (!opt.skip_failed) throw;
        fitter.out.notes.push_back(std::string("the stem and receptacle left off: ") + e.what());
      }
    }
    progress.report(0.25);
    fitter.shafts(session, progress.sub(0.25, 0.5));
    counts.fitted += static_cast<int>(fitter.out.organs.size());
    if (memo) {
      memo->valid = true;
      memo->stem = session.stem, memo->pistils = session.pistils, memo->stamens = session.stamens;
      memo->w_dist_mm = session.w_dist_mm;
      memo->mask = fitter.mask.label, memo->out = fitter.out, memo->dr = fitter.dr;
      memo->sheets.clear();
    }
  }
  if (memo && !(memo->frame == session.frame)) {
    memo->frame = session.frame;
    memo->sheets.clear();
  }
  fitter.sheets(session, metric_opt, progress.sub(0.5, 1.0), memo ? &memo->sheets : nullptr, counts);
  if (memo) memo->sheets.resize(session.petals.size());
  Reconstruction out = std::move(fitter.out);
  if (out.organs.empty()) throw InputError("the session holds no organ that can be fitted (no stem, pistil or stamen control points)");
  out.plant.name = session.volume.empty() ? "ct" : std::filesystem::path(session.volume).stem().string();
  out.labels.grid = pre.grid;
  out.labels.data.assign(fitter.mask.label.begin(), fitter.mask.label.end());
  progress.report(1.0);
  return out;
}

}  // namespace

Reconstruction reconstruct(const Preprocessed& pre, const flower::CtSession& session, const FitOptions& opt) {
  RefitCounts counts;
  return fit_session(pre, session, opt, nullptr, counts);
}

SessionFitter::SessionFitter(std::shared_ptr<const Preprocessed> pre, FitOptions opt)
    : pre_(std::move(pre)), opt_(std::move(opt)), memo_(std::make_unique<FitMemo>()) {
  if (!pre_) throw InputError("a session fitter needs a preprocessed volume");
}

SessionFitter::~SessionFitter() = default;

Reconstruction SessionFitter::fit(const flower::CtSession& session, RefitCounts* counts, const core::ProgressFn& progress) {
  RefitCounts c;
  FitOptions opt = opt_;
  opt.progress = progress;
  try {
    Reconstruction r = fit_session(*pre_, session, opt, memo_.get(), c);
    if (counts) *counts = c;
    return r;
  } catch (...) {
    *memo_ = FitMemo{};  // a fit cut short leaves nothing half-kept
    throw;
  }
}

}  // namespace anthesis::ct
