#include "procedural/levels.h"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <memory>
#include <string>

#include "core/error.h"

namespace anthesis::procedural {

using core::Vec3;

namespace {

constexpr int kMinTrianglesForLevels = 64;

void check_level_options(const LevelOptions& opt) {
  double last = 1.0;
  for (double r : opt.ratios) {
    if (!(r > 0.0 && r < last)) throw InputError("levels: ratio " + std::to_string(r) + " is not in (0, 1) below the level before it");
    last = r;
  }
  const size_t switches = opt.ratios.size() + (opt.impostor ? 1 : 0);
  if (opt.coverage.size() != switches)
    throw InputError("levels: " + std::to_string(opt.coverage.size()) + " switching coverages for " + std::to_string(switches) +
                     " levels after the full one");
  last = 1e300;
  for (double c : opt.coverage) {
    if (!(c > 0.0 && c < last)) throw InputError("levels: switching coverage " + std::to_string(c) + " is not positive and decreasing");
    last = c;
  }
}

/// The plant with every texture (base colour and normal) replaced by its halved copy; copies
/// shared where the textures were.
flower::Plant with_halved_textures(const flower::Plant& plant) {
  flower::Plant out = plant;
  std::map<const core::Image*, std::shared_ptr<const core::Image>> done;
  auto halve = [&](std::shared_ptr<const core::Image>& tex) {
    if (!tex || tex->width <= 16 || tex->height <= 16) return;
    auto [it, inserted] = done.try_emplace(tex.get());
    if (inserted) it->second = std::make_shared<const core::Image>(core::halved(*tex));
    tex = it->second;
  };
  for (flower::Organ& o : out.organs) {
    halve(o.material.texture);
    halve(o.material.normal_texture);
  }
  return out;
}

/// The scene writer's primitives for a prototype, a draw call each when instanced.
int primitives_of(const flower::Plant& p) { return static_cast<int>(flower::organs_by_material(p).size()); }

/// An instance's bounding sphere on screen: the fraction of the screen's height it spans, and
/// whether it meets the view at all.
struct OnScreen {
  double coverage = 0.0;
  bool in_view = false;
};

class Viewer {
 public:
  explicit Viewer(const ViewCamera& c) : eye_(c.eye), aspect_(c.aspect) {
    forward_ = (c.target - c.eye).normalized();
    right_ = forward_.cross(Vec3::UnitY());
    if (right_.norm() < 1e-9) right_ = Vec3::UnitX();
    right_.normalize();
    up_ = right_.cross(forward_);
    tan_half_ = std::tan(c.fov * 3.14159265358979323846 / 360.0);
  }
  OnScreen see(const Vec3& centre, double radius) const {
    const Vec3 d = centre - eye_;
    const double z = d.dot(forward_);
    OnScreen s;
    s.coverage = radius / (std::max(z, radius) * tan_half_);
    // The sphere meets the frustum (a little generous at its corners).
    const double slack = radius * std::sqrt(1.0 + tan_half_ * tan_half_ * (1.0 + aspect_ * aspect_));
    s.in_view = z > -radius && std::abs(d.dot(up_)) <= z * tan_half_ + slack && std::abs(d.dot(right_)) <= z * tan_half_ * aspect_ + slack;
    return s;
  }

