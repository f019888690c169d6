#pragma once
/// A flower from one photo (paper 001): the analysis (segmentation, petals, cone), the
/// underlying surface, and each petal's mesh on it, textured from the photo, as a flower::Plant.
///
/// The surface is the cone of Sec. 4.1 refined as a surface of revolution (Sec. 4.2); each
/// petal's observed contour and inside are lifted onto it along the viewing rays (parallel
/// projection). The petals are the template mesh fitted jointly and then one by one (Sec.
/// 4.3-4.5, photo/petal_mesh.h), hidden parts included; or, as an option, each petal's seen
/// region lifted onto the surface along the viewing rays, which projects exactly onto it.
/// Fitted petals each get their own texture over the template's chart, hidden parts filled from
/// the petal itself (photo/petal_texture.h); lifted ones are textured by the photo itself.
#include <string>

#include "core/image.h"
#include "core/types.h"
#include "flower/plant.h"
#include "flower/session.h"
#include "photo/analysis.h"
#include "photo/occlusion.h"
#include "photo/petal_mesh.h"
#include "photo/petal_texture.h"
#include "photo/revolution.h"
#include "photo/surface_fit.h"

namespace anthesis::photo {

/// What a petal's mesh is.
enum class PetalModel {
  fitted,  ///< the template mesh, fitted jointly and on its own (Sec. 4.3-4.5)
  lifted,  ///< the petal's seen region lifted onto the surface (no hidden part)
};

struct FitOptions {
  AnalysisOptions analysis;
  /// The flower's diameter across its tips' circle, metres (a photo has no scale of its own).
  double diameter = 0.08;
  /// Petal meshes: the longest edge, as a fraction of the contour's length.
  double mesh_edge = 0.03;
  double cone_reach = 1.4;  ///< the surface reaches this many times the tips' distance from o
  bool refine_surface = true;  ///< Sec. 4.2; false: the cone itself
  SurfaceFitOptions surface;
  PetalModel petals = PetalModel::fitted;
  OcclusionOptions occlusion;
  /// Sec. 4.5: occluded contour points weigh less in C_t, the radius fit and the joint fit, are
  /// left out of the individual fit, and E_occ moves hidden petals. false: every point counts.
  bool occlusion_weights = true;
  PetalMeshOptions petal_mesh;
  PetalTextureOptions texture;  ///< PetalModel::fitted: each petal's own texture
};

struct PhotoFit {
  Analysis analysis;
  Revolution surface;        ///< camera frame, pixels, o at the origin
  SurfaceFit surface_fit;    ///< the refinement's template, main axes and contour errors
  Occlusion occlusion;       ///< which petal is in front at each valley, and the contour weights
  PetalMeshFit petal_meshes; ///< the fitted template and petals (PetalModel::fitted)
  PetalTextures textures;    ///< PetalModel::fitted: each petal's texture over the template's chart
  flower::Plant plant;       ///< +Y along R, metres, o at the origin
  core::Mat4 camera_to_plant = core::Mat4::Identity();  ///< camera-frame pixels (o at the origin) to the plant's metres
  int hidden_vertices = 0;   ///< PetalModel::fitted: vertices outside their petal's seen region (textured from the petal itself)
  int lifted = 0;            ///< PetalModel::lifted: petal vertices whose ray met the surface
  int filled = 0;            ///< PetalModel::lifted: vertices whose ray missed it, given a neighbour's depth
  int straightened = 0;      ///< petals whose traced sides crossed, meshed with straight sides
  int dropped = 0;           ///< petals left out: even their straight-sided contour crossed itself, or (fitted) it missed the surface
  double seconds = 0;
};

/// Each fitted petal's outline in the photo (pixels): its mesh's boundary, projected; for
/// draw_analysis, which draws them in white.
std::vector<std::vector<Vec2>> fitted_outlines(const PhotoFit& fit);

/// Throws InputError where analyse_photo does, for options out of range, and when fewer than 4
/// petals are found ("the cone needs at least 4 tips").
PhotoFit fit_photo(const core::Image& photo, const flower::PhotoSession* session, const FitOptions& opt = {});

}  // namespace anthesis::photo
