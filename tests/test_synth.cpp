// Simulated CT against its ground truth: label volumes against organ volumes, the CT's
// iso-surface against the source surface, petals pressed into contact, the user session.
#include <gtest/gtest.h>

#include <cmath>
#include <unordered_map>

#include <nlohmann/json.hpp>

#include "core/error.h"
#include "core/shapes.h"
#include "eval/distance.h"
#include "procedural/assembly.h"
#include "procedural/presets.h"
#include "render/render.h"
#include "synth/ct.h"
#include "synth/photo.h"
#include "test_util.h"

namespace anthesis::synth {
namespace {

using core::Vec3;
using flower::OrganKind;

flower::Organ organ(OrganKind kind, core::TriangleMesh mesh) {
  flower::Organ o;
  o.kind = kind;
  o.mesh = std::move(mesh);
  return o;
}

// A flat square sheet of side `side` (m) about `centre`, normal `n`, as a grid of triangles.
core::TriangleMesh sheet(double side, const Vec3& centre, const Vec3& n, int cells = 20) {
  const Vec3 u = n.unitOrthogonal(), v = n.normalized().cross(u);
  core::TriangleMesh m;
  for (int b = 0; b <= cells; ++b)
    for (int a = 0; a <= cells; ++a) m.add_vertex(centre + side * ((a / double(cells) - 0.5) * u + (b / double(cells) - 0.5) * v));
  for (int b = 0; b < cells; ++b)
    for (int a = 0; a < cells; ++a) {
      const int i = b * (cells + 1) + a;
      m.add_triangle(i, i + 1, i + cells + 2);
      m.add_triangle(i, i + cells + 2, i + cells + 1);
    }
  return m;
}

CtOptions quiet() {
  CtOptions o;
  o.noise = 0;
  o.psf_sigma = 0;
  o.head_only = false;
  return o;
}

TEST(SynthCt, LabelVoxelsMatchOrganVolumes) {
  flower::Plant p;
  p.organs.push_back(organ(OrganKind::Receptacle, core::icosphere(0.005, 5, Vec3(0, 0, 0))));
  // A tilted sheet, so its slab does not fall on whole voxel layers.
  p.organs.push_back(organ(OrganKind::Petal, sheet(0.02, Vec3(0.0, 0.012, 0.0), Vec3(0.3, 1.0, 0.2))));
  const CtScan s = simulate_ct(p, quiet());
  ASSERT_EQ(s.organs.size(), 2u);
  const double voxel3 = std::pow(0.2, 3);
  for (const OrganTruth& t : s.organs) {
    EXPECT_NEAR(static_cast<double>(t.voxels) * voxel3, t.volume_mm3, 0.03 * t.volume_mm3) << t.name;
  }
  EXPECT_NEAR(s.organs[0].volume_mm3, 4.0 / 3.0 * core::kPi * 125.0, 0.01 * 4.0 / 3.0 * core::kPi * 125.0);
  // The slab of a sheet: area x thickness plus its half-round rim (pi/8 t^2 a mm of boundary).
  EXPECT_NEAR(s.organs[1].volume_mm3, 400.0 * 0.45 + core::kPi / 8 * 80 * 0.45 * 0.45, 0.5);
  // Labels and the scan share the grid; the sphere's centre is bright, the corner air.
  EXPECT_TRUE(s.labels.grid.same_as(s.ct.grid));
  const Vec3 c = s.ct.grid.index_of(Vec3::Zero());
  const auto ic = static_cast<int64_t>(std::lround(c.x())), jc = static_cast<int64_t>(std::lround(c.y())),
             kc = static_cast<int64_t>(std::lround(c.z()));
  EXPECT_EQ(s.labels.at(ic, jc, kc), 1);
  EXPECT_NEAR(s.ct.at(ic, jc, kc), 0.80 * 4095, 2);
  EXPECT_NEAR(s.ct.at(0, 0, 0), 0.05 * 4095, 1);
}

TEST(SynthCt, EveryOrganOfAFlowerIsLabelledNearItsVolume) {
  for (const char* preset : {"tulip", "default"}) {
    if (test::kSanitized && std::string(preset) != "tulip") continue;  // one flower is every code path
    const flower::Plant p = procedural::generate_flower(procedural::preset_params(preset), 1);
    CtOptions o = quiet();
    o.head_only = true;
    const CtScan s = simulate_ct(p, o);
    const double voxel3 = std::pow(o.voxel, 3);
    int64_t labelled = 0;
    for (uint16_t l : s.labels.data) labelled += l ? 1 : 0;
    int64_t sum = 0;
    int checked = 0;
    for (const OrganTruth& t : s.organs) {
      sum += t.voxels;
      EXPECT_LE(t.voxels, t.filled) << t.name;
      if (t.kind == OrganKind::Stem || t.kind == OrganKind::Leaf) continue;
      // Every organ of the head fills its own volume (the union of its parts) within 3%.
      EXPECT_NEAR(static_cast<double>(t.filled) * voxel3, t.volume_mm3, 0.03 * t.volume_mm3) << preset << " " << t.name;
      // Petals keep their label nearly everywhere; a stamen's or pistil's base sunk into the
      // receptacle is labelled receptacle, which comes first in the plant.
      if (t.kind == OrganKind::Petal) {
        EXPECT_NEAR(static_cast<double>(t.voxels) * voxel3, t.volume_mm3, 0.03 * t.volume_mm3) << preset << " " << t.name;
      }
      ++checked;
    }
    EXPECT_EQ(sum, labelled);
    EXPECT_GT(checked, p.count(OrganKind::Petal));
  }
}

TEST(SynthCt, IsoSurfaceLiesWithinAVoxelOfTheSource) {
  flower::Plant p;
  p.organs.push_back(organ(OrganKind::Receptacle, core::icosphere(0.004, 5, Vec3(0, 0, 0))));
  CtOptions o;  // with the default blur and noise
  o.head_only = false;
  const CtScan s = simulate_ct(p, o);
  const double iso = 0.5 * (o.air + o.receptacle) * o.full_scale;
  const auto& g = s.ct.grid;
  double worst = 0, sum = 0;
  int n = 0;
  for (int64_t k = 0; k < g.dims[2]; ++k)
    for (int64_t j = 0; j < g.dims[1]; ++j)
      for (int64_t i = 0; i + 1 < g.dims[0]; ++i) {
        const double a = s.ct.at(i, j, k), b = s.ct.at(i + 1, j, k);
        if ((a < iso) == (b < iso)) continue;
        const Vec3 q = g.point_of(Vec3(static_cast<double>(i) + (iso - a) / (b - a), static_cast<double>(j), static_cast<double>(k)));
        const double d = std::abs(q.norm() - 4.0);
        worst = std::max(worst, d);
        sum += d;
        ++n;
      }
  ASSERT_GT(n, 1000);
  EXPECT_LT(sum / n, 0.25 * o.voxel);
  EXPECT_LT(worst, o.voxel);
}

TEST(SynthCt, PetalsPressedIntoContactLeaveNoAirBetween) {
  // Two parallel petals 1 mm apart (mid-surface to mid-surface): 0.55 mm of air between their faces.
  flower::Plant p;
  p.organs.push_back(organ(OrganKind::Petal, sheet(0.01, Vec3(0, 0, 0), Vec3(0, 1, 0))));
  p.organs.push_back(organ(OrganKind::Petal, sheet(0.01, Vec3(0, 0.001, 0), Vec3(0, 1, 0))));
  auto air_between = [](const CtScan& s) {
    // Voxels on the line between the two sheets' centre vertices that no organ fills.
    int air = 0;
    const auto& g = s.labels.grid;
    const double y0 = s.truth.organs[0].mesh.positions[220].y() * 1000, y1 = s.truth.organs[1].mesh.positions[220].y() * 1000;
    for (int n = 0; n <= 20; ++n) {
      const Vec3 idx = g.index_of(synth::ct_point(Vec3(0.1, y0 + (y1 - y0) * n / 20.0, 0.1) / 1000.0));
      air += s.labels.at(std::lround(idx.x()), std::lround(idx.y()), std::lround(idx.z())) == 0 ? 1 : 0;
    }
    return air;
  };
  CtOptions o = quiet();
  const CtScan apart = simulate_ct(p, o);
  EXPECT_GT(air_between(apart), 0);
  EXPECT_EQ(apart.pressed_vertices, 0);
  o.contact = true;
  const CtScan pressed = simulate_ct(p, o);
  EXPECT_EQ(air_between(pressed), 0);
  EXPECT_GT(pressed.pressed_vertices, 400);
  // The truth moved with the scan: the sheets' mid-surfaces are now one thickness apart.
  const double y0 = pressed.truth.organs[0].mesh.positions[220].y() * 1000, y1 = pressed.truth.organs[1].mesh.positions[220].y() * 1000;
  EXPECT_NEAR(y1 - y0, 0.9 * o.petal_thickness, 0.02);
  // Even with blur and noise the CT shows no dark gap there: the darkest voxel between the
  // centres is far above the air.
  o.noise = 0.015;
  o.psf_sigma = 0.5;
  const CtScan real = simulate_ct(p, o);
  double darkest = 1e9;
  const auto& g = real.ct.grid;
  for (double y = 0.1; y <= 0.9; y += 0.05) {
    const Vec3 idx = g.index_of(synth::ct_point(Vec3(0.1, y, 0.1) / 1000.0));
    darkest = std::min(darkest, static_cast<double>(real.ct.at(std::lround(idx.x()), std::lround(idx.y()), std::lround(idx.z()))));
  }
  EXPECT_GT(darkest, (o.air + 0.5 * (o.petal_surface - o.air)) * o.full_scale);
}

TEST(SynthCt, SessionGivesShaftPointsBeamCurvesAndHeadSeedsOnTheOrgans) {
  const flower::Plant p = procedural::generate_flower(procedural::preset_params("default"), 2);
  CtOptions o;
  o.noise = 0;
  const CtScan s = simulate_ct(p, o);
  const flower::CtSession& j = s.session;
  EXPECT_EQ(j.stamens.size(), static_cast<size_t>(p.count(OrganKind::Stamen)));
  EXPECT_EQ(j.pistils.size(), static_cast<size_t>(p.count(OrganKind::Pistil)));
  EXPECT_GE(j.stem.control_points.size(), 2u);
  for (const auto& st : j.stamens) {
    EXPECT_EQ(st.control_points.size(), 4u);
    EXPECT_EQ(st.head_seeds.size(), 1u);
  }
  int petals = 0;
  for (int i = 0; i < static_cast<int>(p.organs.size()); ++i) petals += flower::is_sheet(p.organs[static_cast<size_t>(i)].kind) &&
                                                                          p.organs[static_cast<size_t>(i)].kind != OrganKind::Leaf;
  EXPECT_EQ(static_cast<int>(j.petals.size()), petals);
  // Every clicked point lies on its petal (within a tenth of a voxel) and on its section.
  for (const auto& pe : j.petals) {
    int index = -1;
    for (int i = 0; i < static_cast<int>(p.organs.size()); ++i) {
      if (p.organ_name(i) == pe.organ) index = i;
    }
    ASSERT_GE(index, 0) << pe.organ;
    core::TriangleMesh m = p.world_mesh(index);
    for (Vec3& v : m.positions) v = synth::ct_point(v);  // the session is in the CT frame
    const eval::SurfaceDistance dist(m);
    EXPECT_EQ(pe.beam_curves.size(), 3u) << pe.organ;
    for (const auto& c : pe.beam_curves) {
      EXPECT_EQ(static_cast<int>(c.points.size()), CtOptions{}.beam_points);
      for (const Vec3& x : c.points) {
        EXPECT_LT(dist.distance(x), 0.02);
        if (c.section.type == flower::CtSection::Type::Ellipsoid) {
          EXPECT_NEAR((x - c.section.point).norm(), c.section.radii[0], 1e-6);
        } else {
          EXPECT_NEAR((x - c.section.point).dot(c.section.normal), 0.0, 1e-6);
        }
      }
    }
  }
}

TEST(SynthCt, SameSeedSameScanAndBadOptionsAreNamed) {
  flower::Plant p;
  p.organs.push_back(organ(OrganKind::Receptacle, core::icosphere(0.003, 3)));
  CtOptions o;
  o.head_only = false;
  const CtScan a = simulate_ct(p, o), b = simulate_ct(p, o);
  EXPECT_TRUE(a.ct == b.ct);
  o.seed = 2;
  EXPECT_FALSE(simulate_ct(p, o).ct == a.ct);
  o.voxel = 0;
  try {
    simulate_ct(p, o);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("ct.voxel"), std::string::npos) << e.what();
  }
  o.voxel = 0.01;
  o.max_dim = 100;
  try {
    simulate_ct(p, o);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("max_dim"), std::string::npos) << e.what();
  }
  EXPECT_THROW(simulate_ct(flower::Plant{}, CtOptions{}), InputError);
  o = CtOptions{};
  o.noise = std::nan("");
  EXPECT_THROW(simulate_ct(p, o), InputError);
}

}  // namespace
}  // namespace anthesis::synth

