#pragma once
/// Dense 3D images (CT volumes, label volumes, distance fields) with voxel spacing, origin and
/// orientation. Lengths are millimetres, as CT users and every volume format give them; a voxel
/// index (i, j, k) maps to the physical point origin + direction * (spacing .* (i, j, k)).
#include <array>
#include <memory>
#include <type_traits>
#include <utility>
#include <cstdint>
#include <string>
#include <variant>
#include <vector>

#include "core/types.h"

namespace anthesis::volume {

using core::Mat3;
using core::Vec3;

/// Where the voxels of a volume sit: dimensions, spacing, origin and axis directions.
struct Grid {
  std::array<int64_t, 3> dims{0, 0, 0};  ///< voxels along i (x), j (y), k (z); i varies fastest
  Vec3 spacing = Vec3::Ones();           ///< voxel pitch along i, j, k, mm
  Vec3 origin = Vec3::Zero();            ///< physical position of voxel (0, 0, 0), mm
  Mat3 direction = Mat3::Identity();     ///< columns: the physical directions of i, j, k

  int64_t voxel_count() const { return dims[0] * dims[1] * dims[2]; }
  bool empty() const { return voxel_count() == 0; }
  bool contains(int64_t i, int64_t j, int64_t k) const {
    return i >= 0 && j >= 0 && k >= 0 && i < dims[0] && j < dims[1] && k < dims[2];
  }
  /// Physical point (mm) of a continuous voxel index.
  Vec3 point_of(const Vec3& index) const { return origin + direction * spacing.cwiseProduct(index); }
  /// Continuous voxel index of a physical point (mm).
  Vec3 index_of(const Vec3& point) const;
  /// Same dimensions, and spacing, origin and direction equal within `tolerance` (mm).
  bool same_as(const Grid& o, double tolerance = 1e-6) const;
  /// Throws InputError naming `what` for non-positive or huge dimensions, non-positive or
  /// non-finite spacing, non-finite origin or a direction matrix that is not a rotation or
  /// reflection (orthonormal within 1e-4).
  void check(const std::string& what) const;
};

/// Largest volume Anthesis accepts (voxels): 2^31, 8 GiB of float.
constexpr int64_t kMaxVoxels = int64_t{1} << 31;

namespace detail {
/// Voxel storage: large blocks are 2 MiB aligned and marked for transparent huge pages, since
/// first touching a fresh 200 MB volume page by 4 KiB page costs more than a filter pass.
void* allocate_voxels(size_t bytes);
void free_voxels(void* p, size_t bytes) noexcept;
}  // namespace detail

/// An allocator that leaves scalars uninitialised on resize, so a volume about to be
/// overwritten is not first filled with zeros in one serial pass (half the cost of a filter).
template <typename T>
struct UninitializedAllocator : std::allocator<T> {
  using value_type = T;
  T* allocate(size_t n) { return static_cast<T*>(detail::allocate_voxels(n * sizeof(T))); }
  void deallocate(T* p, size_t n) noexcept { detail::free_voxels(p, n * sizeof(T)); }
  bool operator==(const UninitializedAllocator&) const noexcept { return true; }
  template <typename U>
  struct rebind {
    using other = UninitializedAllocator<U>;
  };
  UninitializedAllocator() = default;
  template <typename U>
  UninitializedAllocator(const UninitializedAllocator<U>&) noexcept {}
  template <typename U>
  void construct(U* p) noexcept(std::is_nothrow_default_constructible_v<U>) {
    ::new (static_cast<void*>(p)) U;
  }
  template <typename U, typename... Args>
  void construct(U* p, Args&&... args) {
    ::new (static_cast<void*>(p)) U(std::forward<Args>(args)...);
  }
};

/// A dense volume of one scalar type. Data are stored with i fastest, then j, then k.
template <typename T>
struct Volume {
  using value_type = T;
  using Data = std::vector<T, UninitializedAllocator<T>>;
  Grid grid;
  Data data;

  Volume() = default;
  /// Every voxel set to `fill`, in parallel.
  explicit Volume(const Grid& g, T fill = T{});
  /// A volume whose voxels are left unset, for a filter that writes every one of them.
  static Volume uninitialized(const Grid& g);

  int64_t index(int64_t i, int64_t j, int64_t k) const {
    return i + grid.dims[0] * (j + grid.dims[1] * k);
  }
  T& at(int64_t i, int64_t j, int64_t k) { return data[static_cast<size_t>(index(i, j, k))]; }
  const T& at(int64_t i, int64_t j, int64_t k) const { return data[static_cast<size_t>(index(i, j, k))]; }
  /// The value at the voxel nearest (i, j, k) clamped into the volume.
  T clamped(int64_t i, int64_t j, int64_t k) const;
  /// Trilinear interpolation at a continuous voxel index; clamps to the border outside; NaN for
  /// a non-finite index.
  double sample(const Vec3& index) const;
  /// Trilinear interpolation at a physical point (mm).
  double sample_at(const Vec3& point) const { return sample(grid.index_of(point)); }
  bool operator==(const Volume& o) const { return grid.same_as(o.grid, 0.0) && data == o.data; }
};

/// The scalar types volume files carry and the pipelines use.
enum class VoxelType { u8, u16, f32 };
std::string to_string(VoxelType t);
/// Parses "uint8", "uint16" or "float"; throws InputError naming the choices.
VoxelType voxel_type_from_string(const std::string& s);

/// A volume of any of the supported scalar types.
using AnyVolume = std::variant<Volume<uint8_t>, Volume<uint16_t>, Volume<float>>;

VoxelType type_of(const AnyVolume& v);
const Grid& grid_of(const AnyVolume& v);
Grid& grid_of(AnyVolume& v);

/// Value range and mean of a volume.
struct Stats {
  double min = 0;
  double max = 0;
  double mean = 0;
  int64_t nonzero = 0;  ///< voxels with a value other than 0
};
template <typename T>
Stats stats(const Volume<T>& v);
Stats stats(const AnyVolume& v);

/// The values as float, same grid.
Volume<float> to_float(const AnyVolume& v);
/// Converts to another type; values outside the target's range are clamped and fractions
/// rounded to the nearest integer (that is what converting a float field to uint8 asks for).
AnyVolume convert(const AnyVolume& v, VoxelType to);
/// Converts to another type with the values in [lo, hi] mapped linearly onto the target's whole
/// range (0-255, 0-65535; [0, 1] for float), those outside clamped: a CT's 0-3653 into 8 bits
/// keeps its order and contrast. Throws InputError unless lo < hi, both finite.
AnyVolume window(const AnyVolume& v, VoxelType to, double lo, double hi);

extern template struct Volume<uint8_t>;
extern template struct Volume<uint16_t>;
extern template struct Volume<float>;

}  // namespace anthesis::volume
