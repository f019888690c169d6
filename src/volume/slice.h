#pragma once
/// Cross sections of a volume: axis-aligned slices, arbitrary planes and the ellipsoidal section
/// of the CT paper (Fig. 4g), each as a 2D image of trilinear samples that knows the physical
/// point of every pixel, so a click on it is a 3D point.
#include <string>
#include <vector>

#include "core/image.h"
#include "volume/volume.h"

namespace anthesis::volume {

/// A sampled cross section: values row-major, top row first, with the physical point (mm) of
/// every pixel.
struct Section {
  int width = 0;
  int height = 0;
  std::vector<float> values;
  std::vector<Vec3> points;
  float value(int x, int y) const { return values[static_cast<size_t>(y) * width + x]; }
  const Vec3& point(int x, int y) const { return points[static_cast<size_t>(y) * width + x]; }
};

/// The voxels of slice `index` across axis 0 (i), 1 (j) or 2 (k), unresampled. Axis 2 shows i
/// to the right and j down, axis 1 i and k, axis 0 j and k, but upright as a viewer shows a
/// coronal or sagittal slice: of the two axes in the slice the one nearer superior (LPS +z, by
/// the direction matrix) runs down the image, and superior is at the top. An axial slice (no
/// axis toward superior) is as listed.
Section axis_slice(const AnyVolume& v, int axis, int64_t index);

/// A plane through `center` (mm) spanned by the unit directions `right` and `down`; `width` x
/// `height` pixels of `pitch` mm, centred on `center`.
struct PlaneSection {
  Vec3 center = Vec3::Zero();
  Vec3 right = Vec3::UnitX();
  Vec3 down = Vec3::UnitY();
  int width = 256;
  int height = 256;
  double pitch = 1.0;  ///< mm a pixel
};
Section plane_section(const AnyVolume& v, const PlaneSection& s);

/// The ellipsoidal cross section of the CT paper (Sec. 4, Fig. 4e,g): an ellipsoid centred on
/// the top of the receptacle with semi-axes r1 along b1 (the receptacle axis) and r2, r3 along
/// b2, b3. Pixels run over the azimuth about b1 (columns, 0 to 360 degrees from b2 towards b3)
/// and the polar angle from b1 (rows, 0 at the top to `max_polar` degrees).
struct EllipsoidSection {
  Vec3 center = Vec3::Zero();
  Vec3 b1 = Vec3::UnitZ();  ///< receptacle axis, pointing out of the flower
  Vec3 b2 = Vec3::UnitX();  ///< orthogonal to b1; b3 = b1 x b2
  Vec3 radii = Vec3(10, 10, 10);  ///< semi-axes along b1, b2, b3, mm
  int width = 512;          ///< azimuth samples
  int height = 128;         ///< polar samples
  double max_polar = 120;   ///< degrees from b1; 90 is the equator, beyond it bent petals
};
Section ellipsoid_section(const AnyVolume& v, const EllipsoidSection& s);

/// Grey image of a section, `lo` black and `hi` white (a CT window).
core::Image to_image(const Section& s, double lo, double hi);

}  // namespace anthesis::volume