namespace anthesis::synth {
namespace {

// The plant with every organ a flat colour of its own, exact in sRGB bytes: organ i is
// (i + 1) * 7 in red, 200 in green, (i * 13) % 256 in blue.
flower::Plant id_coloured(const flower::Plant& p) {
  flower::Plant q = p;
  for (size_t i = 0; i < q.organs.size(); ++i) {
    auto& m = q.organs[i].material;
    m.texture.reset();
    m.base_color = core::Vec4(core::srgb_to_linear(((i + 1) * 7 % 256) / 255.0), core::srgb_to_linear(200 / 255.0),
                              core::srgb_to_linear((i * 13 % 256) / 255.0), 1.0);
    q.organs[i].mesh.colors.clear();
  }
  return q;
}

TEST(SynthPhoto, MasksAreExactlyTheRenderedPetals) {
  const flower::Plant p = procedural::generate_flower(procedural::preset_params("default"), 3);
  PhotoOptions o;
  o.width = test::cases(240, 120);
  o.height = test::cases(200, 100);
  o.elevation = 60;
  const Photo photo = simulate_photo(p, o);
  // The second render: flat colours, one ray a pixel through its centre.
  render::RenderOptions r;
  r.width = o.width;
  r.height = o.height;
  r.azimuth = o.azimuth;
  r.elevation = o.elevation;
  r.projection = render::Projection::Orthographic;
  r.frame_flowers = true;
  r.flat = true;
  r.antialias = 1;
  r.jitter = false;
  r.background = core::Vec4(0, 0, 0, 1);
  const core::Image flat = render::render_plant(id_coloured(p), r);
  int mismatches = 0, petal_pixels = 0;
  for (int y = 0; y < o.height; ++y)
    for (int x = 0; x < o.width; ++x) {
      const uint8_t* c = flat.pixel(x, y);
      int decoded = -1;
      if (c[1] == 200) {
        for (size_t i = 0; i < p.organs.size(); ++i)
          if (c[0] == (i + 1) * 7 % 256 && c[2] == i * 13 % 256) decoded = static_cast<int>(i);
      }
      mismatches += decoded != photo.organ[static_cast<size_t>(y) * o.width + x] ? 1 : 0;
    }
  EXPECT_EQ(mismatches, 0);
  // Each mask is white exactly where its petal is seen, and the visible counts add up.
  for (size_t n = 0; n < photo.petals.size(); ++n) {
    const core::Image m = photo.mask(n);
    int white = 0;
    for (int y = 0; y < o.height; ++y)
      for (int x = 0; x < o.width; ++x) {
        const bool on = m.pixel(x, y)[0] == 255;
        white += on;
        EXPECT_EQ(on, photo.organ[static_cast<size_t>(y) * o.width + x] == photo.petals[n].organ);
      }
    EXPECT_EQ(white, photo.petals[n].visible_pixels);
    EXPECT_LE(photo.petals[n].visible_pixels, photo.petals[n].silhouette_pixels);
    petal_pixels += white;
  }
  EXPECT_GT(petal_pixels, o.width * o.height / 20);
}

TEST(SynthPhoto, CentrePixelProjectsTheReceptacleTop) {
  const flower::Plant p = procedural::generate_flower(procedural::preset_params("tulip"), 1);
  for (bool ortho : {true, false}) {
    PhotoOptions o;
    o.width = test::cases(200, 100);
    o.height = test::cases(160, 80);
    o.orthographic = ortho;
    o.elevation = 75;
    o.azimuth = 20;
    const Photo photo = simulate_photo(p, o);
    // The ray through the centre pixel passes through the receptacle's top.
    Vec3 origin, dir;
    photo.camera.ray(photo.centre_pixel.x(), photo.centre_pixel.y(), origin, dir);
    const Vec3 q = photo.centre_point - origin;
    EXPECT_LT((q - q.dot(dir) * dir).norm(), 1e-9) << (ortho ? "orthographic" : "perspective");
    EXPECT_GT(photo.centre_pixel.x(), 0);
    EXPECT_LT(photo.centre_pixel.x(), o.width);
    // What that pixel sees is the flower's centre: receptacle, pistil or stamen, not a petal.
    const int seen = photo.organ[static_cast<size_t>(photo.centre_pixel.y()) * o.width + static_cast<size_t>(photo.centre_pixel.x())];
    ASSERT_GE(seen, 0);
    const auto k = p.organs[static_cast<size_t>(seen)].kind;
    EXPECT_TRUE(k == OrganKind::Receptacle || k == OrganKind::Pistil || k == OrganKind::Stamen) << p.organ_name(seen);
  }
}

TEST(SynthPhoto, OcclusionOrderAndVisibilityOfTwoPetals) {
  // Seen from straight above, an upper petal covers the left half of a lower one.
  flower::Plant p;
  p.organs.push_back(organ(OrganKind::Receptacle, core::icosphere(0.001, 2, Vec3(0.03, 0, 0.03))));
  p.organs.push_back(organ(OrganKind::Petal, sheet(0.02, Vec3(0, 0, 0), Vec3(0, 1, 0))));
  p.organs.push_back(organ(OrganKind::Petal, sheet(0.02, Vec3(-0.01, 0.002, 0), Vec3(0, 1, 0))));
  for (auto& o : p.organs) o.material.double_sided = true;
  PhotoOptions o;
  o.width = test::cases(300, 150);
  o.height = test::cases(300, 150);
  o.elevation = 90;
  const Photo photo = simulate_photo(p, o);
  ASSERT_EQ(photo.petals.size(), 2u);
  const PetalTruth& lower = photo.petals[0];
  const PetalTruth& upper = photo.petals[1];
  EXPECT_EQ(upper.layer, 0);
  EXPECT_TRUE(upper.occluded_by.empty());
  EXPECT_EQ(lower.layer, 1);
  ASSERT_EQ(lower.occluded_by.size(), 1u);
  EXPECT_EQ(lower.occluded_by[0], 2);
  EXPECT_NEAR(lower.visibility, 0.5, 0.02);
  EXPECT_NEAR(upper.visibility, 1.0, 1e-12);
  EXPECT_NEAR(lower.silhouette_pixels, upper.silhouette_pixels, 0.02 * upper.silhouette_pixels);
  const auto j = nlohmann::json::parse(photo.truth_json());
  EXPECT_EQ(j["petals"][0]["occluded_by"][0], "petal.1");
}

TEST(SynthPhoto, ClutterChangesOnlyTheBackground) {
  const flower::Plant p = procedural::generate_flower(procedural::preset_params("poppy"), 1);
  PhotoOptions o;
  o.width = test::cases(160, 96);
  o.height = test::cases(160, 96);
  const Photo plain = simulate_photo(p, o);
  o.clutter = true;
  const Photo busy = simulate_photo(p, o);
  EXPECT_EQ(plain.organ, busy.organ);
  int same_inside = 0, inside = 0, background_changed = 0, background = 0;
  for (int y = 1; y + 1 < o.height; ++y)
    for (int x = 1; x + 1 < o.width; ++x) {
      // Interior flower pixels (all neighbours flower too) are untouched by the background.
      bool interior = true;
      for (int dy = -1; dy <= 1; ++dy)
        for (int dx = -1; dx <= 1; ++dx) interior = interior && plain.organ[static_cast<size_t>(y + dy) * o.width + x + dx] >= 0;
      const bool bg = plain.organ[static_cast<size_t>(y) * o.width + x] < 0;
      const bool same = std::equal(plain.image.pixel(x, y), plain.image.pixel(x, y) + 3, busy.image.pixel(x, y));
      if (interior) {
        ++inside;
        same_inside += same;
      }
      if (bg) {
        ++background;
        background_changed += !same;
      }
    }
  ASSERT_GT(inside, 100);
  EXPECT_GE(same_inside, inside * 99 / 100);
  EXPECT_GT(background_changed, background * 9 / 10);
  EXPECT_EQ(busy.image.pixel(0, 0)[3], 255);
}

}  // namespace
}  // namespace anthesis::synth

