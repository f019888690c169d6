#pragma once
/// Typed sessions of user input for the three reconstruction pipelines: what a user clicks,
/// draws or places in papers 000 (CT), 001 (photo) and 003 (part scans). Each has a versioned
/// JSON form (`"format": "anthesis-ct-session", "version": 1`, ...) that round-trips exactly
/// (doubles are written in their shortest exact form), states its units, and holds file paths
/// relative to the session file's folder. Reading validates every field and names its JSON path
/// in the error (`session.petals[2].beam_curves[0].points[1]: expected 3 numbers, got 2`).
#include <optional>
#include <string>
#include <vector>

#include "core/types.h"
#include "flower/organ.h"

namespace anthesis::flower {

/// The version this build writes and reads, of all three session formats.
inline constexpr int kSessionVersion = 1;

// ---- CT (paper 000): millimetres, the volume's physical frame -------------------------------

/// The CT frame: millimetres in left-posterior-superior axes (what NRRD, NIfTI readers and 3D
/// Slicer take a volume's space to be), the plant standing up along superior: a plant point p
/// (metres, +Y up) lies at 1000 (p.x, -p.z, p.y), a right-handed quarter turn about x. The
/// simulated CT writes its volumes and sessions in it; the CT reconstruction turns back from it.
inline core::Vec3 ct_vector(const core::Vec3& plant_direction) {
  return core::Vec3(plant_direction.x(), -plant_direction.z(), plant_direction.y());
}
inline core::Vec3 ct_point(const core::Vec3& plant_m) { return 1000.0 * ct_vector(plant_m); }
/// The inverses: a CT direction, and a CT point (mm) as a plant point (metres, +Y up).
inline core::Vec3 plant_vector_from_ct(const core::Vec3& ct_direction) {
  return core::Vec3(ct_direction.x(), ct_direction.z(), -ct_direction.y());
}
inline core::Vec3 plant_point_from_ct(const core::Vec3& ct_mm) { return plant_vector_from_ct(ct_mm) / 1000.0; }

/// The local frame at the top of the receptacle (Sec. 4, Fig. 4b) that the cross sections use.
struct CtFrame {
  core::Vec3 receptacle_top = core::Vec3::Zero();  ///< mm
  core::Vec3 b1 = core::Vec3::UnitY();  ///< unit, along the receptacle axis, out of the flower
  core::Vec3 b2 = core::Vec3::UnitX();  ///< unit, orthogonal to b1
  core::Vec3 b3 = -core::Vec3::UnitZ(); ///< unit, b1 x b2
  bool operator==(const CtFrame&) const = default;
};

/// A cross section the user clicked on (Sec. 4, Fig. 4e-g).
struct CtSection {
  enum class Type { Plane, Ellipsoid };
  Type type = Type::Plane;
  core::Vec3 point = core::Vec3::Zero();     ///< mm; plane: a point on it; ellipsoid: its centre (JSON "center")
  core::Vec3 normal = core::Vec3::UnitY();   ///< plane only: its normal, any non-zero length
  core::Vec3 radii = core::Vec3::Ones();     ///< ellipsoid only: semi-axes along b1, b2, b3 of the frame, mm
  bool operator==(const CtSection&) const = default;
};

/// A beam curve: points clicked in order along a petal's curve on one section (Sec. 4.3, Fig. 7b).
struct CtBeamCurve {
  CtSection section;
  std::vector<core::Vec3> points;  ///< mm, at least 2
  bool operator==(const CtBeamCurve&) const = default;
};

/// The stem-and-receptacle shaft (Sec. 4.1): control points the axis passes through.
struct CtStem {
  std::vector<core::Vec3> control_points;  ///< mm; none (not modelled yet) or at least 2
  /// The slider of Sec. 4.1: the fraction of the axis' length, from the bottom, that is stem
  /// (the rest is receptacle), in [0, 1). 0 for a scan of the flower head alone.
  double split = 0.5;
  /// The other slider: the receptacle's top hemi-ellipsoid, its half-height along the axis, mm;
  /// empty: the receptacle's radius at the top (a hemisphere).
  std::optional<double> top_radius_mm;
  bool operator==(const CtStem&) const = default;
};

/// A pistil or stamen (Sec. 4.2): a shaft's control points and seeds inside its head.
struct CtShaft {
  std::string organ;                       ///< the user's label (synth: the organ's name), may be empty
  std::vector<core::Vec3> control_points;  ///< mm, at least 2
  std::vector<core::Vec3> head_seeds;      ///< mm, seeds of the head's region growing (stigma, anther)
  /// Sec. 4.2's "user-specified intensity threshold" of the head's region growing, in the
  /// volume's own intensity units (how far from the region's mean a voxel may be); empty: the
  /// fitter's default.
  std::optional<double> head_threshold;
  bool operator==(const CtShaft&) const = default;
};

/// A petal or sepal (Sec. 4.3): beam curves, and optional sheet-top points on a sharp tip.
struct CtSheet {
  std::string organ;                          ///< the user's label, may be empty
  OrganKind kind = OrganKind::Petal;          ///< a sheet kind: petal, sepal, leaf or bract
  std::vector<CtBeamCurve> beam_curves;       ///< at least 1 (the paper's users gave 3-5)
  std::vector<core::Vec3> sheet_top_points;   ///< Sec. 4.3 "Additional treatment", Fig. 9; mm
  bool operator==(const CtSheet&) const = default;
};

struct CtSession {
  std::string volume;             ///< the CT volume file, relative to the session's folder; empty: given apart
  double voxel_mm = 0.2;          ///< the volume's voxel pitch the clicks were made at, mm, in (0, 100]
  std::optional<double> threshold;  ///< foreground threshold in the volume's own intensity units (Sec. 4, Table 1)
  double w_dist_mm = 0;           ///< w^dist (Sec. 4.3): simple metrics closer than this to the receptacle, mm; 0 off
  CtFrame frame;
  CtStem stem;
  std::vector<CtShaft> pistils;
  std::vector<CtShaft> stamens;
  std::vector<CtSheet> petals;    ///< petals, sepals (and bracts, leaves) in the order modelled
  bool operator==(const CtSession&) const = default;
};

// ---- Photo (paper 001): pixels of the photo --------------------------------------------------
// Pixel coordinates: x right, y down, pixel (i, j) covering [i, i+1) x [j, j+1), as
// core::Camera::project gives them.

/// A freehand stroke: points in pixels, in the order drawn.
using PhotoStroke = std::vector<core::Vec2>;

/// An axis-aligned box, pixels.
struct PixelRect {
  core::Vec2 min = core::Vec2::Zero();
  core::Vec2 max = core::Vec2::Zero();
  bool operator==(const PixelRect&) const = default;
};

struct PhotoSession {
  std::string image;          ///< the photo, relative to the session's folder; empty: given apart
  int width = 0;              ///< the photo's size, pixels, in [1, 100000]
  int height = 0;
  core::Vec2 centre = core::Vec2::Zero();  ///< the flower centre o the user clicks (Sec. 3, Fig. 3a)
  std::optional<PixelRect> rectangle;      ///< GrabCut's box about the flower head (Sec. 3)
  std::vector<PhotoStroke> foreground;     ///< GrabCut strokes on the flower
  std::vector<PhotoStroke> background;     ///< GrabCut strokes on the background
  PhotoStroke petal_template;              ///< one petal's contour drawn by the user (Sec. 5, Fig. 9d); empty: none
  std::vector<std::vector<PhotoStroke>> layers;  ///< scribbles grouping petals into layers, top layer first (Sec. 5, Fig. 9f)
  /// The cone fit's other solution (Sec. 4.1: an ellipse is the projection of two mirrored
  /// circles): false, the flower's axis points towards the camera (we look into the flower);
  /// true, away from it.
  bool flip_tilt = false;
  bool operator==(const PhotoSession&) const = default;
};

// ---- Part scans (paper 003): the scans' own length unit ---------------------------------------

/// One part cut from the plant (Sec. 4.2): its scan and the user's casual placement.
struct ScanPart {
  std::string name;              ///< the user's label, may be empty
  std::string scan;              ///< its point cloud (PLY), relative to the session's folder; empty when it reuses a template
  int template_index = -1;       ///< which of ScanSession::templates it reuses (Fig. 11), -1 for its own scan
  /// Rigid: the part scan's frame -> the reference scan's frame, where the user dropped it near
  /// its place (Sec. 4.2 "users casually placing the mesh M_k near the desired location").
  core::Mat4 placement = core::Mat4::Identity();
  bool operator==(const ScanPart&) const = default;
};

struct ScanSession {
  std::string units = "mm";      ///< length unit of every scan and placement: mm, cm or m
  std::string reference;         ///< the whole-plant reference scan Q (Sec. 3), PLY, relative path
  std::vector<ScanPart> parts;   ///< in cut order, outermost first (Sec. 4.2: registered in that order)
  std::string trunk;             ///< the trunk scanned after every part was cut (Sec. 5); empty: none
  std::vector<std::string> templates;  ///< representative parts scanned once and reused (Fig. 11), PLY
  bool operator==(const ScanSession&) const = default;
};

// ---- JSON ---------------------------------------------------------------------------------------
// `what` is the root of the JSON paths in messages. Reading throws FormatError for text that is
// not JSON, not this format (a wrong "format") or of a version this build does not read, and
// InputError naming the JSON path for any field that is missing, of the wrong type, out of
// range, of the wrong length, or unknown (with a did-you-mean).

std::string ct_session_to_json(const CtSession& s);
CtSession ct_session_from_json(const std::string& text, const std::string& what = "session");
std::string photo_session_to_json(const PhotoSession& s);
PhotoSession photo_session_from_json(const std::string& text, const std::string& what = "session");
std::string scan_session_to_json(const ScanSession& s);
ScanSession scan_session_from_json(const std::string& text, const std::string& what = "session");

/// Files: errors are prefixed with the path. Writing checks the session by reading it back, so
/// an invalid session is never written.
CtSession read_ct_session(const std::string& path);
void write_ct_session(const CtSession& s, const std::string& path);
PhotoSession read_photo_session(const std::string& path);
void write_photo_session(const PhotoSession& s, const std::string& path);
ScanSession read_scan_session(const std::string& path);
void write_scan_session(const ScanSession& s, const std::string& path);

/// A path stored in a session (relative to its folder) as a path from here.
std::string session_file(const std::string& session_path, const std::string& relative);

}  // namespace anthesis::flower
