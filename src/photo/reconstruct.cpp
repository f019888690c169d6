// Petal meshes lifted from the photo onto the underlying surface, and the plant they make.
#include "photo/reconstruct.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <memory>

#include "core/check.h"
#include "core/error.h"
#include "core/planar_mesh.h"

namespace anthesis::photo {

namespace {

// Camera frame (pixels, o at the origin) to the plant's frame: R to +Y, the image's right kept
// as near +X as R allows, pixels to metres.
core::Mat4 plant_frame(const Vec3& axis, double metres_per_pixel) {
  const Vec3 y = axis.normalized();
  Vec3 x = Vec3::UnitX() - Vec3::UnitX().dot(y) * y;
  if (x.norm() < 1e-6) x = Vec3::UnitZ() - Vec3::UnitZ().dot(y) * y;
  x.normalize();
  const Vec3 z = x.cross(y);
  core::Mat4 m = core::Mat4::Identity();
  m.block<1, 3>(0, 0) = x.transpose() * metres_per_pixel;
  m.block<1, 3>(1, 0) = y.transpose() * metres_per_pixel;
  m.block<1, 3>(2, 0) = z.transpose() * metres_per_pixel;
  return m;
}

// Petal k's seen region meshed in the image and lifted along its rays onto the surface (camera
// frame); empty when even its straight-sided contour crosses itself.
core::TriangleMesh lifted_petal(PhotoFit& out, size_t k, const FitOptions& opt) {
  const Analysis& a = out.analysis;
  const Vec2 o = a.partition.centre;
  const PetalContour& pc = a.partition.petals[k];
  // The contour as traced; where its sides cross (traces meeting before o), with straight
  // sides; where even that crosses itself, the petal is left out.
  core::PlanarMesh pm;
  bool meshed = false;
  const std::vector<Vec2> loops[2] = {pc.contour, straight_contour(a.partition, k)};
  for (int attempt = 0; attempt < 2 && !meshed; ++attempt) {
    const double step = std::max(1.0, opt.mesh_edge * closed_length(loops[attempt]));
    core::PlanarMeshOptions mo;
    mo.max_edge = step * 1.5;
    try {
      pm = core::mesh_polygon(resample_loop(loops[attempt], std::max(8, static_cast<int>(std::lround(closed_length(loops[attempt]) / step)))), {}, mo);
      meshed = !pm.triangles.empty();
    } catch (const std::exception&) {
      meshed = false;  // CGAL's mesher refuses constraints that cross
    }
    if (meshed && attempt == 1) ++out.straightened;
  }
  core::TriangleMesh mesh;
  if (!meshed) return mesh;
  std::vector<std::optional<Vec3>> lifted(pm.points.size());
  for (size_t i = 0; i < pm.points.size(); ++i) lifted[i] = out.surface.lift(Vec2(pm.points[i].x() - o.x(), o.y() - pm.points[i].y()));
  // A ray that misses takes the depth of the nearest vertex that was lifted.
  for (size_t i = 0; i < pm.points.size(); ++i) {
    if (lifted[i]) {
      ++out.lifted;
      continue;
    }
    double best = std::numeric_limits<double>::infinity();
    double depth = 0;
    for (size_t j = 0; j < pm.points.size(); ++j)
      if (lifted[j] && (pm.points[j] - pm.points[i]).squaredNorm() < best) best = (pm.points[j] - pm.points[i]).squaredNorm(), depth = lifted[j]->z();
    lifted[i] = Vec3(pm.points[i].x() - o.x(), o.y() - pm.points[i].y(), depth);
    ++out.filled;
  }
  for (const std::optional<Vec3>& p : lifted) mesh.add_vertex(*p);
  mesh.triangles = pm.triangles;
  return mesh;
}

// The receptacle as a disc on the surface about o, reaching the median valley (where
// neighbouring petals part) and trimmed to the flower's silhouette, set back along -R by 1% of
// its reach so that it lies under the petals: it shows only where fitted petals do not meet
// (about a sunflower's disc, at a hibiscus's throat), and shows there what the photo does.
// Camera frame; its UVs are its pixels.
core::TriangleMesh disc_under_petals(const PhotoFit& out, const core::Image& photo, const BackgroundColour& bg) {
  const Analysis& a = out.analysis;
  const Vec2 o = a.partition.centre;
  std::vector<double> reach;
  for (int v : a.partition.valleys) {
    const Vec2 q = a.partition.silhouette[static_cast<size_t>(v)];
    if (const std::optional<Vec3> p = out.surface.lift(Vec2(q.x() - o.x(), o.y() - q.y()))) reach.push_back(out.surface.chart(*p).x());
  }
  double s = 0.3 * out.surface.length();
  if (!reach.empty()) {
    std::nth_element(reach.begin(), reach.begin() + static_cast<std::ptrdiff_t>(reach.size() / 2), reach.end());
    s = std::min(reach[reach.size() / 2], out.surface.length());
  }
  constexpr int kRings = 32, kSpokes = 128;
  core::TriangleMesh disc;
  const Vec3 back = -0.01 * s * out.surface.axis;
  disc.add_vertex(out.surface.at(0.0, 0.0) + back);
  for (int i = 1; i <= kRings; ++i)
    for (int j = 0; j < kSpokes; ++j) disc.add_vertex(out.surface.at(s * i / kRings, 2 * core::kPi * j / kSpokes) + back);
  auto ring = [](int i, int j) { return 1 + (i - 1) * kSpokes + (j % kSpokes); };
  for (int j = 0; j < kSpokes; ++j) disc.triangles.push_back({0, ring(1, j), ring(1, j + 1)});
  for (int i = 1; i < kRings; ++i)
    for (int j = 0; j < kSpokes; ++j) {
      disc.triangles.push_back({ring(i, j), ring(i + 1, j), ring(i + 1, j + 1)});
      disc.triangles.push_back({ring(i, j), ring(i + 1, j + 1), ring(i, j + 1)});
    }
  // Trimmed to the flower: a triangle whose middle projects off the segmentation, or onto a
  // pixel of the background's colour (a gap GrabCut joined to the flower), is left out, so the
  // gaps between a cosmos's petals stay open.
  const Segmentation& seg = a.segmentation;
  std::vector<core::Triangle> kept;
  for (const core::Triangle& t : disc.triangles) {
    const Vec3 mid = (disc.positions[static_cast<size_t>(t[0])] + disc.positions[static_cast<size_t>(t[1])] + disc.positions[static_cast<size_t>(t[2])]) / 3;
    const Vec2 q = project_to_image(mid, o);
    const int x = static_cast<int>(std::floor(q.x())), y = static_cast<int>(std::floor(q.y()));
    if (x < 0 || y < 0 || x >= seg.width || y >= seg.height || !seg.at(x, y)) continue;
    const uint8_t* c = photo.pixel(x, y);
    if (!bg.near(core::Vec3(c[0], c[1], c[2]), 2.0)) kept.push_back(t);
  }
  disc.triangles = std::move(kept);
  disc.remove_unused_vertices();
  return disc;
}

std::vector<Vec2> projected(const core::TriangleMesh& mesh, const Vec2& o) {
  std::vector<Vec2> out;
  for (const Vec3& c : mesh.positions) out.push_back(project_to_image(c, o));
  return out;
}

// How many of fitted petal k's vertices project outside its seen region (are hidden).
int hidden_vertices(const PhotoFit& out, size_t k) {
  const std::vector<Vec2>& contour = out.analysis.partition.petals[k].contour;
  int n = 0;
  for (const Vec2& p : projected(out.petal_meshes.petals[k], out.analysis.partition.centre)) n += inside_polygon(p, contour) ? 0 : 1;
  return n;
}

}  // namespace

std::vector<std::vector<Vec2>> fitted_outlines(const PhotoFit& fit) {
  std::vector<std::vector<Vec2>> out;
  const Vec2 o = fit.analysis.partition.centre;
  for (const core::TriangleMesh& m : fit.petal_meshes.petals) {
    if (m.empty()) continue;
    std::vector<Vec2> loop;
    for (int v : fit.petal_meshes.boundary) loop.push_back(project_to_image(m.positions[static_cast<size_t>(v)], o));
    out.push_back(std::move(loop));
  }
  return out;
}

PhotoFit fit_photo(const core::Image& photo, const flower::PhotoSession* session, const FitOptions& opt) {
  core::require_range("fit.diameter", opt.diameter, 1e-4, 100.0);
  core::require_range("fit.mesh_edge", opt.mesh_edge, 0.002, 0.2);
  core::require_range("fit.cone_reach", opt.cone_reach, 1.0, 3.0);
  const auto start = std::chrono::steady_clock::now();
  PhotoFit out;
  out.analysis = analyse_photo(photo, session, opt.analysis);
  const Analysis& a = out.analysis;
  if (!a.cone) throw InputError("photo: " + a.cone_error);
  out.surface = cone_revolution(*a.cone, opt.cone_reach);
  out.occlusion = detect_occlusion(a.partition, opt.occlusion);
  const std::vector<std::vector<double>>* weights = opt.occlusion_weights ? &out.occlusion.weights : nullptr;
  if (opt.refine_surface && a.partition.petals.size() >= 2) {
    out.surface_fit = fit_surface(out.surface, a.partition.petals, a.partition.centre, opt.surface, weights);
    out.surface = out.surface_fit.surface;
  }
  const Vec2 o = a.partition.centre;
  const double metres_per_pixel = opt.diameter / (2.0 * std::max(a.cone->major, 1.0));
  out.camera_to_plant = plant_frame(out.surface.axis, metres_per_pixel);
  // The photo with the background filled in: the receptacle's texture, and the lifted petals'
  // (their UVs are their pixels).
  auto texture = std::make_shared<const core::Image>(fill_background(photo, a.segmentation));
  // The background's colour off the flower, once: the disc's trimming and the textures use it.
  const BackgroundColour background = background_colour(photo, a.segmentation);

  flower::Plant& plant = out.plant;
  plant.name = "photo";
  {
    flower::Organ rec;
    rec.kind = flower::OrganKind::Receptacle;
    rec.mesh = disc_under_petals(out, photo, background);
    for (const Vec2& pixel : projected(rec.mesh, o)) rec.mesh.uvs.emplace_back(pixel.x() / photo.width, pixel.y() / photo.height);
    rec.mesh.transform(out.camera_to_plant);
    rec.mesh.compute_normals();
    rec.material.base_color = core::Vec4(1, 1, 1, 1);
    rec.material.texture = texture;
    rec.material.double_sided = true;
    plant.organs.push_back(std::move(rec));
  }
  if (opt.petals == PetalModel::fitted) {
    if (out.surface_fit.template_contour.empty()) {
      SurfaceFitOptions once = opt.surface;
      once.max_rounds = 0;  // the template and axes on the surface as it is
      out.surface_fit = fit_surface(out.surface, a.partition.petals, o, once, weights);
    }
    out.petal_meshes = fit_petal_meshes(out.surface, out.surface_fit, a.partition, opt.occlusion_weights ? out.occlusion : Occlusion{}, opt.petal_mesh);
    out.textures = texture_petals(photo, a.segmentation, background, a.partition, out.petal_meshes, opt.texture);
  }
  for (size_t k = 0; k < a.partition.petals.size(); ++k) {
    const PetalContour& pc = a.partition.petals[k];
    core::TriangleMesh mesh = opt.petals == PetalModel::fitted ? out.petal_meshes.petals[k] : lifted_petal(out, k, opt);
    if (mesh.empty()) {
      ++out.dropped;
      continue;
    }
    flower::Organ petal;
    petal.kind = flower::OrganKind::Petal;
    petal.material.double_sided = true;
    petal.material.base_color = core::Vec4(1, 1, 1, 1);
    mesh.uvs.clear();
    if (opt.petals == PetalModel::fitted) {
      petal.material.texture = out.textures.textures[k];
      mesh.uvs = out.textures.uvs;
      out.hidden_vertices += hidden_vertices(out, k);
    } else {
      petal.material.texture = texture;
      for (const Vec2& pixel : projected(mesh, o)) mesh.uvs.emplace_back(pixel.x() / photo.width, pixel.y() / photo.height);
    }
    mesh.transform(out.camera_to_plant);
    mesh.compute_normals();
    petal.mesh = std::move(mesh);
    petal.attributes["photo_petal"] = static_cast<double>(k);  // the partition's petal, so the analysis's
    petal.attributes["photo_tip_pixel"] = std::vector<double>{pc.tip.x(), pc.tip.y()};
    petal.parent = 0;
    plant.organs.push_back(std::move(petal));
  }
  out.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return out;
}

}  // namespace anthesis::photo
