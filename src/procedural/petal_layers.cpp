#include "procedural/petal_layers.h"

#include <algorithm>
#include <cmath>
#include <memory>
#include <optional>
#include <utility>
#include <vector>

#include "core/error.h"
#include "core/self_intersection.h"
#include "procedural/texture.h"

namespace anthesis::procedural::detail {

using core::Vec2;
using core::Vec3;
using flower::Organ;
using flower::OrganKind;

namespace {

// --- what the layers read ---

/// What every layer reads, read once for all of them.
struct LayersSpec {
  const BuildInputs& in;
  int receptacle = -1;  ///< the petals' parent
  double top_y = 0;     ///< receptacle top, receptacle frame
  double state = 1;     ///< the bloom state shown (0 closed, 1 open)
  bool golden = false;  ///< petals on a golden-angle spiral (petals.arrangement 1)
  int total = 0;        ///< petals in all layers
  double r0 = 0;        ///< m, ring radius of layer 1
  double close0 = 0, open0 = 0, step = 0;  ///< rad: closed angle, open angle, its step a layer
  double omega = 0;     ///< petals.weight (Fig. 6)
  double bud_r = 0;     ///< m, the bud's maximum circle (Fig. 10)
  double bud_pos = 0;   ///< where along the vein the closed petal touches it
  PetalTextureParams tp{};
};

PetalTextureParams petal_texture_params(const ParamSet& P) {
  PetalTextureParams tp;
  tp.color = P.color("petal_texture.color");
  tp.contour_width = P.num("petal_texture.contour_width");
  tp.contour_weight = P.num("petal_texture.contour_weight");
  tp.streak_width = P.num("petal_texture.streak_width");
  tp.max_weight = P.num("petal_texture.max_weight");
  tp.min_weight = P.num("petal_texture.min_weight");
  tp.root_width = P.num("petal_texture.root_width");
  tp.root_weight = P.num("petal_texture.root_weight");
  tp.curve_num = P.integer("petal_texture.curve_num");
  tp.curve_weight = P.num("petal_texture.curve_weight");
  tp.weight_random = P.num("petal_texture.weight_random");
  tp.root_color = P.color("petal_texture.root_color");
  tp.root_mix = P.num("petal_texture.root_mix");
  tp.streak_num = P.integer("petal_texture.streak_num");
  tp.size = P.integer("petal_texture.size");
  tp.spot_num = P.integer("petal_texture.spot_num");
  tp.spot_color = P.color("petal_texture.spot_color");
  tp.spot_size = P.num("petal_texture.spot_size");
  return tp;
}

LayersSpec layers_spec(const BuildInputs& in, int receptacle, double top_y, double state) {
  const ParamSet& P = in.P;
  const double u = in.u;
  LayersSpec s{.in = in};
  s.receptacle = receptacle;
  s.top_y = top_y;
  s.state = state;
  const int nl = P.integer("petals.layer_num");
  const auto& counts = P.list("petals.layer_x_num");
  s.golden = P.integer("petals.arrangement") == 1;
  const bool cap = P.flag("capitulum.enabled");
  for (int k = 0; k < nl; ++k) s.total += static_cast<int>(counts[k]);
  s.r0 = std::max(P.num("petals.radius") * u, cap ? 0.92 * P.num("capitulum.radius") * u : 0.0);
  s.close0 = core::deg_to_rad(P.num("petals.close_angle"));
  s.open0 = core::deg_to_rad(P.num("petals.open_angle"));
  s.step = core::deg_to_rad(P.num("petals.layer_open_step"));
  s.omega = P.num("petals.weight");
  s.bud_r = P.num("petals.bud_radius") * u;
  s.bud_pos = P.num("petals.bud_position");
  s.tp = petal_texture_params(P);
  return s;
}

/// A layer's ring, the same for every try at the layer.
struct Ring {
  int k = 0, n = 0;        ///< the layer, its petals
  double rk = 0;           ///< m, ring radius
  double openk = 0;        ///< rad, open angle
  double share = 0;        ///< the petals the ring is shared among (Fig. 8)
  std::vector<double> az;  ///< rad, the petals' azimuths
  double sector = 0;       ///< rad, each petal keeps to its own wedge about the axis
};

/// Layer k's ring, its first petal the `placed`-th of the flower.
Ring layer_ring(const LayersSpec& s, int k, size_t placed) {
  const ParamSet& P = s.in.P;
  Ring g;
  g.k = k;
  g.n = static_cast<int>(P.list("petals.layer_x_num")[k]);
  const int n = g.n;
  g.rk = s.r0 + k * P.num("petals.delta_radius") * s.in.u;
  // An open layer points at least straight up: a negative open angle (a strongly negative
  // layer_open_step on outer layers) would fold open petals in over the centre, where no
  // narrowing keeps them apart.
  g.openk = std::clamp(s.open0 + k * s.step, 0.0, core::deg_to_rad(150.0));
  // Collision interval in a layer (Fig. 8): open, the petals share a cone; closed, they
  // wrap the bud. A golden-angle spiral leaves uneven gaps (at worst about 0.6 of the even
  // share), so it counts as more petals.
  g.share = s.golden ? n / 0.6 : n;
  // Azimuths of this layer's petals, and the narrowest gap to a neighbour in the layer.
  g.az.resize(n);
  for (int j = 0; j < n; ++j) {
    const int index = static_cast<int>(placed) + j;
    g.az[j] = s.golden ? index * core::kPi * (3.0 - std::sqrt(5.0)) : 2.0 * core::kPi * j / n + k * P.num("petals.delta_angle");
  }
  double gap = 2.0 * core::kPi;
  for (int a = 0; a < n; ++a)
    for (int b = a + 1; b < n; ++b) {
      const double d = std::remainder(g.az[a] - g.az[b], 2.0 * core::kPi);
      gap = std::min(gap, std::abs(d));
    }
  g.sector = 0.5 * gap * 0.9;
  return g;
}

/// One try at a layer: its outline at this try's narrowing, and the bud it closes on.
struct LayerTry {
  OutlineParams op;
  SheetOutline out;
  double bud_rk = 0;       ///< m, the bud's maximum circle for the layer
  double tip_frac = 0.12;  ///< the closed tips' distance from the axis, over R
  std::vector<Vec2> prof;  ///< the closed vein (bud_profile)
};

LayerTry layer_try(const LayersSpec& s, const Ring& g, double narrow, core::Random& r) {
  const ParamSet& P = s.in.P;
  const double rk = g.rk, openk = g.openk, share = g.share;
  LayerTry t;
  t.op = outline(s.in, "petal", P.list("petals.layer_x_size")[g.k]);
  t.out = sheet_outline(t.op, r);
  for (double& w : t.out.right) w *= narrow;
  for (double& w : t.out.left) w *= narrow;
  // Collision interval in a layer (Fig. 8): a petal may not be wider than its share of the
  // ring, in the open and in the closed state, with a small gap.
  if (share >= 2) {
    t.out.clamp([&](double x) { return 0.92 * std::sin(core::kPi / share) * (rk + x * std::sin(openk)); });
  }
  // The bud's maximum circle grows when the layer's petals would not fit round it.
  t.bud_rk = s.bud_r + g.k * P.num("petals.delta_radius") * s.in.u;
  if (share >= 2) t.bud_rk = std::max(t.bud_rk, 0.5 * t.out.max_width() / (0.92 * core::kPi / share));
  t.prof = bud_profile(t.op.length, rk, s.close0, t.bud_rk, s.bud_pos, t.tip_frac);
  if (share >= 2) t.out.clamp([&](double x) { return 0.92 * (core::kPi / share) * profile_radius(t.prof, x); });
  return t;
}

// --- the wedge test: the collision interval within a layer (Fig. 8) ---

/// What the wedge test reads of a layer and its try.
struct WedgeTest {
  double rk = 0;            ///< m, ring radius
  double openk = 0;         ///< rad, the layer's open angle
  double sector = 0;        ///< rad, half the angle of a petal's wedge
  double cos2_sector = 0;   ///< cos(sector) squared
  double size_hi = 1;       ///< the largest random size; 2 - size_hi the smallest
  double length = 0;        ///< m, the petal's length
  double open_jitter = 0;   ///< rad, petals.open_random
  double close_jitter = 0;  ///< rad, petals.close_random
  double state = 1;         ///< the bloom state shown, tested with the others
  size_t stations = 0;      ///< stations of the outline
};

WedgeTest wedge_test(const LayersSpec& s, const Ring& g, const LayerTry& t) {
  const ParamSet& P = s.in.P;
  WedgeTest w;
  w.rk = g.rk;
  w.openk = g.openk;
  w.sector = g.sector;
  w.cos2_sector = std::cos(g.sector) * std::cos(g.sector);
  w.size_hi = 1.0 + P.num("petals.size_random");
  w.length = t.op.length;
  w.open_jitter = core::deg_to_rad(P.num("petals.open_random"));
  w.close_jitter = core::deg_to_rad(P.num("petals.close_random"));
  w.state = s.state;
  w.stations = t.out.x.size();
  return w;
}

// Collision interval within the layer: every vertex of a petal, open or closed, at the
// largest random size, must stay inside its wedge, in every bloom state. Where it does
// not, `excess` says by how much, a station of the outline.
struct Wedges {
  bool ok = true, vein_crosses = false, open_crosses = false;
  std::vector<double> excess;
};

/// One state of the petal: mesh `m`, opened by `angle` from the axis; `flat` is the flat sheet
/// of its vertices, `state_open` whether it is the open state.
void check_wedge(const WedgeTest& t, const FlatSheet& flat, const core::TriangleMesh& m, double angle, bool state_open, Wedges& res) {
  // Only the world x and z of a vertex matter: two rows of the rotation, applied once
  // for both sizes.
  const Eigen::Matrix3d rot = ring_orientation(0.0, angle).toRotationMatrix();
  const Vec3 row_x = rot.row(0).transpose(), row_z = rot.row(2).transpose();
  for (size_t v = 0; v < m.positions.size(); ++v) {
    const double px = row_x.dot(m.positions[v]), pz = row_z.dot(m.positions[v]);
    // Both ends of the random size: a smaller petal can reach further round the axis.
    for (const double size : {2.0 - t.size_hi, t.size_hi}) {
      const double wx = t.rk + size * px, wz = size * pz;
      // Inside the wedge when the angle from +X is at most `sector` (< 90 degrees):
      // x >= rho cos(sector), compared squared to spare the root and the arc tangent.
      if (wx >= 0.0 && wx * wx >= t.cos2_sector * (wx * wx + wz * wz)) continue;
      const double a = std::abs(std::atan2(wz, wx));
      if (a <= t.sector) continue;
      res.ok = false;
      if (std::abs(flat.points[v].y()) < 1e-12 * t.length) {  // the vein reaches over the axis
        res.vein_crosses = true;
        res.open_crosses = res.open_crosses || state_open;
      }
      const double fx = std::clamp(flat.points[v].x() / t.length, 0.0, 1.0);
      const size_t bin = static_cast<size_t>(std::lround(fx * (t.stations - 1)));
      res.excess[bin] = std::max(res.excess[bin], a / t.sector);
    }
  }
}

/// The wedge test of a petal whose open and closed meshes are posed from `flat`, its closed
/// chord at `chord` from the axis.
Wedges wedges(const WedgeTest& t, const FlatSheet& flat, const core::TriangleMesh& open_mesh, const core::TriangleMesh& closed_mesh,
              double chord) {
  Wedges res;
  res.excess.assign(t.stations, 0.0);
  // Every bloom state, not just the two ends: Eq. 2 moves the vertices on straight lines
  // and Eq. 3 turns the petal, so states in between can reach further.
  core::TriangleMesh mid = open_mesh;
  for (double x : {0.0, 0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7, 0.8, 0.9, 1.0, t.state}) {
    const bool state_open = x == 1.0;
    for (size_t i = 0; i < mid.positions.size(); ++i) mid.positions[i] = (1.0 - x) * closed_mesh.positions[i] + x * open_mesh.positions[i];
    for (double c : {0.0, t.close_jitter})
      for (double o : {-t.open_jitter, t.open_jitter})
        check_wedge(t, flat, mid, (1.0 - x) * (chord + c) + x * std::max(0.0, t.openk + o), state_open, res);
  }
  return res;
}

/// Spread each station's excess to its neighbours as factors below 1; after several tries
/// one factor for the whole petal, by the worst excess.
std::vector<double> factors(const std::vector<double>& ex, int attempt) {
  std::vector<double> f(ex.size(), 1.0);
  if (attempt >= 7) {
    const double worst = *std::max_element(ex.begin(), ex.end());
    std::fill(f.begin(), f.end(), 0.9 / std::max(worst, 1.0));
  }
  for (size_t b = 0; b < ex.size(); ++b) {
    if (ex[b] <= 0.0) continue;
    for (int d = -4; d <= 4; ++d) {
      const long c = static_cast<long>(b) + d;
      if (c >= 0 && c < static_cast<long>(f.size())) f[c] = std::min(f[c], 0.95 / ex[b]);
    }
  }
  return f;
}

// --- the attempt loop ---

/// The layer's petal as the tries leave it.
struct LayerPetal {
  FlatSheet flat;
  Rigging rig;
  Sheet open, closed;
  PoseParams po, pc;         ///< the open and the closed pose
  double chord_angle = 0.0;  ///< rad, the closed chord from the axis (d_a of Eq. 3)
  bool in_wedges = false;    ///< every petal proved inside its own wedge
};

/// Poses the try's flat sheet open (its vein bent by `bend`) and closed round the bud.
void pose_petal(const LayersSpec& s, const LayerTry& t, double bend, const core::Random& r, int attempt, LayerPetal& p) {
  p.rig = rigging_weights(p.flat, s.omega);
  p.po = PoseParams{};
  p.po.curl = curl_from_weight(s.omega, 0.5 * p.flat.width);
  p.po.wave = s.in.P.num("petal.wave");
  p.po.wave_phase = r.fork(attempt).uniform(0.0, 2.0 * core::kPi);
  p.open = pose_sheet(p.flat, p.rig, open_vein(t.op.length, 0.5 + bend), p.po);
  p.pc = p.po;
  p.pc.curl = std::max(p.po.curl, 0.95 / std::max(t.bud_rk, 1e-9));  // closed petals wrap the bud
  p.pc.wave = 0.3 * p.po.wave;
  p.closed = pose_sheet(p.flat, p.rig, bud_vein(t.prof, p.chord_angle), p.pc);
}

// The outline is searched on the sheet's outline and vein points alone (sheet_probe),
// and meshed once it fits; the mesh is tested again, and if it still leaves its wedge the
// search goes on with meshes. A petal narrowed by a try is then its meshed sheet narrowed
// across (the same outline to within the blend between stations) while no station has
// lost more than half its width; beyond that it is meshed again, as the triangles would
// grow too thin.
LayerPetal fit_petal(const LayersSpec& s, const Ring& g, const WedgeTest& wt, LayerTry& t, const core::Random& r) {
  const int n = g.n;
  SheetOutline& out = t.out;
  const OutlineParams& op = t.op;
  LayerPetal p;
  p.in_wedges = n < 2;
  double bend = s.in.P.num("petals.central_curve") - 0.5;  // softened if the vein would cross the axis
  const double mesh_size = s.in.P.num("petal.mesh_size") * op.length;
  bool probing = n >= 2;
  FlatSheet meshed;
  std::vector<double> since_meshed;  // the narrowing since, a station
  for (int attempt = 0; attempt < 14; ++attempt) {
    if (attempt == 13) probing = false;  // the last try is a mesh, whatever it shows
    if (probing) {
      p.flat = sheet_probe(out, op, mesh_size);
    } else if (since_meshed.empty() || *std::min_element(since_meshed.begin(), since_meshed.end()) < 0.5) {
      meshed = mesh_sheet(out, op, mesh_size);
      since_meshed.assign(out.x.size(), 1.0);
      p.flat = meshed;
    } else {
      p.flat = narrowed(meshed, out.x, since_meshed);
      p.flat.width = std::max(out.max_width(), 1e-12);  // as mesh_sheet gives the outline
    }
    pose_petal(s, t, bend, r, attempt, p);
    if (n < 2) break;
    const Wedges wd = wedges(wt, p.flat, p.open.mesh, p.closed.mesh, p.chord_angle);
    if (wd.ok && probing) {  // the outline fits: the same try again, on its mesh
      probing = false;
      --attempt;
      continue;
    }
    if (wd.ok) {
      p.in_wedges = true;
      break;
    }
    if (wd.vein_crosses) {  // no width fits: the vein itself reaches over the centre
      if (wd.open_crosses) bend *= 0.6;  // open: curl the tip in less
      else {                             // closing or closed: keep the bud's tips further out
        t.tip_frac = std::min(0.9, t.tip_frac * 1.8);
        t.prof = bud_profile(op.length, g.rk, s.close0, t.bud_rk, s.bud_pos, t.tip_frac);
      }
      continue;
    }
    const std::vector<double> f = factors(wd.excess, attempt);
    for (size_t b = 0; b < f.size(); ++b) {
      out.right[b] *= f[b];
      out.left[b] *= f[b];
      if (!probing) since_meshed[b] *= f[b];
    }
  }
  return p;
}

// --- the regathered bud ---

/// The closed petal and its chord angle.
using ClosedPetal = std::pair<Sheet, double>;

// Beyond the paper: a circle wider than (0.7 L + base radius) / 1.88 leaves the petal no
// length to rise to it (Fig. 10's vein must climb to the circle and turn in above it), and
// the closed petal lies flat; this happens where wide petals (a camellia's, a rose's)
// grew the circle to fit round it. The outline and the open petal stay as they are; the
// bud is made again on the circle the petal can climb, each petal gathered across (its
// closed shape narrower than its open one, station by station) to its share of that
// circle and further where it leaves its wedge. Eq. 2 blends the gathered closed shape
// into the full open one. If no gathering keeps every bloom state in its wedge, or the
// regathered layer fails the exact test below, the flat bud stays. The layer's outline
// is settled with the paper's bud first and the regathered one only swapped in after, and
// only where a closed state is shown (a bud, a flower part open, a bloom), so the open
// flower is the same either way.
std::optional<ClosedPetal> regather_bud(const LayersSpec& s, const Ring& g, const WedgeTest& wt, const LayerTry& t, const LayerPetal& p,
                                        double climbable) {
  const SheetOutline& out = t.out;
  double tf = 0.12;
  std::vector<Vec2> prof2 = bud_profile(t.op.length, g.rk, s.close0, climbable, s.bud_pos, tf);
  std::vector<double> gather(out.x.size(), 1.0);
  for (size_t i = 0; i < out.x.size(); ++i) {
    const double room = 0.92 * (core::kPi / g.share) * profile_radius(prof2, out.x[i]);
    const double h = std::max(out.right[i], out.left[i]);
    if (h > room) gather[i] = room / h;
  }
  PoseParams pc2 = p.pc;
  pc2.curl = std::max(p.po.curl, 0.95 / climbable);
  for (int attempt = 0; attempt < 10; ++attempt) {
    const FlatSheet gathered = narrowed(p.flat, out.x, gather);
    double chord2 = 0.0;
    Sheet closed2 = pose_sheet(gathered, p.rig, bud_vein(prof2, chord2), pc2);
    const Wedges wd = wedges(wt, p.flat, p.open.mesh, closed2.mesh, chord2);
    if (wd.ok) return std::optional<ClosedPetal>(std::in_place, std::move(closed2), chord2);
    if (wd.vein_crosses) {
      if (wd.open_crosses) break;
      tf = std::min(0.9, tf * 1.8);
      prof2 = bud_profile(t.op.length, g.rk, s.close0, climbable, s.bud_pos, tf);
      continue;
    }
    const std::vector<double> f = factors(wd.excess, attempt);
    for (size_t b = 0; b < f.size(); ++b) gather[b] *= f[b];
  }
  return std::nullopt;
}

// --- the petals' placement and the exact layer test ---

/// Adds the petals of the layer just added (layer g.k) to the plant, each closed at
/// `chord_angle` and open at the layer's angle, with their random turns and sizes.
void place_petals(const LayersSpec& s, const Ring& g, double chord_angle, core::Random& rl, flower::Plant& plant, PetalSet& set) {
  const ParamSet& P = s.in.P;
  const double u = s.in.u;
  const int k = g.k;
  for (int j = 0; j < g.n; ++j) {
    const int index = static_cast<int>(set.petals.size());
    PetalPlacement pl;
    pl.layer = k;
    pl.azimuth = g.az[j];
    // Closed petals only open a little at random: turning inward would push the tips of a
    // closed bud across its axis into their neighbours.
    pl.close = chord_angle + std::abs(core::deg_to_rad(rl.jitter(P.num("petals.close_random"))));
    pl.open = std::max(0.0, g.openk + core::deg_to_rad(rl.jitter(P.num("petals.open_random"))));
    Organ o;
    o.kind = OrganKind::Petal;
    o.material = material(Vec3::Ones(), 0.5, true, set.layers[k].texture);
    o.parent = s.receptacle;
    const double size = 1.0 + rl.jitter(P.num("petals.size_random"));
    const double rad = s.golden ? g.rk + (s.r0 * 0.15) * (static_cast<double>(index) / std::max(1, s.total)) : g.rk;
    const double y = s.top_y + P.num("petals.center_height") * u + k * P.num("petals.delta_center") * u +
                     (s.golden ? index : j) * P.num("petals.delta_center_in") * u;
    o.local.translation = Vec3(rad * std::cos(pl.azimuth), y, rad * std::sin(pl.azimuth));
    o.local.scale = Vec3::Constant(size);
    o.attributes["layer"] = static_cast<double>(k);
    o.attributes["open_angle"] = core::rad_to_deg(pl.open);
    o.attributes["close_angle"] = core::rad_to_deg(pl.close);
    pl.organ = plant.add(std::move(o));
    set.petals.push_back(pl);
  }
}

/// True when no two petals of the layer just added (layer k, its last n petals) cross,
/// closed, half open or open.
bool layer_is_clear(const PetalSet& set, const flower::Plant& plant, int k, int n, double state) {
  if (n < 2) return true;
  const PetalLayer& L = set.layers[k];
  const size_t first = set.petals.size() - n;
  for (double x : {0.0, 0.5, 1.0, state}) {
    core::TriangleMesh shape = L.open;
    for (size_t i = 0; i < shape.positions.size(); ++i) shape.positions[i] = (1.0 - x) * L.closed.positions[i] + x * L.open.positions[i];
    std::vector<core::TriangleMesh> world(n);
    for (int j = 0; j < n; ++j) {
      const PetalPlacement& pl = set.petals[first + j];
      core::Transform t = plant.organs[pl.organ].local;
      t.rotation = ring_rotation(pl, x);
      world[j] = shape;
      world[j].transform(t.matrix());
    }
    for (int a = 0; a < n; ++a)
      for (int b = a + 1; b < n; ++b)
        if (core::meshes_intersect(world[a], world[b])) return false;
  }
  return true;
}

/// Gives the layer just added (layer k, its last n petals) another closed shape, the j-th of
/// its petals the closed angle close[j]; true unless `check` asks for the exact test and it
/// fails.
bool use_closed(PetalSet& set, flower::Plant& plant, int k, int n, const Sheet& closed, const std::vector<double>& close, bool check,
                double state) {
  PetalLayer& L = set.layers[static_cast<size_t>(k)];
  L.closed = closed.mesh;
  L.closed_vein = closed.vein;
  const size_t first = set.petals.size() - static_cast<size_t>(n);
  for (size_t j = first; j < set.petals.size(); ++j) {
    set.petals[j].close = close[j - first];
    plant.organs[static_cast<size_t>(set.petals[j].organ)].attributes["close_angle"] = core::rad_to_deg(set.petals[j].close);
  }
  return !check || layer_is_clear(set, plant, k, n, state);
}

/// Swaps the regathered bud into the layer just added, its petals' closed angles turned with
/// its chord; back to the paper's bud (`paper_closed`, at `chord_angle`) if a golden spiral's
/// layer then fails the exact test.
void swap_in_regathered(const LayersSpec& s, const Ring& g, const ClosedPetal& regathered, const Sheet& paper_closed, double chord_angle,
                        flower::Plant& plant, PetalSet& set) {
  const int n = g.n;
  std::vector<double> paper;  // the closed angles with the paper's bud
  for (size_t j = set.petals.size() - static_cast<size_t>(n); j < set.petals.size(); ++j) paper.push_back(set.petals[j].close);
  const double turn = regathered.second - chord_angle;
  std::vector<double> turned;
  for (const double a : paper) turned.push_back(a + turn);
  if (!use_closed(set, plant, g.k, n, regathered.first, turned, s.golden, s.state))
    use_closed(set, plant, g.k, n, paper_closed, paper, false, s.state);
}

/// Layer k. A layer is built, checked with exact intersection tests, and built again narrower
/// if neighbouring petals still cross (the wedge test is a fast first answer).
void build_layer(const LayersSpec& s, int k, core::Random& rl, flower::Plant& plant, PetalSet& set) {
  const Ring g = layer_ring(s, k, set.petals.size());
  const int n = g.n;
  const core::Random rl_saved = rl;
  for (double narrow = 1.0;; narrow *= 0.85) {
    rl = rl_saved;
    core::Random r = s.in.root.fork(100 + k);
    LayerTry t = layer_try(s, g, narrow, r);
    const WedgeTest wt = wedge_test(s, g, t);
    const LayerPetal p = fit_petal(s, g, wt, t, r);
    // The bud the petal can climb to (see regather_bud).
    const double climbable = std::max((0.7 * t.op.length + g.rk) / 1.88, g.rk + 1e-6);
    std::optional<ClosedPetal> regathered;
    if (s.state < 1.0 && n >= 2 && p.in_wedges && t.bud_rk > climbable) regathered = regather_bud(s, g, wt, t, p, climbable);
    PetalLayer layer;
    layer.open = p.open.mesh;
    layer.closed = p.closed.mesh;
    layer.open_vein = p.open.vein;
    layer.closed_vein = p.closed.vein;
    layer.texture = std::make_shared<const core::Image>(petal_texture(p.flat, s.tp, r));
    set.layers.push_back(std::move(layer));
    place_petals(s, g, p.chord_angle, rl, plant, set);
    // Petals inside disjoint convex wedges about the axis cannot cross, so the exact test is
    // needed only where the wedge test gave up, or where the petals of a golden spiral sit
    // at radii other than the one the wedge test used.
    if (narrow < 0.3 || (p.in_wedges && !s.golden) || layer_is_clear(set, plant, k, n, s.state)) {
      if (regathered) swap_in_regathered(s, g, *regathered, p.closed, p.chord_angle, plant, set);
      return;
    }
    plant.organs.resize(plant.organs.size() - n);
    set.petals.resize(set.petals.size() - n);
    set.layers.pop_back();
  }
}

}  // namespace

PetalSet build_petals(const BuildInputs& in, int receptacle, double top_y, double state, flower::Plant& plant) {
  const LayersSpec s = layers_spec(in, receptacle, top_y, state);
  PetalSet set;
  set.rim_r = s.r0;
  core::Random rl = in.root.fork(5);
  for (int k = 0; k < in.P.integer("petals.layer_num"); ++k) build_layer(s, k, rl, plant, set);
  if (set.petals.empty()) throw InputError("petals.layer_x_num: the petal layers hold no petals");
  return set;
}

}  // namespace anthesis::procedural::detail
