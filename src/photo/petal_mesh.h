#pragma once
/// Petal meshes fitted to the photo (paper 001, Sec. 4.3-4.5, Fig. 7-8): the template contour C_t
/// trimmed from the surface of revolution as a mesh in a petal's own frame (o; X_p, its main
/// axis; Y_p = X_p x R; Z_p = Y_p x X_p = R); the joint fit, which moves that one mesh so its
/// images on every petal's place meet the observed contours; then each petal's copy fitted to its
/// own contour with its vertices keeping their depth. Occluded contour points weigh less in the
/// joint fit and are left out of the individual one (the rest is filled by the shape-keeping
/// energy), and E_occ sets a petal hidden on both sides back, and turns one hidden on one side.
/// The deformation is mean value geometry encoding [KS06] (core/mean_value_deform.h), as the
/// paper has it.
#include <vector>

#include "core/mesh.h"
#include "photo/occlusion.h"
#include "photo/petals.h"
#include "photo/revolution.h"
#include "photo/surface_fit.h"

namespace anthesis::photo {

struct PetalMeshOptions {
  double mesh_edge = 0.04;      ///< the template mesh's longest edge, as a fraction of C_t's length
  double w_geo = 1.0;           ///< Eq. 1: keeping the template's geometry
  double w_con = 0.02;          ///< Eq. 1: dragging the boundary to its new locations (the joint fit)
  double w_con_individual = 0.02;  ///< Eq. 1's w_con in each petal's own fit (the paper's 0.02 for both)
  /// The individual fit's last solve pulls the seen boundary onto its targets with this weight
  /// (0: off). With w_con = 0.02 and our E_geo's scale the boundary stayed 1-3 pixels (at 400 x
  /// 400) inside its contour, and gaps between neighbouring petals showed near o (a real
  /// sunflower's wedges); Sec. 4.4 ends with each petal deformed to its own contour.
  double snap_weight = 100;
  /// Sec. 4.4's "vertices keeping their depth": each vertex's pull to its starting depth in the
  /// individual fit (0: depths kept only round by round, at the seen boundary).
  double keep_depth = 1.0;
  double w_occ = 0.02;          ///< Sec. 4.5: E_occ's weight
  int joint_rounds = 60;        ///< target and deformation alternations of the joint fit, at most
  int individual_rounds = 60;   ///< the same for each petal's own fit
  double min_gain = 0.002;      ///< a fit stops once a round lowers its error by less than this fraction
  /// A target is searched along the normal at most this fraction of the flower's radius (the
  /// tips' mean distance from o) from the projected vertex.
  double reach = 0.3;
  int smoothing_steps = 2;      ///< Laplacian smoothing passes over the new boundary locations (Sec. 4.3)
  double visible_weight = 0.5;  ///< the individual fit uses targets whose occlusion weight is at least this
  /// E_occ (the paper gives no amounts): a petal hidden on both sides has its tip pushed back by
  /// this fraction of the template's length; one hidden on one side is turned about its main
  /// axis by `occ_turn` degrees, its hidden side back.
  double occ_push = 0.05;
  double occ_turn = 5;
};

/// What E_occ did to a petal.
enum class OcclusionMove { none, pushed_back, turned };

struct PetalMeshFit {
  core::TriangleMesh template_mesh;   ///< after the joint fit; the petal frame (X_p, Y_p, R), pixels
  std::vector<Vec2> template_chart;   ///< each template vertex's rest place in C_t's chart (arc length, arc along the parallel)
  std::vector<int> boundary;          ///< the template's boundary vertices in order
  int tip = -1;                       ///< the boundary vertex farthest along the generatrix
  /// One a petal: its mesh in the camera frame (pixels, o at the origin); empty where the petal
  /// has no main axis (its contour missed the surface).
  std::vector<core::TriangleMesh> petals;
  std::vector<OcclusionMove> moves;   ///< one a petal
  /// The joint fit's error (pixels: the weighted mean distance from each projected boundary
  /// vertex to its target, over the petals) before the first round and after each round kept.
  std::vector<double> joint_errors;
  std::vector<double> individual_errors;  ///< one a petal: the mean distance to its visible targets at the end, pixels
  int individual_rounds = 0;              ///< rounds run, summed over the petals
};

/// Fits the petal meshes to a partition whose surface was refined by `fit` (its template and
/// main axes). `occlusion` may be empty (no weights: every point seen). Throws InputError for
/// options out of range or a template that cannot be meshed.
PetalMeshFit fit_petal_meshes(const Revolution& surface, const SurfaceFit& fit, const Partition& partition, const Occlusion& occlusion,
                              const PetalMeshOptions& opt = {});

/// The camera-frame place of a point given in the frame of the petal whose main axis is at
/// `main_axis` (radians about R, as Revolution::point measures).
Vec3 petal_to_camera(const Revolution& surface, double main_axis, const Vec3& local);

}  // namespace anthesis::photo