#include "synth/scan.h"

namespace anthesis::synth {
namespace {

// The area fraction of a plant's surface that a reference scan sampled: triangles whose centre
// has a scan point on the same organ within 1.5 spacings.
double coverage(const flower::Plant& p, const PlantScan& s, double spacing) {
  const double r = 1.5 * spacing;
  std::unordered_map<int64_t, std::vector<Vec3>> grid;
  auto key = [&](const Vec3& q, int organ, int dx, int dy, int dz) {
    return ((static_cast<int64_t>(std::floor(q.x() / r)) + dx) * 73856093LL) ^ ((static_cast<int64_t>(std::floor(q.y() / r)) + dy) * 19349663LL) ^
           ((static_cast<int64_t>(std::floor(q.z() / r)) + dz) * 83492791LL) ^ (static_cast<int64_t>(organ) * 2654435761LL);
  };
  for (size_t n = 0; n < s.reference.positions.size(); ++n) {
    grid[key(s.reference.positions[n], s.reference_organ[n], 0, 0, 0)].push_back(s.reference.positions[n]);
  }
  double covered = 0, total = 0;
  for (int i = 0; i < static_cast<int>(p.organs.size()); ++i) {
    if (p.organs[static_cast<size_t>(i)].mesh.empty()) continue;
    core::TriangleMesh m = p.world_mesh(i);
    for (Vec3& v : m.positions) v *= 1000.0;
    for (int t = 0; t < m.triangle_count(); ++t) {
      const auto& tri = m.triangles[static_cast<size_t>(t)];
      const Vec3 c = (m.positions[tri[0]] + m.positions[tri[1]] + m.positions[tri[2]]) / 3.0;
      const double a = m.triangle_area(t);
      total += a;
      bool near = false;
      for (int dx = -1; dx <= 1 && !near; ++dx)
        for (int dy = -1; dy <= 1 && !near; ++dy)
          for (int dz = -1; dz <= 1 && !near; ++dz) {
            const auto it = grid.find(key(c, i, dx, dy, dz));
            if (it == grid.end()) continue;
            for (const Vec3& q : it->second) near = near || (q - c).norm() < r;
          }
      covered += near ? a : 0.0;
    }
  }
  return covered / total;
}

TEST(SynthScan, ReferencePointsLieOnTheSurfaceAndMissWhatIsHidden) {
  const flower::Plant p = procedural::generate_flower(procedural::preset_params("rose"), 1);
  ScanOptions o;
  o.spacing = 1.5;
  const PlantScan s = simulate_scan(p, o);
  core::TriangleMesh all;
  for (int i = 0; i < static_cast<int>(p.organs.size()); ++i) {
    if (p.organs[static_cast<size_t>(i)].mesh.empty()) continue;
    core::TriangleMesh m = p.world_mesh(i);
    for (Vec3& v : m.positions) v *= 1000.0;
    all.append(m);
  }
  const eval::SurfaceDistance surface(all);
  ASSERT_GT(s.reference.positions.size(), 2000u);
  EXPECT_EQ(s.reference.positions.size(), s.reference.normals.size());
  double worst = 0;
  for (const Vec3& q : s.reference.positions) worst = std::max(worst, surface.distance(q));
  EXPECT_LT(worst, 5 * o.noise);  // Gaussian noise: five standard deviations
  // Self-occlusion and triangulation shadows leave holes (the undersides of inner petals, the
  // sepals under the petals), and fewer views leave more.
  const double c9 = coverage(p, s, o.spacing);
  ScanOptions few = o;
  few.views = 1;
  const double c2 = coverage(p, simulate_scan(p, few), o.spacing);
  std::printf("reference covers %.1f%% of the rose's surface from 9 views, %.1f%% from 2\n", 100 * c9, 100 * c2);
  EXPECT_LT(c9, 0.98);
  EXPECT_GT(c9, 0.8);
  EXPECT_LT(c2, c9 - 0.15);
}

TEST(SynthScan, PartsAreBentScannedFromOneSideAndPlacedWithinBounds) {
  const flower::Plant p = procedural::generate_flower(procedural::preset_params("tulip"), 1);
  ScanOptions o;
  o.spacing = 0.5;
  const PlantScan s = simulate_scan(p, o);
  // Every organ but the stem and receptacle is a part; the cut order is a permutation.
  int expected = 0;
  for (const auto& organ : p.organs) expected += organ.kind != OrganKind::Stem && organ.kind != OrganKind::Receptacle;
  ASSERT_EQ(static_cast<int>(s.parts.size()), expected);
  std::vector<int> order;
  for (const PartScan& part : s.parts) order.push_back(part.cut_order);
  std::sort(order.begin(), order.end());
  for (int n = 0; n < expected; ++n) EXPECT_EQ(order[static_cast<size_t>(n)], n);
  for (const PartScan& part : s.parts) {
    ASSERT_GT(part.points.positions.size(), 10u) << part.name;
    const eval::SurfaceDistance surface(part.deformed);
    double worst = 0;
    int facing_away = 0;
    for (size_t n = 0; n < part.points.positions.size(); ++n) {
      worst = std::max(worst, surface.distance(part.points.positions[n]));
      facing_away += part.points.normals[n].z() <= 0;  // the scanner looks down -z
    }
    EXPECT_LT(worst, 5 * o.noise) << part.name;
    EXPECT_EQ(facing_away, 0) << part.name;
    // One side: the scan sees at most the area of the part's projection, so a sheet gets about
    // its area's worth of samples and never both faces (twice the area).
    if (flower::is_sheet(part.in_place.empty() ? OrganKind::Other : p.organs[static_cast<size_t>(part.organ)].kind)) {
      const double per_area = static_cast<double>(part.points.positions.size()) * o.spacing * o.spacing / part.deformed.area();
      EXPECT_LT(per_area, 1.05) << part.name;
      EXPECT_GT(per_area, 0.4) << part.name;
    }
    // The bend moves the tip by about bend x length, the base not at all.
    core::TriangleMesh straight = part.in_place;
    const core::Mat4 to_table = part.pose.inverse();
    double tip = 0;
    for (size_t n = 0; n < straight.positions.size(); ++n) {
      const Vec3 t = (to_table * straight.positions[n].homogeneous()).head<3>();
      tip = std::max(tip, (t - part.deformed.positions[n]).norm());
    }
    EXPECT_NEAR(tip, o.bend * part.length_mm, 0.01 * part.length_mm + 1e-6) << part.name;
    // The placement: a rotation within max_angle and a centre moved within max_offset.
    const core::Mat3 dr = part.pose.block<3, 3>(0, 0).transpose() * part.initial.block<3, 3>(0, 0);
    const double angle = core::rad_to_deg(Eigen::AngleAxisd(dr).angle());
    EXPECT_LE(angle, o.max_angle + 1e-9) << part.name;
    EXPECT_NEAR(angle, part.angle_deg, 1e-6) << part.name;
    const Vec3 c0 = part.pose.block<3, 1>(0, 3), c1 = part.initial.block<3, 1>(0, 3);
    EXPECT_LE((c1 - c0).norm(), o.max_offset + 1e-9) << part.name;
  }
  const auto j = nlohmann::json::parse(s.truth_json());
  EXPECT_EQ(j["parts"].size(), s.parts.size());
  EXPECT_EQ(j["units"], "mm");
}

TEST(SynthScan, BadOptionsAreNamed) {
  const flower::Plant p = procedural::generate_flower(procedural::preset_params("tulip"), 1);
  ScanOptions o;
  o.spacing = 0;
  try {
    simulate_scan(p, o);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("scan.spacing"), std::string::npos) << e.what();
  }
  EXPECT_THROW(simulate_scan(flower::Plant{}, ScanOptions{}), InputError);
}

}  // namespace
}  // namespace anthesis::synth

