#pragma once
/// The conventional segmentations paper 000 compares itself with (Sec. 6, Fig. 15), run on the
/// same volume and guided by the same session's clicks, so that eval::score_segmentation can
/// count what each gets wrong where petals touch:
/// - iso-surface: the global threshold, its 26-connected components meshed by marching cubes;
/// - seeded region growing (Adams and Bischof 1994), every organ's region competing in one
///   queue, grown from `region_seeds` seeds an organ (the paper: 20 a petal);
/// - graph cut (Boykov and Jolly 2001): a max-flow (Boykov-Kolmogorov) a organ, the organ's
///   strokes as object and every other organ's as background constraints (the paper: about 900
///   constraints on several cross sections), with histogram region terms and a contrast
///   boundary term.
/// Seeds and constraints are voxels along the session's strokes: each beam curve and shaft
/// control polyline as drawn, and the head seeds and sheet-top points. Index space.
#include <optional>
#include <string>
#include <vector>

#include "core/mesh.h"
#include "core/progress.h"
#include "ct/preprocess.h"
#include "flower/plant.h"
#include "flower/session.h"

namespace anthesis::ct {

enum class BaselineMethod { IsoSurface, RegionGrowing, GraphCut };
/// "iso", "region-growing", "graph-cut".
const char* baseline_method_name(BaselineMethod m);
std::optional<BaselineMethod> baseline_method_from(const std::string& name);

struct BaselineOptions {
  PreprocessOptions preprocess;   ///< its threshold is replaced by the session's when it has one
  double stroke_step = 0.5;       ///< voxels between samples along a stroke
  int region_seeds = 20;          ///< seeds an organ for region growing (paper 000: 20 a petal)
  int64_t min_component = 27;     ///< iso-surface: smaller components are dropped as noise (voxels)
  double lambda = 1.0;            ///< graph cut: weight of the region term against the boundary term (Boykov-Jolly's lambda)
  double sigma = -1.0;            ///< graph cut: 8-bit contrast of the boundary term; < 0: the noise, estimated
  int margin = 10;                ///< graph cut: voxels about an organ's strokes its cut sees
  int histogram_bins = 32;        ///< graph cut: bins of the seeds' intensity histograms
  double smoothing = 0.7;         ///< voxels: the Gaussian a segment's indicator is smoothed by before meshing
  core::ProgressFn progress = {};
};

struct BaselineSegment {
  std::string name;               ///< the organ's (the session's label or kind and rank), or "component.N"
  flower::OrganKind kind = flower::OrganKind::Other;
  int64_t voxels = 0;
  core::TriangleMesh mesh;        ///< closed, index space
};

struct BaselineResult {
  BaselineMethod method = BaselineMethod::IsoSurface;
  std::vector<BaselineSegment> segments;
  volume::Volume<uint16_t> labels;  ///< segment index + 1 a voxel, 0 none; on the input's grid
  flower::Plant plant;              ///< the segments as organs, metres, +Y up
  int64_t constraints = 0;          ///< seed or constraint voxels used
  double threshold_8bit = 0.0;
  double sigma = 0.0;               ///< graph cut: the boundary term's contrast used
  double seconds = 0.0;
};

/// One organ of a session and the voxels of its strokes.
struct SessionStrokes {
  std::string name;
  flower::OrganKind kind = flower::OrganKind::Other;
  std::vector<int64_t> voxels;    ///< in stroke order, foreground voxels only, no two organs sharing one
};
/// Every organ's stroke voxels: the stem's and shafts' control polylines (and head seeds), each
/// beam curve's polyline and the sheet-top points, sampled every `step` voxels. A voxel two
/// organs' strokes cross is dropped from both. Throws InputError naming the field for a point
/// outside the volume.
std::vector<SessionStrokes> session_strokes(const Preprocessed& pre, const flower::CtSession& session, double step = 0.5);

/// Runs one baseline. Throws InputError for a bad volume, a point outside it, or (region
/// growing, graph cut) a session with no organ that has a stroke in the foreground.
BaselineResult run_baseline(BaselineMethod method, const volume::AnyVolume& volume, const flower::CtSession& session,
                            const BaselineOptions& opt = {});
/// The same on a volume preprocessed already (its threshold is the one used).
BaselineResult run_baseline(BaselineMethod method, const Preprocessed& pre, const flower::CtSession& session, const BaselineOptions& opt = {});

}  // namespace anthesis::ct
