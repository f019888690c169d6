#include "flower/scene.h"

#include <algorithm>
#include <string>

#include "core/error.h"
#include "core/simplify.h"

namespace anthesis::flower {

void Scene::check() const {
  for (const Plant& p : prototypes) p.check();
  for (const Instance& i : instances) {
    if (i.prototype < 0 || i.prototype >= static_cast<int>(prototypes.size()))
      throw InputError("scene: instance '" + i.name + "' uses prototype " + std::to_string(i.prototype) + ", which does not exist");
    if (!i.transform.is_finite()) throw InputError("scene: instance '" + i.name + "' has a non-finite transform");
  }
}

Plant Scene::flatten() const {
  check();
  Plant out;
  out.name = name;
  for (const Instance& inst : instances) {
    const Plant& p = prototypes[inst.prototype];
    const int offset = static_cast<int>(out.organs.size());
    for (const Organ& o : p.organs) {
      Organ c = o;
      if (c.parent < 0)
        c.local = compose(inst.transform, c.local);
      else
        c.parent += offset;
      out.organs.push_back(std::move(c));
    }
    for (const FlowerUnit& f : p.inflorescence.flowers) out.inflorescence.flowers.push_back({inst.name, f.root + offset});
  }
  return out;
}

std::vector<std::vector<int>> organs_by_material(const Plant& plant) {
  std::vector<std::vector<int>> groups;
  for (int i = 0; i < static_cast<int>(plant.organs.size()); ++i) {
    if (plant.organs[i].mesh.empty()) continue;
    auto it = std::find_if(groups.begin(), groups.end(), [&](const std::vector<int>& g) {
      return plant.organs[static_cast<size_t>(g.front())].material == plant.organs[static_cast<size_t>(i)].material;
    });
    if (it == groups.end())
      groups.push_back({i});
    else
      it->push_back(i);
  }
  return groups;
}

Plant level_of_detail(const Plant& plant, double ratio) {
  Plant out = plant;
  for (Organ& o : out.organs) {
    if (o.mesh.triangle_count() < 8) continue;
    core::SimplifyOptions opt;
    opt.ratio = ratio;
    opt.max_error = 0.05;
    // Open borders (petal outlines) are not locked: meshoptimizer then collapses a border vertex
    // only along the border, so an outline stays an outline, simplified. Locked, the outlines'
    // vertices held a sixteenth level at 8-20% of the triangles (daisy 12%); unlocked it is 6.1-6.3%,
    // within 1.3% of the diagonal of the full flower (Hausdorff; daisy, tulip, poppy, rose).
    opt.lock_border = false;
    const core::SimplifyResult r = core::simplify(o.mesh, opt);
    for (MorphTarget& t : o.morph_targets) {
      MorphTarget k;
      k.name = t.name;
      for (int v : r.kept) {
        k.positions.push_back(t.positions[v]);
        if (!t.normals.empty()) k.normals.push_back(t.normals[v]);
      }
      t = std::move(k);
    }
    o.mesh = r.mesh;
    o.mesh.compute_normals();
  }
  return out;
}

}  // namespace anthesis::flower
