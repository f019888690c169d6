#include "procedural/garden.h"

#include <tbb/parallel_for.h>

#include <cmath>
#include <string>

#include "core/error.h"
#include "core/random.h"
#include "procedural/assembly.h"
#include "procedural/presets.h"

namespace anthesis::procedural {

using core::Vec3;

const core::OptionTable<GardenOptions>& garden_option_table() {
  using O = GardenOptions;
  static const core::OptionTable<O> table = {
      {"count", &O::count, 1, 1000000, "", "Number of flowers"},
      {"seed", &O::seed, 0, 0, "", "Random seed"},
      {"size", &O::size, 0, 1e5, "m", "Side of the ground patch (0: from the count)"},
      {"variants", &O::variants, 1, 64, "", "Distinct flowers a preset"},
      {"spacing", &O::spacing, 1e-3, 10, "m", "Typical distance between neighbouring flowers"},
  };
  return table;
}

flower::Scene make_garden(const GardenOptions& opt) {
  core::check_options(opt, garden_option_table(), "garden: ");
  std::vector<GardenSpecies> species = opt.species;
  if (species.empty())
    for (const std::string& p : opt.presets) species.push_back({p, preset_params(p), 1.0});  // throws on unknown names
  if (species.empty()) throw InputError("garden: no presets or species given");
  double total = 0.0;
  bool even = true;
  for (const GardenSpecies& sp : species) {
    if (!(sp.weight > 0.0) || !std::isfinite(sp.weight))
      throw InputError("garden: species '" + sp.name + "' has weight " + std::to_string(sp.weight) + "; weights must be positive");
    if (sp.name.empty()) throw InputError("garden: a species has no name");
    total += sp.weight;
    even = even && sp.weight == species.front().weight;
  }
  flower::Scene scene;
  scene.name = "garden";
  const int np = static_cast<int>(species.size());
  const int nv = std::min(opt.variants, opt.count);
  scene.prototypes.resize(static_cast<size_t>(np) * nv + 1);
  // Prototypes are independent: generate them in parallel, each from its own seed.
  tbb::parallel_for(0, np * nv, [&](int k) {
    const int pi = k / nv, vi = k % nv;
    flower::Plant p = generate_flower(species[pi].params, opt.seed * 1000003ULL + static_cast<uint64_t>(k) * 7919ULL + 1);
    p.name = species[pi].name + "." + std::to_string(vi);
    scene.prototypes[k] = std::move(p);
  });
  const double side = opt.size > 0.0 ? opt.size : std::max(0.5, std::sqrt(static_cast<double>(opt.count)) * opt.spacing * 1.4);
  // Ground: a square patch.
  flower::Plant ground;
  ground.name = "ground";
  flower::Organ g;
  g.kind = flower::OrganKind::Other;
  const double h = 0.5 * side;
  g.mesh.positions = {Vec3(-h, 0, -h), Vec3(h, 0, -h), Vec3(h, 0, h), Vec3(-h, 0, h)};
  g.mesh.uvs = {core::Vec2(0, 0), core::Vec2(1, 0), core::Vec2(1, 1), core::Vec2(0, 1)};
  g.mesh.triangles = {{0, 2, 1}, {0, 3, 2}};
  g.mesh.compute_normals();
  g.material.base_color = core::Vec4(0.06, 0.07, 0.03, 1.0);
  g.material.roughness = 0.95;
  g.attributes["source_name"] = std::string("ground");
  ground.add(std::move(g));
  const int ground_index = np * nv;
  scene.prototypes[ground_index] = std::move(ground);
  scene.instances.push_back({ground_index, {}, "ground"});
  // Blossom clusters: each of one preset, flowers scattered about its centre.
  core::Random rng(opt.seed, 0x6172);
  const int per_cluster = 12;
  const int clusters = std::max(1, (opt.count + per_cluster - 1) / per_cluster);
  const double spread = opt.spacing * std::sqrt(static_cast<double>(per_cluster)) * 0.55;
  std::vector<Vec3> centres(clusters);
  std::vector<int> cluster_preset(clusters);
  for (int c = 0; c < clusters; ++c) {
    centres[c] = Vec3(rng.uniform(-h + spread, h - spread), 0.0, rng.uniform(-h + spread, h - spread));
    if (even) {
      cluster_preset[c] = static_cast<int>(rng.below(static_cast<uint32_t>(np)));
    } else {  // by weight
      double x = rng.uniform(0.0, total);
      int pick = 0;
      while (pick + 1 < np && x >= species[pick].weight) x -= species[pick++].weight;
      cluster_preset[c] = pick;
    }
  }
  for (int i = 0; i < opt.count; ++i) {
    const int c = i % clusters;
    flower::Scene::Instance inst;
    const int pi = cluster_preset[c];
    inst.prototype = pi * nv + static_cast<int>(rng.below(static_cast<uint32_t>(nv)));
    Vec3 pos = centres[c] + Vec3(rng.normal(0.0, spread), 0.0, rng.normal(0.0, spread));
    pos.x() = std::clamp(pos.x(), -h, h);
    pos.z() = std::clamp(pos.z(), -h, h);
    inst.transform.translation = pos;
    inst.transform.rotation = core::Quat(Eigen::AngleAxisd(rng.uniform(0.0, 2.0 * core::kPi), Vec3::UnitY()));
    inst.transform.scale = Vec3::Constant(1.0 + rng.jitter(0.12));
    inst.name = "flower." + std::to_string(i) + "." + species[pi].name;
    scene.instances.push_back(inst);
  }
  scene.check();
  return scene;
}

}  // namespace anthesis::procedural
