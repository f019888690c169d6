// Paper 001's petal meshes (Sec. 4.3-4.5): the mean value encoding's deformation, the joint
// and individual fits, occlusion, and each petal against the simulated photo's truth.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "photo/reconstruct.h"
#include "photo_truth.h"
#include "procedural/assembly.h"
#include "procedural/presets.h"
#include "synth/photo.h"
#include "test_util.h"

namespace anthesis::photo {
namespace {

using test_truth::camera_pixels;

double mean_nearest(const std::vector<Vec3>& from, const std::vector<Vec3>& to) {
  double sum = 0;
  for (const Vec3& p : from) {
    double best = 1e300;
    for (const Vec3& q : to) best = std::min(best, (p - q).squaredNorm());
    sum += std::sqrt(best);
  }
  return from.empty() ? 0.0 : sum / static_cast<double>(from.size());
}

struct PetalScores {
  int petals = 0;
  double worst = 0;  ///< the worst petal's Chamfer distance, fraction of the diameter
  double mean = 0;
};

// Each fitted petal's Chamfer distance (the mean of both ways' mean nearest distances, camera
// pixels) to the true petal its photo region shows, as a fraction of the flower's diameter
// (twice the cone's major axis).
PetalScores score_petals(const synth::Photo& ph, const flower::Plant& truth, const PhotoFit& f, size_t stride = 1) {
  PetalScores s;
  const core::Mat4 to_camera = f.camera_to_plant.inverse();
  const double diameter = 2.0 * f.analysis.cone->major;
  for (const flower::Organ& organ : f.plant.organs) {
    if (organ.kind != flower::OrganKind::Petal) continue;
    const auto k = static_cast<size_t>(std::get<double>(organ.attributes.at("photo_petal")));
    const int t = test_truth::organ_of(ph, f.analysis.partition.petals[k]);
    if (t < 0) continue;
    std::vector<Vec3> mine, theirs;
    for (size_t v = 0; v < organ.mesh.positions.size(); v += stride) mine.push_back((to_camera * organ.mesh.positions[v].homogeneous()).head<3>());
    const core::TriangleMesh world = truth.world_mesh(t);
    for (size_t v = 0; v < world.positions.size(); v += stride) theirs.push_back(camera_pixels(ph, world.positions[v]));
    const double chamfer = 0.5 * (mean_nearest(mine, theirs) + mean_nearest(theirs, mine)) / diameter;
    s.worst = std::max(s.worst, chamfer);
    s.mean += chamfer;
    ++s.petals;
  }
  if (s.petals) s.mean /= s.petals;
  return s;
}

using test_truth::Case;
using test_truth::simulated;

// The cosmos at 45 degrees and its fit with the default options, made once for the tests that
// share it (under the sanitizers a fit takes seconds).
struct CosmosFit {
  Case c;
  PhotoFit fit;
};

const CosmosFit& cosmos_45() {
  static const CosmosFit shared = [] {
    CosmosFit f;
    f.c = simulated("cosmos", 45, test::cases(400, 240));
    f.fit = fit_photo(f.c.photo.image, &f.c.photo.session);
    return f;
  }();
  return shared;
}

TEST(PhotoPetalMesh, JointFitFallsAndEachPetalMeetsItsContour) {
  const PhotoFit& f = cosmos_45().fit;
  const PetalMeshFit& m = f.petal_meshes;
  ASSERT_EQ(m.petals.size(), f.analysis.partition.petals.size());
  EXPECT_EQ(f.plant.count(flower::OrganKind::Petal), 8);
  // The joint fit lowers its error every round it keeps, and by a tenth in all.
  // (At 240 pixels, under the sanitizers, the contours are 2.1 pixels off to start with and no
  // round lowers that: only the first part is checked there.)
  ASSERT_GE(m.joint_errors.size(), test::kSanitized ? 1u : 2u);
  for (size_t k = 1; k < m.joint_errors.size(); ++k) EXPECT_LT(m.joint_errors[k], m.joint_errors[k - 1]);
  if (!test::kSanitized) {
    EXPECT_LT(m.joint_errors.back(), 0.9 * m.joint_errors.front());
  }
  std::printf("joint fit: %.2f to %.2f px in %zu rounds\n", m.joint_errors.front(), m.joint_errors.back(), m.joint_errors.size() - 1);
  // Each copy is the template's topology (one disk), and its seen boundary lies within a few
  // pixels of its own contour (the shape term keeps it from meeting it exactly, w_con = 0.02).
  const core::TriangleMesh& t = m.template_mesh;
  for (size_t p = 0; p < m.petals.size(); ++p) {
    ASSERT_EQ(m.petals[p].vertex_count(), t.vertex_count());
    EXPECT_EQ(m.petals[p].triangles, t.triangles);
    EXPECT_LT(m.individual_errors[p], 0.03 * f.analysis.cone->major) << "petal " << p;
    for (const Vec3& v : m.petals[p].positions) ASSERT_TRUE(v.allFinite());
  }
  std::printf("%d fitted vertices hidden\n", f.hidden_vertices);
  EXPECT_GT(f.hidden_vertices, 0);
}

TEST(PhotoPetalMesh, EachPetalHasItsOwnTextureHiddenPartsFromItself) {
  // Each fitted petal gets its own texture over the template's chart (the UVs the same for all):
  // the photo where the petal shows, its mirror image or inpainting where it is hidden. No texel
  // the mesh covers has the background's colour or the petal in front's; the seen texels are
  // the photo's colour there.
  const Case& c = cosmos_45().c;
  const PhotoFit& f = cosmos_45().fit;
  const PetalTextures& t = f.textures;
  ASSERT_EQ(t.textures.size(), f.analysis.partition.petals.size());
  ASSERT_EQ(t.uvs.size(), f.petal_meshes.template_chart.size());
  const core::Image& photo = c.photo.image;
  // The background's mean colour (outside the segmentation) and each petal's seen region's.
  auto mean_of = [&](const std::vector<uint8_t>& in, bool value) {
    core::Vec3 sum = core::Vec3::Zero();
    int n = 0;
    for (size_t i = 0; i < in.size(); ++i)
      if ((in[i] != 0) == value) sum += core::Vec3(photo.rgba[4 * i], photo.rgba[4 * i + 1], photo.rgba[4 * i + 2]), ++n;
    return core::Vec3(sum / std::max(n, 1));
  };
  std::vector<uint8_t> head(f.analysis.segmentation.mask.begin(), f.analysis.segmentation.mask.end());
  const core::Vec3 background = mean_of(head, false);
  int petals = 0;
  for (const flower::Organ& o : f.plant.organs) {
    if (o.kind != flower::OrganKind::Petal) continue;
    ++petals;
    const auto k = static_cast<size_t>(std::get<double>(o.attributes.at("photo_petal")));
    ASSERT_TRUE(o.material.texture);
    EXPECT_EQ(o.material.texture.get(), t.textures[k].get());
    EXPECT_EQ(o.mesh.uvs, t.uvs);
    const core::Image& tex = *o.material.texture;
    EXPECT_EQ(tex.width, t.width);
    std::vector<uint8_t> seen = polygon_mask(f.analysis.partition.petals[k].contour, photo.width, photo.height);
    for (size_t i = 0; i < seen.size(); ++i) seen[i] = seen[i] && head[i];
    const core::Vec3 own = mean_of(seen, true);
    // The hidden texels (from the mirror image or inpainted) are, on the whole, the petal's own
    // colour rather than the background's (near o they take in the disc's and the sepals' colours,
    // which the contour holds there; petals' pale edges, inpainted from, make single texels pale).
    core::Vec3 hidden_sum = core::Vec3::Zero();
    int hidden = 0;
    const std::vector<uint8_t>& from = t.sources[k];
    ASSERT_EQ(from.size(), static_cast<size_t>(tex.width) * tex.height);
    for (size_t i = 0; i < from.size(); ++i) {
      if (from[i] != PetalTextures::from_mirror && from[i] != PetalTextures::inpainted) continue;
      hidden_sum += core::Vec3(tex.rgba[4 * i], tex.rgba[4 * i + 1], tex.rgba[4 * i + 2]);
      ++hidden;
    }
    if (hidden > 0) {
      const core::Vec3 mean = hidden_sum / hidden;
      EXPECT_LT((mean - own).norm(), (mean - background).norm()) << "petal " << k << ": " << hidden << " hidden texels";
    }
    EXPECT_GT(t.seen[k], 0.3) << "petal " << k;
    EXPECT_LE(t.seen[k] + t.mirrored[k], 1.0);
    std::printf("petal %zu: %.0f%% of its texels seen, %.0f%% from the mirror image, the rest inpainted\n", k, 100 * t.seen[k], 100 * t.mirrored[k]);
  }
  EXPECT_EQ(petals, 8);
  // A vertex's nearest texel, where that shows, is the photo's colour where the vertex projects
  // (within half a texel's offset).
  const PetalMeshFit& m = f.petal_meshes;
  int compared = 0;
  double worst = 0;
  for (size_t k = 0; k < m.petals.size(); ++k) {
    const core::Image& tex = *t.textures[k];
    for (size_t v = 0; v < m.petals[k].positions.size(); ++v) {
      const int tx = std::min(tex.width - 1, static_cast<int>(t.uvs[v].x() * tex.width));
      const int ty = std::min(tex.height - 1, static_cast<int>(t.uvs[v].y() * tex.height));
      if (t.sources[k][static_cast<size_t>(ty) * tex.width + tx] != PetalTextures::from_photo) continue;
      const Vec2 q = project_to_image(m.petals[k].positions[v], f.analysis.partition.centre);
      const uint8_t* a = tex.pixel(tx, ty);
      const uint8_t* b = photo.pixel(static_cast<int>(q.x()), static_cast<int>(q.y()));
      for (int ch = 0; ch < 3; ++ch) worst = std::max(worst, std::abs(double(a[ch]) - double(b[ch])));
      ++compared;
    }
  }
  std::printf("%d seen vertices against the photo: worst %.1f of 255\n", compared, worst);
  EXPECT_GT(compared, 200);
  // Measured 32 at 400 pixels; 65 at the sanitizers' 240, where half a texel spans more of a vein.
  EXPECT_LT(worst, test::kSanitized ? 80.0 : 45.0);
}

TEST(PhotoPetalMesh, TheReceptacleIsTheDiscUnderThePetalsTrimmedToTheFlower) {
  // The receptacle is a disc on the surface about o, under the petals, textured by the photo
  // (its UVs its pixels), trimmed to the flower: no triangle's middle falls off the segmentation.
  const Case& c = cosmos_45().c;
  const PhotoFit& f = cosmos_45().fit;
  ASSERT_FALSE(f.plant.organs.empty());
  const flower::Organ& rec = f.plant.organs[0];
  ASSERT_EQ(rec.kind, flower::OrganKind::Receptacle);
  EXPECT_GT(rec.mesh.triangle_count(), 500);
  ASSERT_TRUE(rec.material.texture);
  EXPECT_EQ(rec.material.texture->width, c.photo.image.width);
  ASSERT_EQ(rec.mesh.uvs.size(), rec.mesh.positions.size());
  const Segmentation& seg = f.analysis.segmentation;
  int off = 0;
  for (const core::Triangle& t : rec.mesh.triangles) {
    const Vec2 uv = (rec.mesh.uvs[static_cast<size_t>(t[0])] + rec.mesh.uvs[static_cast<size_t>(t[1])] + rec.mesh.uvs[static_cast<size_t>(t[2])]) / 3;
    const int x = static_cast<int>(uv.x() * seg.width), y = static_cast<int>(uv.y() * seg.height);
    off += x >= 0 && y >= 0 && x < seg.width && y < seg.height && seg.at(x, y) ? 0 : 1;
  }
  EXPECT_EQ(off, 0);
  // Under the petals: each vertex set back along R from the surface they lie on (camera frame).
  const core::Mat4 to_camera = f.camera_to_plant.inverse();
  int below = 0;
  for (const Vec3& p : rec.mesh.positions) {
    const Vec3 q = (to_camera * p.homogeneous()).head<3>();
    const Vec2 ch = f.surface.chart(q);
    below += (f.surface.at(ch.x(), ch.y()) - q).dot(f.surface.axis) > 0 ? 1 : 0;
  }
  EXPECT_EQ(below, rec.mesh.vertex_count());
  std::printf("receptacle: %d triangles, %d of %d vertices under the surface\n", rec.mesh.triangle_count(), below, rec.mesh.vertex_count());
}

TEST(PhotoPetalMesh, OcclusionPushesBackAndTurns) {
  // Fig. 8: a petal hidden on both sides has its tip pushed away from the camera; one hidden on
  // one side is turned about its main axis, that side back. Against the same fit without E_occ,
  // on occlusion given by hand (detection is PhotoOcclusion's test).
  const Analysis& a = cosmos_45().fit.analysis;
  ASSERT_TRUE(a.cone);
  const Revolution start = cone_revolution(*a.cone);
  const SurfaceFit sf = fit_surface(start, a.partition.petals, a.partition.centre);
  Occlusion none;
  const PetalMeshFit plain = fit_petal_meshes(sf.surface, sf, a.partition, none);
  Occlusion occ;
  occ.hidden_sides.assign(a.partition.petals.size(), 0);
  occ.hidden_sides[0] = 2;
  occ.hidden_sides[2] = 1;
  Junction j;
  j.valley = 2;  // petal 2's first side: petal 1 in front there
  j.front = 1;
  j.back = 2;
  occ.junctions.push_back(j);
  const PetalMeshFit moved = fit_petal_meshes(sf.surface, sf, a.partition, occ);
  EXPECT_EQ(moved.moves[0], OcclusionMove::pushed_back);
  EXPECT_EQ(moved.moves[2], OcclusionMove::turned);
  EXPECT_EQ(moved.moves[1], OcclusionMove::none);
  const int tip = moved.tip;
  const double push = plain.petals[0].positions[static_cast<size_t>(tip)].z() - moved.petals[0].positions[static_cast<size_t>(tip)].z();
  // The side of petal 2 at valley 2 against its other side, in depth, with and without E_occ.
  const Vec2 v = a.partition.silhouette[static_cast<size_t>(a.partition.valleys[2])];
  const Vec2 w = a.partition.silhouette[static_cast<size_t>(a.partition.valleys[3])];
  // Its vertices nearer valley 2 than valley 3 in the plain fit's image, the same vertices in both.
  std::vector<char> near_valley;
  for (const Vec3& p : plain.petals[2].positions) {
    const Vec2 q = project_to_image(p, a.partition.centre);
    near_valley.push_back((q - v).norm() < (q - w).norm());
  }
  auto side_gap = [&](const core::TriangleMesh& mesh) {
    double near = 0, far = 0;
    int nn = 0, nf = 0;
    for (size_t i = 0; i < mesh.positions.size(); ++i) {
      (near_valley[i] ? near : far) += mesh.positions[i].z();
      (near_valley[i] ? nn : nf) += 1;
    }
    return (nn ? near / nn : 0.0) - (nf ? far / nf : 0.0);
  };
  const double turn = side_gap(plain.petals[2]) - side_gap(moved.petals[2]);
  core::TriangleMesh start_copy = moved.template_mesh;
  for (Vec3& p : start_copy.positions) p = petal_to_camera(sf.surface, sf.main_axes[2], p);
  std::printf("E_occ: tip pushed back %.1f px; the hidden side set back %.1f px against the other (that side %.1f px back in the "
              "plain fit, %.1f px on the template's copy)\n",
              push, turn, -side_gap(plain.petals[2]), -side_gap(start_copy));
  EXPECT_GT(push, 2.0);
  EXPECT_GT(turn, 1.0);  // measured 2.1 px (the petal is narrow near o; 5 degrees)
  // A petal E_occ leaves alone is fitted as before.
  for (size_t i = 0; i < plain.petals[4].positions.size(); ++i)
    EXPECT_NEAR((plain.petals[4].positions[i] - moved.petals[4].positions[i]).norm(), 0.0, 1e-9);
}

TEST(PhotoPetalMesh, ChamferAgainstTheTruth) {
  // Each petal against the true petal its region shows, the fitted meshes beside the lifted
  // regions (which have no hidden part).
  const Case& c = cosmos_45().c;
  // Under the sanitizers the photo is 240 pixels, the fitted model alone (the shared fit) and
  // every third point.
  double worst[2] = {0, 0};
  const std::vector<PetalModel> models = test::kSanitized ? std::vector<PetalModel>{PetalModel::fitted}
                                                          : std::vector<PetalModel>{PetalModel::lifted, PetalModel::fitted};
  for (PetalModel model : models) {
    FitOptions fo;
    fo.petals = model;
    const PhotoFit f = model == PetalModel::fitted ? cosmos_45().fit : fit_photo(c.photo.image, &c.photo.session, fo);
    const PetalScores s = score_petals(c.photo, c.truth, f, test::kSanitized ? 3 : 1);
    std::printf("cosmos at 45, %s: %d petals, Chamfer worst %.2f%% mean %.2f%% of the diameter\n", model == PetalModel::fitted ? "fitted" : "lifted",
                s.petals, 100 * s.worst, 100 * s.mean);
    EXPECT_EQ(s.petals, 8);
    worst[model == PetalModel::fitted] = s.worst;
  }
  const double bound = test::kSanitized ? 0.07 : 0.05;
  EXPECT_LT(worst[1], bound);
  EXPECT_LT(worst[0], bound);
}

}  // namespace
}  // namespace anthesis::photo