 private:
  Vec3 eye_, forward_, right_, up_;
  double aspect_ = 1.0, tan_half_ = 1.0;
};

/// Moves whole groups of instances (those of one flower at one level) one level coarser, the
/// smallest group first and into a level of that flower already drawn where there is one,
/// until the levels in use have at most `max_calls` primitives (or every flower is at its
/// coarsest). Coarser levels have fewer triangles, so a triangle budget stays met.
void limit_draw_calls(const std::vector<int>& prototype_of, const std::vector<std::vector<int>>& primitives, int max_calls,
                      std::vector<int>& level) {
  const size_t np = primitives.size();
  std::vector<std::vector<int>> count(np);
  for (size_t p = 0; p < np; ++p) count[p].assign(primitives[p].size(), 0);
  for (size_t i = 0; i < level.size(); ++i) ++count[static_cast<size_t>(prototype_of[i])][static_cast<size_t>(level[i])];
  auto calls = [&] {
    int c = 0;
    for (size_t p = 0; p < np; ++p)
      for (size_t l = 0; l < count[p].size(); ++l) c += count[p][l] > 0 ? primitives[p][l] : 0;
    return c;
  };
  std::vector<std::vector<int>> moved_to(np);
  for (size_t p = 0; p < np; ++p) moved_to[p].assign(primitives[p].size(), -1);
  while (calls() > max_calls) {
    // The smallest group with a coarser level of its flower in use; else the smallest at all.
    size_t bp = np, bl = 0;
    bool merges = false;
    for (size_t p = 0; p < np; ++p)
      for (size_t l = 0; l + 1 < count[p].size(); ++l) {
        if (count[p][l] == 0) continue;
        bool coarser_used = false;
        for (size_t k = l + 1; k < count[p].size(); ++k) coarser_used = coarser_used || count[p][k] > 0;
        if (bp == np || (coarser_used && !merges) || (coarser_used == merges && count[p][l] < count[bp][bl])) {
          bp = p, bl = l;
          merges = coarser_used;
        }
      }
    if (bp == np) break;  // every flower at its coarsest
    size_t to = bl + 1;
    if (merges)
      while (count[bp][to] == 0) ++to;
    count[bp][to] += count[bp][bl];
    count[bp][bl] = 0;
    moved_to[bp][bl] = static_cast<int>(to);
  }
  for (size_t i = 0; i < level.size(); ++i) {
    const size_t p = static_cast<size_t>(prototype_of[i]);
    while (moved_to[p][static_cast<size_t>(level[i])] >= 0) level[i] = moved_to[p][static_cast<size_t>(level[i])];
  }
}

}  // namespace

std::vector<flower::Plant> level_chain(const flower::Plant& plant, const LevelOptions& opt) {
  check_level_options(opt);
  std::vector<flower::Plant> out = {plant};
  for (size_t l = 0; l < opt.ratios.size(); ++l) {
    flower::Plant p = with_halved_textures(flower::level_of_detail(out.back(), opt.ratios[l] / (l == 0 ? 1.0 : opt.ratios[l - 1])));
    p.name = plant.name + ".lod" + std::to_string(l + 1);
    out.push_back(std::move(p));
  }
  if (opt.impostor) out.push_back(make_impostor(plant, opt.impostor_options));
  return out;
}

ViewCamera default_garden_camera(const flower::Scene& garden) {
  core::Bounds b;
  for (const flower::Scene::Instance& i : garden.instances) b.add(i.transform.translation);
  ViewCamera c;
  if (b.empty()) return c;
  const Vec3 centre = b.center();
  const double side = std::max(b.extent().x(), b.extent().z());
  c.eye = Vec3(centre.x(), 1.7, b.max.z() + std::max(1.0, 0.1 * side));
  c.target = Vec3(centre.x(), 0.0, centre.z());
  return c;
}

flower::Scene garden_levels(const flower::Scene& garden, const LevelOptions& opt, const ViewCamera& camera, int64_t budget_triangles,
                            int max_draw_calls, LevelReport* report) {
  garden.check();
  check_level_options(opt);
  if (!(camera.fov > 0.0 && camera.fov < 180.0) || !(camera.aspect > 0.0) || !camera.eye.allFinite() || !camera.target.allFinite() ||
      (camera.target - camera.eye).norm() < 1e-9)
    throw InputError("levels: the camera needs a finite eye apart from its target, a field of view in (0, 180) and a positive aspect");
  const size_t np = garden.prototypes.size();
  std::vector<std::vector<flower::Plant>> chains(np);
  tbb::parallel_for(size_t{0}, np, [&](size_t p) {
    const flower::Plant& proto = garden.prototypes[p];
    chains[p] = proto.triangle_count() < kMinTrianglesForLevels ? std::vector<flower::Plant>{proto} : level_chain(proto, opt);
  });
  std::vector<std::vector<int64_t>> tris(np);
  std::vector<double> radius(np);
  std::vector<Vec3> middle(np);
  for (size_t p = 0; p < np; ++p) {
    for (const flower::Plant& l : chains[p]) tris[p].push_back(l.triangle_count());
    const core::Bounds b = garden.prototypes[p].bounds();
    radius[p] = std::max(b.diagonal() / 2.0, 1e-9);
    middle[p] = b.center();
  }
  // Each instance on screen, and its level for a scale of the switching coverages.
  const Viewer viewer(camera);
  const size_t ni = garden.instances.size();
  std::vector<OnScreen> seen(ni);
  for (size_t i = 0; i < ni; ++i) {
    const flower::Scene::Instance& inst = garden.instances[i];
    const size_t p = static_cast<size_t>(inst.prototype);
    seen[i] = viewer.see(inst.transform.apply_point(middle[p]), radius[p] * inst.transform.scale.cwiseAbs().maxCoeff());
  }
  auto level_of = [&](size_t i, double scale) {
    const int levels = static_cast<int>(chains[static_cast<size_t>(garden.instances[i].prototype)].size());
    if (!seen[i].in_view) return levels - 1;
    int l = 0;
    while (l < levels - 1 && seen[i].coverage < opt.coverage[static_cast<size_t>(l)] * scale) ++l;
    return l;
  };
  auto total = [&](double scale) {
    int64_t t = 0;
    for (size_t i = 0; i < ni; ++i) t += tris[static_cast<size_t>(garden.instances[i].prototype)][static_cast<size_t>(level_of(i, scale))];
    return t;
  };
  double scale = 1.0;
  if (budget_triangles > 0 && total(scale) > budget_triangles) {
    const int64_t least = total(1e300);
    if (least > budget_triangles)
      throw InputError("levels: a budget of " + std::to_string(budget_triangles) + " triangles is below the " + std::to_string(least) +
                       " of every flower at its coarsest level");
    double lo = 1.0, hi = 2.0;
    while (total(hi) > budget_triangles) hi *= 2.0;
    for (int it = 0; it < 48; ++it) {
      const double mid = std::sqrt(lo * hi);
      (total(mid) > budget_triangles ? lo : hi) = mid;
    }
    scale = hi;
  }
  // The scene: a prototype a (flower, level) in use, in the order of the garden's prototypes.
  flower::Scene out;
  out.name = garden.name;
  std::vector<int> level(ni), prototype_of(ni);
  for (size_t i = 0; i < ni; ++i) {
    level[i] = level_of(i, scale);
    prototype_of[i] = garden.instances[i].prototype;
  }
  if (max_draw_calls > 0) {
    std::vector<std::vector<int>> primitives(np);
    for (size_t p = 0; p < np; ++p)
      for (const flower::Plant& l : chains[p]) primitives[p].push_back(primitives_of(l));
    limit_draw_calls(prototype_of, primitives, max_draw_calls, level);
  }
  std::vector<std::vector<int>> index(np);
  for (size_t p = 0; p < np; ++p) index[p].assign(chains[p].size(), -1);
  for (size_t i = 0; i < ni; ++i) index[static_cast<size_t>(prototype_of[i])][static_cast<size_t>(level[i])] = 0;
  LevelReport r;
  r.coverage_scale = scale;
  for (size_t p = 0; p < np; ++p)
    for (size_t l = 0; l < chains[p].size(); ++l) {
      if (index[p][l] < 0) continue;
      index[p][l] = static_cast<int>(out.prototypes.size());
      r.draw_calls += primitives_of(chains[p][l]);
      out.prototypes.push_back(std::move(chains[p][l]));
    }
  for (size_t i = 0; i < ni; ++i) {
    flower::Scene::Instance inst = garden.instances[i];
    const size_t p = static_cast<size_t>(inst.prototype), l = static_cast<size_t>(level[i]);
    inst.prototype = index[p][l];
    out.instances.push_back(inst);
    r.triangles += tris[p][l];
    r.full_triangles += tris[p][0];
    if (seen[i].in_view) r.triangles_in_view += tris[p][l];
    if (r.instances_per_level.size() <= l) r.instances_per_level.resize(l + 1, 0);
    ++r.instances_per_level[l];
  }
  if (report) *report = r;
  return out;
}

}  // namespace anthesis::procedural
