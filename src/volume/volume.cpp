#include "volume/volume.h"

#include <algorithm>
#include <cstdlib>
#include <new>

#include <sys/mman.h>
#include <cmath>
#include <limits>

#include <tbb/parallel_for.h>
#include <tbb/parallel_reduce.h>
#include <tbb/blocked_range.h>

#include "core/error.h"

namespace anthesis::volume {

namespace detail {

constexpr size_t kHugePage = size_t{2} << 20;
constexpr size_t kHugeFrom = size_t{8} << 20;  // smaller blocks use the ordinary heap

void* allocate_voxels(size_t bytes) {
  if (bytes < kHugeFrom) {
    void* p = std::malloc(bytes ? bytes : 1);
    if (!p) throw std::bad_alloc();
    return p;
  }
  const size_t rounded = (bytes + kHugePage - 1) / kHugePage * kHugePage;
  void* p = nullptr;
  if (posix_memalign(&p, kHugePage, rounded) != 0 || !p) throw std::bad_alloc();
  ::madvise(p, rounded, MADV_HUGEPAGE);  // a hint; without huge pages it changes nothing
  return p;
}

void free_voxels(void* p, size_t) noexcept { std::free(p); }

}  // namespace detail

Vec3 Grid::index_of(const Vec3& point) const {
  // The direction is orthonormal (check()), so its inverse is its transpose.
  return (direction.transpose() * (point - origin)).cwiseQuotient(spacing);
}

bool Grid::same_as(const Grid& o, double tolerance) const {
  return dims == o.dims && (spacing - o.spacing).cwiseAbs().maxCoeff() <= tolerance &&
         (origin - o.origin).cwiseAbs().maxCoeff() <= tolerance &&
         (direction - o.direction).cwiseAbs().maxCoeff() <= tolerance;
}

void Grid::check(const std::string& what) const {
  for (int a = 0; a < 3; ++a) {
    if (dims[a] <= 0) {
      throw InputError(what + ": dimension " + std::to_string(a) + " is " + std::to_string(dims[a]) +
                       "; a volume needs at least one voxel along each axis");
    }
  }
  if (dims[0] > kMaxVoxels / dims[1] || dims[0] * dims[1] > kMaxVoxels / dims[2]) {
    throw InputError(what + ": " + std::to_string(dims[0]) + " x " + std::to_string(dims[1]) + " x " +
                     std::to_string(dims[2]) + " voxels is more than the 2^31 Anthesis accepts");
  }
  for (int a = 0; a < 3; ++a) {
    if (!std::isfinite(spacing[a]) || spacing[a] <= 0) {
      throw InputError(what + ": spacing " + std::to_string(a) + " is " + std::to_string(spacing[a]) +
                       " mm; it must be positive and finite");
    }
  }
  if (!origin.allFinite()) throw InputError(what + ": the origin is not finite");
  if (!direction.allFinite() || (direction.transpose() * direction - Mat3::Identity()).cwiseAbs().maxCoeff() > 1e-4) {
    throw InputError(what + ": the direction matrix is not orthonormal");
  }
}

template <typename T>
Volume<T> Volume<T>::uninitialized(const Grid& g) {
  g.check("volume");
  Volume v;
  v.grid = g;
  v.data.resize(static_cast<size_t>(g.voxel_count()));
  return v;
}

template <typename T>
Volume<T>::Volume(const Grid& g, T fill) : Volume(uninitialized(g)) {
  // Filled in parallel, which also places the pages near the threads that use them.
  tbb::parallel_for(tbb::blocked_range<size_t>(0, data.size(), 1 << 18), [&](const tbb::blocked_range<size_t>& r) {
    std::fill(data.begin() + static_cast<std::ptrdiff_t>(r.begin()), data.begin() + static_cast<std::ptrdiff_t>(r.end()), fill);
  });
}

template <typename T>
T Volume<T>::clamped(int64_t i, int64_t j, int64_t k) const {
  i = std::clamp<int64_t>(i, 0, grid.dims[0] - 1);
  j = std::clamp<int64_t>(j, 0, grid.dims[1] - 1);
  k = std::clamp<int64_t>(k, 0, grid.dims[2] - 1);
  return at(i, j, k);
}

template <typename T>
double Volume<T>::sample(const Vec3& index) const {
  if (!index.allFinite()) return std::numeric_limits<double>::quiet_NaN();
  double c[3];
  int64_t i0[3];
  double f[3];
  for (int a = 0; a < 3; ++a) {
    c[a] = std::clamp(index[a], 0.0, static_cast<double>(grid.dims[a] - 1));
    i0[a] = std::min<int64_t>(static_cast<int64_t>(std::floor(c[a])), std::max<int64_t>(grid.dims[a] - 2, 0));
    f[a] = grid.dims[a] > 1 ? c[a] - static_cast<double>(i0[a]) : 0.0;
  }
  const int64_t di = grid.dims[0] > 1 ? 1 : 0;
  const int64_t dj = grid.dims[1] > 1 ? 1 : 0;
  const int64_t dk = grid.dims[2] > 1 ? 1 : 0;
  auto v = [&](int64_t a, int64_t b, int64_t e) {
    return static_cast<double>(at(i0[0] + a * di, i0[1] + b * dj, i0[2] + e * dk));
  };
  const double x00 = v(0, 0, 0) * (1 - f[0]) + v(1, 0, 0) * f[0];
  const double x10 = v(0, 1, 0) * (1 - f[0]) + v(1, 1, 0) * f[0];
  const double x01 = v(0, 0, 1) * (1 - f[0]) + v(1, 0, 1) * f[0];
  const double x11 = v(0, 1, 1) * (1 - f[0]) + v(1, 1, 1) * f[0];
  const double y0 = x00 * (1 - f[1]) + x10 * f[1];
  const double y1 = x01 * (1 - f[1]) + x11 * f[1];
  return y0 * (1 - f[2]) + y1 * f[2];
}

template struct Volume<uint8_t>;
template struct Volume<uint16_t>;
template struct Volume<float>;

std::string to_string(VoxelType t) {
  switch (t) {
    case VoxelType::u8: return "uint8";
    case VoxelType::u16: return "uint16";
    case VoxelType::f32: return "float";
  }
  return "?";
}

VoxelType voxel_type_from_string(const std::string& s) {
  if (s == "uint8" || s == "u8") return VoxelType::u8;
  if (s == "uint16" || s == "u16") return VoxelType::u16;
  if (s == "float" || s == "float32" || s == "f32") return VoxelType::f32;
  throw InputError("voxel type '" + s + "' is not one of uint8, uint16, float");
}

VoxelType type_of(const AnyVolume& v) {
  return v.index() == 0 ? VoxelType::u8 : v.index() == 1 ? VoxelType::u16 : VoxelType::f32;
}

const Grid& grid_of(const AnyVolume& v) {
  return std::visit([](const auto& x) -> const Grid& { return x.grid; }, v);
}
Grid& grid_of(AnyVolume& v) {
  return std::visit([](auto& x) -> Grid& { return x.grid; }, v);
}

template <typename T>
Stats stats(const Volume<T>& v) {
  struct Acc {
    double lo = std::numeric_limits<double>::infinity();
    double hi = -std::numeric_limits<double>::infinity();
    double sum = 0;
    int64_t nonzero = 0;
  };
  // Deterministic reduce: the same chunks summed in the same tree at any thread count, so the
  // mean is the same bits on one core or many.
  const Acc acc = tbb::parallel_deterministic_reduce(
      tbb::blocked_range<size_t>(0, v.data.size(), 1 << 16), Acc{},
      [&](const tbb::blocked_range<size_t>& r, Acc a) {
        double partial = 0;
        for (size_t n = r.begin(); n != r.end(); ++n) {
          const double x = static_cast<double>(v.data[n]);
          a.lo = std::min(a.lo, x);
          a.hi = std::max(a.hi, x);
          partial += x;
          a.nonzero += x != 0 ? 1 : 0;
        }
        a.sum += partial;
        return a;
      },
      [](Acc a, const Acc& b) {
        a.lo = std::min(a.lo, b.lo);
        a.hi = std::max(a.hi, b.hi);
        a.sum += b.sum;
        a.nonzero += b.nonzero;
        return a;
      });
  Stats s;
  if (v.data.empty()) return s;
  s.min = acc.lo;
  s.max = acc.hi;
  s.mean = acc.sum / static_cast<double>(v.data.size());
  s.nonzero = acc.nonzero;
  return s;
}
template Stats stats(const Volume<uint8_t>&);
template Stats stats(const Volume<uint16_t>&);
template Stats stats(const Volume<float>&);

Stats stats(const AnyVolume& v) {
  return std::visit([](const auto& x) { return stats(x); }, v);
}

namespace {

template <typename To, typename From>
Volume<To> cast(const Volume<From>& v) {
  Volume<To> out;
  out.grid = v.grid;
  out.data.resize(v.data.size());
  for (size_t n = 0; n < v.data.size(); ++n) {
    if constexpr (std::is_floating_point_v<To>) {
      out.data[n] = static_cast<To>(v.data[n]);
    } else {
      const double x = static_cast<double>(v.data[n]);
      const double lo = 0.0;
      const double hi = static_cast<double>(std::numeric_limits<To>::max());
      out.data[n] = static_cast<To>(std::isnan(x) ? 0.0 : std::clamp(std::round(x), lo, hi));
    }
  }
  return out;
}

}  // namespace

Volume<float> to_float(const AnyVolume& v) {
  return std::visit([](const auto& x) { return cast<float>(x); }, v);
}

AnyVolume convert(const AnyVolume& v, VoxelType to) {
  return std::visit(
      [to](const auto& x) -> AnyVolume {
        switch (to) {
          case VoxelType::u8: return cast<uint8_t>(x);
          case VoxelType::u16: return cast<uint16_t>(x);
          case VoxelType::f32: return cast<float>(x);
        }
        return cast<float>(x);
      },
      v);
}

namespace {
template <typename To, typename From>
Volume<To> windowed(const Volume<From>& v, double lo, double hi) {
  Volume<To> out;
  out.grid = v.grid;
  out.data.resize(v.data.size());
  const double top = std::is_floating_point_v<To> ? 1.0 : static_cast<double>(std::numeric_limits<To>::max());
  const double k = top / (hi - lo);
  for (size_t n = 0; n < v.data.size(); ++n) {
    const double x = static_cast<double>(v.data[n]);
    const double y = std::isnan(x) ? 0.0 : std::clamp((x - lo) * k, 0.0, top);
    out.data[n] = static_cast<To>(std::is_floating_point_v<To> ? y : std::round(y));
  }
  return out;
}
}  // namespace

AnyVolume window(const AnyVolume& v, VoxelType to, double lo, double hi) {
  if (!std::isfinite(lo) || !std::isfinite(hi) || !(hi > lo))
    throw InputError("window [" + std::to_string(lo) + ", " + std::to_string(hi) + "] must be two finite values, low below high");
  return std::visit(
      [&](const auto& x) -> AnyVolume {
        switch (to) {
          case VoxelType::u8: return windowed<uint8_t>(x, lo, hi);
          case VoxelType::u16: return windowed<uint16_t>(x, lo, hi);
          case VoxelType::f32: return windowed<float>(x, lo, hi);
        }
        return windowed<float>(x, lo, hi);
      },
      v);
}

}  // namespace anthesis::volume
