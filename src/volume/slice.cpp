#include "volume/slice.h"

#include <algorithm>
#include <cmath>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include "core/error.h"

namespace anthesis::volume {
namespace {

constexpr int kMaxSectionPixels = 1 << 26;

void check_size(int width, int height, const std::string& what) {
  if (width <= 0 || height <= 0 || static_cast<int64_t>(width) * height > kMaxSectionPixels) {
    throw InputError(what + ": " + std::to_string(width) + " x " + std::to_string(height) +
                     " pixels; it must be at least 1 x 1 and at most 2^26 pixels");
  }
}

Vec3 unit(const Vec3& d, const std::string& what) {
  const double n = d.norm();
  if (!d.allFinite() || n < 1e-12) throw InputError(what + " is zero or not finite");
  return d / n;
}

template <typename F>
Section sample_section(const AnyVolume& v, int width, int height, F&& point_of) {
  Section s;
  s.width = width;
  s.height = height;
  s.values.resize(static_cast<size_t>(width) * height);
  s.points.resize(s.values.size());
  std::visit(
      [&](const auto& vol) {
        tbb::parallel_for(tbb::blocked_range<int>(0, height), [&](const tbb::blocked_range<int>& r) {
          for (int y = r.begin(); y != r.end(); ++y) {
            for (int x = 0; x < width; ++x) {
              const size_t n = static_cast<size_t>(y) * width + x;
              s.points[n] = point_of(x, y);
              const Vec3 idx = vol.grid.index_of(s.points[n]);
              bool inside = true;
              for (int a = 0; a < 3; ++a) inside = inside && idx[a] >= -0.5 && idx[a] <= vol.grid.dims[a] - 0.5;
              s.values[n] = inside ? static_cast<float>(vol.sample(idx)) : 0.0f;
            }
          }
        });
      },
      v);
  return s;
}

}  // namespace

Section axis_slice(const AnyVolume& v, int axis, int64_t index) {
  const Grid& g = grid_of(v);
  if (axis < 0 || axis > 2) throw InputError("slice axis " + std::to_string(axis) + " is not 0, 1 or 2");
  if (index < 0 || index >= g.dims[axis]) {
    throw InputError("slice " + std::to_string(index) + " across axis " + std::to_string(axis) +
                     " is outside [0, " + std::to_string(g.dims[axis] - 1) + "]");
  }
  int a = axis == 0 ? 1 : 0;  // the image's right
  int b = axis == 2 ? 1 : 2;  // the image's down
  // Upright: of the two axes in the slice, the one nearer superior (LPS z) runs down the image.
  if (std::abs(g.direction(2, a)) > std::abs(g.direction(2, b)) + 1e-9) std::swap(a, b);
  if (g.dims[a] > (1 << 20) || g.dims[b] > (1 << 20)) throw InputError("slice: the volume is too large for one image");
  check_size(static_cast<int>(g.dims[a]), static_cast<int>(g.dims[b]), "axis slice");
  Section s;
  s.width = static_cast<int>(g.dims[a]);
  s.height = static_cast<int>(g.dims[b]);
  s.values.resize(static_cast<size_t>(s.width) * s.height);
  s.points.resize(s.values.size());
  // Superior up: when the down axis runs toward +z (superior in LPS), the rows run the other way.
  const bool flip = g.direction(2, b) > 1e-9;
  std::visit(
      [&](const auto& vol) {
        for (int y = 0; y < s.height; ++y) {
          for (int x = 0; x < s.width; ++x) {
            int64_t ijk[3];
            ijk[axis] = index;
            ijk[a] = x;
            ijk[b] = flip ? s.height - 1 - y : y;
            const size_t n = static_cast<size_t>(y) * s.width + x;
            s.values[n] = static_cast<float>(vol.at(ijk[0], ijk[1], ijk[2]));
            s.points[n] = g.point_of(Vec3(static_cast<double>(ijk[0]), static_cast<double>(ijk[1]),
                                          static_cast<double>(ijk[2])));
          }
        }
      },
      v);
  return s;
}

Section plane_section(const AnyVolume& v, const PlaneSection& p) {
  check_size(p.width, p.height, "plane section");
  if (!(p.pitch > 0) || !std::isfinite(p.pitch)) {
    throw InputError("plane section pitch = " + std::to_string(p.pitch) + " mm; it must be positive");
  }
  if (!p.center.allFinite()) throw InputError("plane section centre is not finite");
  const Vec3 r = unit(p.right, "plane section 'right' direction");
  Vec3 d = p.down - p.down.dot(r) * r;  // made orthogonal to right
  d = unit(d, "plane section 'down' direction (parallel to 'right')");
  const double cx = 0.5 * (p.width - 1), cy = 0.5 * (p.height - 1);
  return sample_section(v, p.width, p.height, [&](int x, int y) {
    return Vec3(p.center + ((x - cx) * r + (y - cy) * d) * p.pitch);
  });
}

Section ellipsoid_section(const AnyVolume& v, const EllipsoidSection& e) {
  check_size(e.width, e.height, "ellipsoid section");
  if (!e.center.allFinite()) throw InputError("ellipsoid section centre is not finite");
  if (!e.radii.allFinite() || e.radii.minCoeff() <= 0) {
    throw InputError("ellipsoid section radii must be positive and finite");
  }
  if (!(e.max_polar > 0) || e.max_polar > 180) {
    throw InputError("ellipsoid section max_polar = " + std::to_string(e.max_polar) + " degrees is outside (0, 180]");
  }
  const Vec3 b1 = unit(e.b1, "ellipsoid section b1");
  const Vec3 b2 = unit(e.b2 - e.b2.dot(b1) * b1, "ellipsoid section b2 (parallel to b1)");
  const Vec3 b3 = b1.cross(b2);
  const double max_polar = core::deg_to_rad(e.max_polar);
  return sample_section(v, e.width, e.height, [&](int x, int y) {
    const double azimuth = 2 * core::kPi * (x + 0.5) / e.width;
    const double polar = max_polar * (e.height > 1 ? static_cast<double>(y) / (e.height - 1) : 0.0);
    return Vec3(e.center + e.radii[0] * std::cos(polar) * b1 +
                std::sin(polar) * (e.radii[1] * std::cos(azimuth) * b2 + e.radii[2] * std::sin(azimuth) * b3));
  });
}

core::Image to_image(const Section& s, double lo, double hi) {
  if (!(hi > lo)) throw InputError("window [" + std::to_string(lo) + ", " + std::to_string(hi) + "] is empty");
  core::Image img(s.width, s.height);
  for (int y = 0; y < s.height; ++y) {
    for (int x = 0; x < s.width; ++x) {
      const double v = s.value(x, y);
      const double t = std::isfinite(v) ? std::clamp((v - lo) / (hi - lo), 0.0, 1.0) : 0.0;  // NaN backgrounds are black
      const auto c = static_cast<uint8_t>(std::lround(255 * t));
      uint8_t* px = img.pixel(x, y);
      px[0] = px[1] = px[2] = c;
      px[3] = 255;
    }
  }
  return img;
}

}  // namespace anthesis::volume
