#pragma once
/// A flower from a CT volume and a CtSession (paper 000, Sec. 4): preprocessing, then the organs
/// in the paper's order, each rasterised so the next sees it: the stem and receptacle, the
/// receptacle distance d^r, then each pistil and stamen (shaft and head), then each petal and
/// sepal (the sheet primitive), in the session's order. The result is a
/// flower::Plant in metres, +Y up (the CT frame turned back, flower::plant_point_from_ct), with
/// the per-organ fits and a label volume.
#include <memory>
#include <string>
#include <vector>

#include "core/progress.h"
#include "ct/head.h"
#include "ct/shaft.h"
#include "ct/sheet.h"
#include "flower/plant.h"
#include "flower/session.h"

namespace anthesis::ct {

struct FitOptions {
  PreprocessOptions preprocess;  ///< its threshold is replaced by the session's when it has one
  MetricOptions metric;          ///< its w_dist by the session's when that is set
  ShaftOptions shaft;
  HeadOptions head;              ///< its threshold by a shaft's head_threshold when that is set
  SheetOptions sheet;
  core::ProgressFn progress = {};
  /// A shaft, head or sheet that cannot be fitted is left off with a note instead of failing the
  /// whole fit (the auto mode's sessions; a user's session names its faulty field).
  bool skip_failed = false;
};

/// One fitted organ, index space.
struct OrganFit {
  std::string name;                  ///< the session's label, or kind and rank ("stamen.2")
  flower::OrganKind kind = flower::OrganKind::Other;
  core::TriangleMesh mesh;           ///< the organ's closed surface(s), voxels
  std::vector<Vec3> axis;            ///< shafts: the fitted axis, voxels
  double mean_radius = 0.0;          ///< shafts: voxels
  int64_t head_voxels = 0;           ///< pistils and stamens: the grown head
  core::TriangleMesh mid_surface;    ///< sheets: the fitted active surface (voxels), before inflation
  int surface_vertices = 0;          ///< sheets: the mid-surface's vertices
  int iterations = 0;                ///< sheets: the surface's descent
  double mean_thickness = 0.0;       ///< sheets: front + back offset, voxels, mean over vertices
  bool head_capped = false;          ///< the head's growth hit its voxel limit
  int64_t voxels = 0;                ///< voxels rasterised for it (those no earlier organ held)
  double seconds = 0.0;
};

struct Reconstruction {
  flower::Plant plant;                ///< metres, +Y up
  std::vector<OrganFit> organs;       ///< in the plant's organ order
  volume::Volume<uint16_t> labels;    ///< organ index + 1 a voxel, on the input's grid
  double threshold_8bit = 0.0;        ///< the foreground threshold used
  std::vector<std::string> notes;     ///< what was not fitted and why (e.g. sheets, not yet)
  double preprocess_seconds = 0.0;
};

/// Fits every organ the session holds. Throws InputError naming the session's field for a
/// point outside the volume or off the foreground, and the volume's fault for one that cannot be
/// preprocessed.
Reconstruction reconstruct(const volume::AnyVolume& volume, const flower::CtSession& session, const FitOptions& opt = {});
/// The same on a volume already preprocessed (the auto mode's, the studio's cached one): its
/// foreground stands, whatever the session's threshold; `opt.preprocess` is not used.
Reconstruction reconstruct(const Preprocessed& pre, const flower::CtSession& session, const FitOptions& opt = {});

/// What a SessionFitter's fit did: organs fitted, and organs laid in as its last fit left them.
struct RefitCounts {
  int fitted = 0;
  int kept = 0;
};

struct FitMemo;

/// A session fitted again and again as it is edited (the studio's CT panel fits each organ as it
/// is clicked). It keeps what an edit leaves as it was and fits only the stage edited and those
/// after it. The stages are the stem and receptacle with the pistils and stamens (their heads
/// grow together, competing), then each sheet in the session's order, each seeing the ones
/// before it. A fit gives what `reconstruct` gives for the same session, to the bit.
class SessionFitter {
 public:
  /// `opt.progress` is not used (each fit takes its own). Throws InputError for no volume.
  explicit SessionFitter(std::shared_ptr<const Preprocessed> pre, FitOptions opt = {});
  ~SessionFitter();
  SessionFitter(const SessionFitter&) = delete;
  SessionFitter& operator=(const SessionFitter&) = delete;

  /// The session's flower. Throws as `reconstruct` does; a fit that throws forgets every stage.
  Reconstruction fit(const flower::CtSession& session, RefitCounts* counts = nullptr, const core::ProgressFn& progress = {});
  const Preprocessed& preprocessed() const { return *pre_; }

 private:
  std::shared_ptr<const Preprocessed> pre_;
  FitOptions opt_;
  std::unique_ptr<FitMemo> memo_;
};

}  // namespace anthesis::ct
