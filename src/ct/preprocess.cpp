// Preprocessing of paper 000: the 8-bit scale, V_f, d^b, the tensor field and D.
#include "ct/preprocess.h"

#include <tbb/parallel_for.h>

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <array>
#include <cmath>
#include <deque>
#include <string>

#include "core/error.h"
#include "volume/filters.h"

namespace anthesis::ct {
namespace {

using volume::Grid;
using volume::Volume;

/// Runs `f(line_start, stride, length)` for every line of the grid along `axis`, in parallel.
template <typename F>
void for_each_line(const Grid& g, int axis, F&& f) {
  const int64_t nx = g.dims[0], ny = g.dims[1], nz = g.dims[2];
  const int64_t stride = axis == 0 ? 1 : axis == 1 ? nx : nx * ny;
  const int64_t length = g.dims[static_cast<size_t>(axis)];
  const int64_t a = axis == 0 ? ny : nx, b = axis == 2 ? ny : nz;  // the two other axes
  tbb::parallel_for(int64_t{0}, b, [&](int64_t q) {
    for (int64_t p = 0; p < a; ++p) {
      int64_t start = 0;
      if (axis == 0) start = nx * (p + ny * q);
      if (axis == 1) start = p + nx * ny * q;
      if (axis == 2) start = p + nx * q;
      f(start, stride, length);
    }
  });
}

/// Window sums along one axis: out[x] = sum of in over [x - r, x + r] clipped to the line.
void box_sum_axis(const Grid& g, int axis, int r, const std::vector<float>& in, std::vector<float>& out) {
  for_each_line(g, axis, [&](int64_t s, int64_t st, int64_t n) {
    double sum = 0.0;
    for (int64_t x = 0; x < std::min<int64_t>(r, n); ++x) sum += in[static_cast<size_t>(s + x * st)];
    for (int64_t x = 0; x < n; ++x) {
      if (x + r < n) sum += in[static_cast<size_t>(s + (x + r) * st)];
      if (x - r - 1 >= 0) sum -= in[static_cast<size_t>(s + (x - r - 1) * st)];
      out[static_cast<size_t>(s + x * st)] = static_cast<float>(sum);
    }
  });
}

/// The (2r+1)^3 window sums of `v`, clipped at the border.
std::vector<float> box_sum(const Grid& g, int r, std::vector<float> v) {
  std::vector<float> tmp(v.size());
  box_sum_axis(g, 0, r, v, tmp);
  box_sum_axis(g, 1, r, tmp, v);
  box_sum_axis(g, 2, r, v, tmp);
  return tmp;
}

/// Running extremum along one axis with a monotonic deque (O(n) a line).
template <typename Better>
void box_extremum_axis(const Grid& g, int axis, int r, const Volume<uint8_t>& in, Volume<uint8_t>& out, Better better) {
  for_each_line(g, axis, [&](int64_t s, int64_t st, int64_t n) {
    std::deque<int64_t> q;  // positions whose values are monotone, best at the front
    int64_t next = 0;
    for (int64_t x = 0; x < n; ++x) {
      for (; next <= std::min(n - 1, x + r); ++next) {
        const uint8_t v = in.data[static_cast<size_t>(s + next * st)];
        while (!q.empty() && !better(in.data[static_cast<size_t>(s + q.back() * st)], v)) q.pop_back();
        q.push_back(next);
      }
      while (q.front() < x - r) q.pop_front();
      out.data[static_cast<size_t>(s + x * st)] = in.data[static_cast<size_t>(s + q.front() * st)];
    }
  });
}

template <typename Better>
Volume<uint8_t> box_extremum(const Volume<uint8_t>& v, int radius, Better better) {
  Volume<uint8_t> a = Volume<uint8_t>::uninitialized(v.grid), b = Volume<uint8_t>::uninitialized(v.grid);
  box_extremum_axis(v.grid, 0, radius, v, a, better);
  box_extremum_axis(v.grid, 1, radius, a, b, better);
  box_extremum_axis(v.grid, 2, radius, b, a, better);
  return a;
}

/// A grid of the same dimensions with unit spacing and no rotation: index space.
Grid index_grid(const Grid& g) {
  Grid u;
  u.dims = g.dims;
  return u;
}

}  // namespace

Mat3 TensorFrame::frame() const {
  Mat3 u;
  for (int c = 0; c < 3; ++c) u.col(c) = axis(c);
  return u;
}

size_t Preprocessed::bytes() const {
  return intensity.data.size() + foreground.data.size() + 4 * (boundary.data.size() + centeredness.data.size()) +
         4 * tensor_slot.size() + sizeof(TensorFrame) * tensors.size();
}

const std::array<std::array<int, 3>, 26>& neighbour_offsets() {
  static const auto table = [] {
    std::array<std::array<int, 3>, 26> t{};
    int n = 0;
    for (int dz = -1; dz <= 1; ++dz)
      for (int dy = -1; dy <= 1; ++dy)
        for (int dx = -1; dx <= 1; ++dx)
          if (dx || dy || dz) t[static_cast<size_t>(n++)] = {dx, dy, dz};
    return t;
  }();
  return table;
}

bool Preprocessed::inside(const Vec3& p) const {
  for (int a = 0; a < 3; ++a)
    if (!(p[a] > -0.5 && p[a] < grid.dims[static_cast<size_t>(a)] - 0.5)) return false;
  return true;
}

const TensorFrame& Preprocessed::tensor_at(int64_t voxel) const {
  static const TensorFrame identity;
  const int32_t s = tensor_slot.empty() ? -1 : tensor_slot[static_cast<size_t>(voxel)];
  return s < 0 ? identity : tensors[static_cast<size_t>(s)];
}

volume::Volume<uint8_t> intensity_8bit(const volume::AnyVolume& v, volume::Stats* range) {
  const Grid& g = volume::grid_of(v);
  if (g.empty()) throw InputError("the CT volume is empty");
  if (const auto* f = std::get_if<Volume<float>>(&v)) {
    const auto bad = std::find_if(f->data.begin(), f->data.end(), [](float x) { return !std::isfinite(x); });
    if (bad != f->data.end())
      throw InputError("the CT volume holds values that are not finite numbers (NaN or infinity), the first at voxel " +
                       std::to_string(bad - f->data.begin()));
  }
  const volume::Stats s = volume::stats(v);
  if (!std::isfinite(s.min) || !std::isfinite(s.max)) throw InputError("the CT volume holds values that are not finite numbers (NaN or infinity)");
  if (s.min == s.max) throw InputError("the CT volume is constant (every voxel " + std::to_string(s.min) + "): there is nothing to reconstruct");
  if (range) *range = s;
  if (const auto* u8 = std::get_if<Volume<uint8_t>>(&v)) return *u8;
  return std::get<Volume<uint8_t>>(volume::window(v, volume::VoxelType::u8, s.min, s.max));
}

int otsu_threshold(const volume::Volume<uint8_t>& v) {
  std::array<double, 256> h{};
  for (const uint8_t x : v.data) h[x] += 1.0;
  const double total = static_cast<double>(v.data.size());
  double sum = 0.0;
  for (int i = 0; i < 256; ++i) sum += i * h[static_cast<size_t>(i)];
  double w0 = 0.0, sum0 = 0.0, best = -1.0;
  int t = 0;
  for (int i = 0; i < 255; ++i) {
    w0 += h[static_cast<size_t>(i)];
    sum0 += i * h[static_cast<size_t>(i)];
    const double w1 = total - w0;
    if (w0 == 0.0 || w1 == 0.0) continue;
    const double m0 = sum0 / w0, m1 = (sum - sum0) / w1;
    const double between = w0 * w1 * (m0 - m1) * (m0 - m1);
    if (between > best) best = between, t = i;
  }
  return t;  // foreground is I > t
}

int background_threshold(const volume::Volume<uint8_t>& v, double k) {
  std::array<double, 256> h{};
  for (const uint8_t x : v.data) h[x] += 1.0;
  int mode = 0;
  for (int i = 1; i < 256; ++i)
    if (h[static_cast<size_t>(i)] > h[static_cast<size_t>(mode)]) mode = i;
  // A spike at 0 (padding outside the reconstructed field, or air masked to 0) is not the air's
  // noise when the darker class holds a real peak of its own: take that one.
  const int otsu = otsu_threshold(v);
  if (mode == 0 && otsu > 2) {
    double rest = 0;
    int second = 1;
    for (int i = 1; i < otsu; ++i) {
      rest += h[static_cast<size_t>(i)];
      if (h[static_cast<size_t>(i)] > h[static_cast<size_t>(second)]) second = i;
    }
    if (rest >= 0.1 * static_cast<double>(v.data.size()) && second > 1) mode = second;
  }
  // The half width at half maximum on the peak's lower side (the tissue lies above it); at a
  // peak clipped at 0, the upper side's. A Gaussian's is 1.1774 sigma.
  const double half = 0.5 * h[static_cast<size_t>(mode)];
  int lo = mode, hi = mode;
  while (lo > 0 && h[static_cast<size_t>(lo)] > half) --lo;
  while (hi < 255 && h[static_cast<size_t>(hi)] > half) ++hi;
  const double hwhm = mode - lo >= 1 && lo > 0 ? mode - lo : hi - mode;
  const double sigma = std::max(0.5, hwhm / 1.1774);
  const int t = std::min(static_cast<int>(std::ceil(mode + k * sigma)), otsu);
  return std::clamp(t, std::min(mode + 2, 254), 254);
}

volume::Volume<uint8_t> sauvola(const volume::Volume<uint8_t>& v, double k, int radius, double range) {
  if (radius < 1 || radius > 50) throw InputError("Sauvola's radius must be 1-50 voxels, got " + std::to_string(radius));
  if (!(range > 0.0)) throw InputError("Sauvola's range R must be positive");
  const Grid& g = v.grid;
  std::vector<float> a(v.data.size()), b(v.data.size());
  tbb::parallel_for(size_t{0}, v.data.size(), [&](size_t i) {
    a[i] = v.data[i];
    b[i] = static_cast<float>(v.data[i]) * v.data[i];
  });
  const std::vector<float> s1 = box_sum(g, radius, std::move(a)), s2 = box_sum(g, radius, std::move(b));
  auto count = [&](int axis, int64_t x) {
    const int64_t n = g.dims[static_cast<size_t>(axis)];
    return static_cast<double>(std::min(x + radius, n - 1) - std::max<int64_t>(x - radius, 0) + 1);
  };
  Volume<uint8_t> out = Volume<uint8_t>::uninitialized(g);
  tbb::parallel_for(int64_t{0}, g.dims[2], [&](int64_t kk) {
    for (int64_t j = 0; j < g.dims[1]; ++j)
      for (int64_t i = 0; i < g.dims[0]; ++i) {
        const size_t x = static_cast<size_t>(v.index(i, j, kk));
        const double n = count(0, i) * count(1, j) * count(2, kk);
        const double m = s1[x] / n, var = std::max(0.0, s2[x] / n - m * m);
        const double t = m * (1.0 + k * (std::sqrt(var) / range - 1.0));
        out.data[x] = v.data[x] > t ? 1 : 0;
      }
  });
  return out;
}

volume::Volume<uint8_t> box_max(const volume::Volume<uint8_t>& v, int radius) {
  return box_extremum(v, radius, [](uint8_t a, uint8_t b) { return a > b; });
}
volume::Volume<uint8_t> box_min(const volume::Volume<uint8_t>& v, int radius) {
  return box_extremum(v, radius, [](uint8_t a, uint8_t b) { return a < b; });
}

Preprocessed preprocess(const volume::AnyVolume& input, const PreprocessOptions& opt) {
  const Grid& grid = volume::grid_of(input);
  for (int a = 0; a < 3; ++a)
    if (grid.dims[static_cast<size_t>(a)] < 3)
      throw InputError("the CT volume is " + std::to_string(grid.dims[static_cast<size_t>(a)]) + " voxel(s) thick along axis " +
                       std::to_string(a) + ": a reconstruction needs at least 3");
  if (!(opt.sigma > 0.0 && opt.sigma <= 20.0)) throw InputError("the tensor's sigma must be in (0, 20] voxels");
  if (opt.centeredness_radius < 1 || opt.centeredness_radius > 50) throw InputError("the centeredness radius must be 1-50 voxels");
  const core::Progress progress(opt.progress);
  Preprocessed p;
  p.grid = grid;
  volume::Stats input_range;
  p.intensity = intensity_8bit(input, &input_range);
  p.intensity.grid = index_grid(grid);
  if (!std::holds_alternative<Volume<uint8_t>>(input)) p.input_min = input_range.min, p.input_max = input_range.max;
  const Grid& g = p.intensity.grid;
  progress.report(0.05);
  // V_f: the global threshold AND Sauvola's binarisation.
  p.threshold = opt.input_threshold ? std::clamp(p.to_8bit(*opt.input_threshold), 0.0, 255.0)
                : opt.threshold >= 0.0 ? opt.threshold
                : opt.background_sigmas > 0 ? background_threshold(p.intensity, opt.background_sigmas)
                                            : otsu_threshold(p.intensity);
  if (p.threshold > 255.0) throw InputError("the CT threshold is on the 8-bit scale: 0-255, got " + std::to_string(p.threshold));
  p.foreground = sauvola(p.intensity, opt.sauvola_k, opt.sauvola_radius, opt.sauvola_range);
  int64_t kept = 0;
  for (size_t i = 0; i < p.foreground.data.size(); ++i) {
    p.foreground.data[i] = p.foreground.data[i] && p.intensity.data[i] > p.threshold;
    kept += p.foreground.data[i];
  }
  p.foreground_voxels = kept;
  if (kept == 0)
    throw InputError("no voxel is above the CT threshold " + std::to_string(p.threshold) + " and Sauvola's binarisation: lower --threshold");
  progress.report(0.2);
  // d^b: voxels to the nearest voxel outside V_f, minus one, so boundary voxels have 0.
  {
    Volume<uint8_t> outside(g);
    for (size_t i = 0; i < outside.data.size(); ++i) outside.data[i] = p.foreground.data[i] ? 0 : 1;
    p.boundary = volume::distance_transform(outside);
    for (size_t i = 0; i < p.boundary.data.size(); ++i) {
      float& d = p.boundary.data[i];
      d = p.foreground.data[i] ? (std::isfinite(d) ? std::max(0.0f, d - 1.0f) : 1e6f) : 0.0f;
    }
  }
  progress.report(0.3);
  // D (Eq. 7), clamped away from 0 (a metric of D = 0 is not positive definite).
  {
    const Volume<uint8_t> hi = box_max(p.intensity, opt.centeredness_radius), lo = box_min(p.intensity, opt.centeredness_radius);
    p.centeredness = Volume<float>::uninitialized(g);
    tbb::parallel_for(size_t{0}, p.intensity.data.size(), [&](size_t i) {
      const double range = static_cast<double>(hi.data[i]) - lo.data[i];
      const double d = range > 0.0 ? (static_cast<double>(hi.data[i]) - p.intensity.data[i]) / range : 1.0;
      p.centeredness.data[i] = static_cast<float>(std::clamp(d, opt.min_centeredness, 1.0));
    });
  }
  progress.report(0.4);
  // T = I + G_sigma * (grad I grad I^T) (Eq. 3-4), in index space.
  std::array<Volume<float>, 6> t;  // xx, xy, xz, yy, yz, zz
  {
    // volume::gradient on the index-space grid: grey levels a voxel, central differences.
    Volume<float> f = Volume<float>::uninitialized(g);
    for (size_t i = 0; i < f.data.size(); ++i) f.data[i] = p.intensity.data[i];
    const volume::Gradient d = volume::gradient(f);
    for (auto& c : t) c = Volume<float>::uninitialized(g);
    tbb::parallel_for(size_t{0}, f.data.size(), [&](size_t x) {
      const float gx = d.x.data[x], gy = d.y.data[x], gz = d.z.data[x];
      t[0].data[x] = gx * gx, t[1].data[x] = gx * gy, t[2].data[x] = gx * gz;
      t[3].data[x] = gy * gy, t[4].data[x] = gy * gz, t[5].data[x] = gz * gz;
    });
  }
  progress.report(0.5);
  volume::GaussianOptions go;
  go.sigma = opt.sigma;  // the grid is index space: one voxel is 1
  for (int c = 0; c < 6; ++c) {
    t[static_cast<size_t>(c)] = volume::gaussian_smooth(t[static_cast<size_t>(c)], go);
    progress.report(0.5 + 0.06 * (c + 1));
  }
  // Kept near V_f only: slots by slice, so the decomposition runs in parallel.
  const Volume<float> to_vf = volume::distance_transform(p.foreground);
  p.tensor_slot.assign(p.intensity.data.size(), -1);
  std::vector<int64_t> slice_start(static_cast<size_t>(g.dims[2]) + 1, 0);
  const int64_t per_slice = g.dims[0] * g.dims[1];
  for (int64_t k = 0; k < g.dims[2]; ++k) {
    int64_t n = 0;
    for (int64_t x = k * per_slice; x < (k + 1) * per_slice; ++x) n += to_vf.data[static_cast<size_t>(x)] <= opt.tensor_margin;
    slice_start[static_cast<size_t>(k) + 1] = slice_start[static_cast<size_t>(k)] + n;
  }
  if (slice_start.back() > INT32_MAX) throw InputError("the CT foreground is too large for the tensor field (over 2^31 voxels)");
  p.tensors.resize(static_cast<size_t>(slice_start.back()));
  tbb::parallel_for(int64_t{0}, g.dims[2], [&](int64_t k) {
    int64_t s = slice_start[static_cast<size_t>(k)];
    for (int64_t x = k * per_slice; x < (k + 1) * per_slice; ++x) {
      if (to_vf.data[static_cast<size_t>(x)] > opt.tensor_margin) continue;
      const size_t u = static_cast<size_t>(x);
      Eigen::Matrix3d m;
      m << 1.0 + t[0].data[u], t[1].data[u], t[2].data[u], t[1].data[u], 1.0 + t[3].data[u], t[4].data[u], t[2].data[u], t[4].data[u],
          1.0 + t[5].data[u];
      Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es;
      es.computeDirect(m);
      TensorFrame& f = p.tensors[static_cast<size_t>(s)];
      for (int r = 0; r < 3; ++r) {  // ascending from Eigen: lambda_1 is the largest
        f.lambda[r] = static_cast<float>(std::max(1.0, es.eigenvalues()[2 - r]));
        const Eigen::Vector3d e = es.eigenvectors().col(2 - r).normalized();
        for (int c = 0; c < 3; ++c) f.e[r][c] = static_cast<float>(e[c]);
      }
      p.tensor_slot[u] = static_cast<int32_t>(s++);
    }
  });
  progress.report(1.0);
  return p;
}

}  // namespace anthesis::ct