namespace anthesis::photo {
namespace {

TEST(PhotoPetalMesh, LongChamferOverPresetsAndElevations) {
  // The table of docs/NOTES.md ("Photo reconstruction"): each preset of one layer at three
  // elevations, both petal models, from the careful user's session. `make test-long` runs it.
  std::printf("| preset | elevation | petals fitted / true petals and sepals | lifted worst, mean | fitted worst, mean | joint fit px |\n");
  for (const char* preset : {"cosmos", "default", "lily", "tulip", "plumeria", "poppy"}) {
    for (double elevation : {45.0, 60.0, 75.0}) {
      const Case c = simulated(preset, elevation, 400);
      PetalScores s[2];
      const PhotoFit* fitted = nullptr;
      PhotoFit f[2];
      bool failed = false;
      for (PetalModel model : {PetalModel::lifted, PetalModel::fitted}) {
        FitOptions fo;
        fo.petals = model;
        if (const char* w = std::getenv("WCONI")) fo.petal_mesh.w_con_individual = std::atof(w);
        const int k = model == PetalModel::fitted;
        try {
          f[k] = fit_photo(c.photo.image, &c.photo.session, fo);
        } catch (const std::exception& e) {
          std::printf("| %s | %.0f | failed: %s |\n", preset, elevation, e.what());
          failed = true;
          break;
        }
        s[k] = score_petals(c.photo, c.truth, f[k]);
        if (k) fitted = &f[k];
      }
      if (failed) continue;
      const auto& je = fitted->petal_meshes.joint_errors;
      std::printf("| %s | %.0f | %d / %zu | %.1f%%, %.1f%% | %.1f%%, %.1f%% | %.1f to %.1f |\n", preset, elevation, s[1].petals,
                  c.photo.petals.size(), 100 * s[0].worst, 100 * s[0].mean, 100 * s[1].worst, 100 * s[1].mean, je.empty() ? 0.0 : je.front(),
                  je.empty() ? 0.0 : je.back());
    }
  }
}

}  // namespace
}  // namespace anthesis::photo
