#pragma once
// Small plants for tests: a few organs with parents, transforms, a texture and attributes.
#include <memory>

#include "core/bspline.h"
#include "core/shapes.h"
#include "flower/plant.h"

namespace anthesis::test {

/// A torus (radii 2 and 1) from a swept closed circle, n segments around and m across.
inline core::TriangleMesh torus(int n, int m) {
  core::TriangleMesh t;
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < m; ++j) {
      const double a = 2 * core::kPi * i / n, b = 2 * core::kPi * j / m;
      t.add_vertex(core::Vec3((2 + std::cos(b)) * std::cos(a), std::sin(b), (2 + std::cos(b)) * std::sin(a)));
    }
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < m; ++j) {
      const int a = i * m + j, b = ((i + 1) % n) * m + j, c = ((i + 1) % n) * m + (j + 1) % m, d = i * m + (j + 1) % m;
      t.add_triangle(a, c, b);
      t.add_triangle(a, d, c);
    }
  return t;
}


inline flower::Plant small_plant() {
  using namespace anthesis::core;
  flower::Plant p;
  p.name = "test plant";
  flower::Organ stem;
  stem.kind = flower::OrganKind::Stem;
  Polyline axis;
  for (int i = 0; i <= 5; ++i) axis.points.emplace_back(0.0, 0.02 * i, 0.0);
  stem.mesh = sweep_tube(axis, {0.002}, {.segments = 8});
  stem.skeleton = axis;
  stem.material.base_color = Vec4(0.1, 0.4, 0.1, 1.0);
  stem.attributes["height"] = 0.1;
  stem.attributes["note"] = std::string("made by a test");
  stem.attributes["flag"] = true;
  stem.attributes["list"] = std::vector<double>{1.0, 2.5};
  const int s = p.add(stem);
  flower::Organ rec;
  rec.kind = flower::OrganKind::Receptacle;
  rec.mesh = ellipsoid(Vec3(0.004, 0.003, 0.004), Vec3::Zero(), 6, 8);
  rec.parent = s;
  rec.local.translation = Vec3(0, 0.1, 0);
  rec.material.base_color = Vec4(0.3, 0.5, 0.1, 1.0);
  const int r = p.add(rec);
  auto tex = std::make_shared<const Image>(Image(8, 4, Vec4(0.9, 0.2, 0.5, 1.0)));
  for (int i = 0; i < 3; ++i) {
    flower::Organ petal;
    petal.kind = flower::OrganKind::Petal;
    std::vector<Vec3> net;
    for (int a = 0; a < 4; ++a)
      for (int b = 0; b < 4; ++b) net.emplace_back(0.01 * a, 0.002 * a * b * 0.1, 0.005 * (b - 1.5));
    petal.mesh = BSplineSurface(net, 4, 4).tessellate(6, 5);
    petal.parent = r;
    petal.local.translation = Vec3(0.002, 0.001, 0);
    petal.local.rotation = Quat(Eigen::AngleAxisd(2.0 * kPi * i / 3, Vec3::UnitY()));
    petal.local.scale = Vec3(1.0, 1.0, 1.1);
    petal.material.texture = tex;
    petal.material.base_color = Vec4(1, 1, 1, 1);
    petal.material.double_sided = true;
    petal.material.roughness = 0.4;
    p.add(petal);
  }
  p.inflorescence.flowers.push_back({"flower.0", r});
  return p;
}

}  // namespace anthesis::test