#include "io/mesh_io.h"

namespace anthesis::synth {
namespace {

TEST(SynthCt, AFileFromElsewhereScansWithItsPartsNamed) {
  if (test::kSanitized) GTEST_SKIP() << "a 0.6 m plant in 1 mm voxels: the scanner runs sanitized in the other SynthCt tests, the OBJ reader in fuzz_obj";
  const std::string data = test::shared_data();
  if (data.empty()) GTEST_SKIP() << "the shared real data folder is absent";
  flower::Plant p = io::read_plant(data + "/real/meshes/orchids/orchids.obj");
  p.scale_uniformly(0.01);  // the model is in centimetres
  EXPECT_EQ(p.count(OrganKind::Leaf), 4);  // "Leaf.00N"
  EXPECT_EQ(p.count(OrganKind::Stem), 1);  // "stalk"
  EXPECT_NEAR(p.bounds().max_extent(), 0.58, 0.02);
  CtOptions o;
  o.voxel = 1.0;
  o.head_only = false;
  o.noise = 0;
  const CtScan s = simulate_ct(p, o);
  for (const OrganTruth& t : s.organs) {
    if (t.kind != OrganKind::Leaf) continue;
    // Leaves 0.35 mm thick in 1 mm voxels: partial volume makes the count noisy, not biased.
    EXPECT_NEAR(static_cast<double>(t.filled), t.volume_mm3, 0.08 * t.volume_mm3) << t.name;
  }
}

}  // namespace
}  // namespace anthesis::synth
