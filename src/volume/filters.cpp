#include "volume/filters.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <memory>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include "core/error.h"

namespace anthesis::volume {
namespace {

constexpr float kInf = std::numeric_limits<float>::infinity();

std::vector<float> gaussian_kernel(double sigma_voxels, double truncate) {
  const int radius = static_cast<int>(std::ceil(truncate * sigma_voxels));
  std::vector<float> w(static_cast<size_t>(2 * radius + 1));
  double sum = 0;
  for (int t = -radius; t <= radius; ++t) {
    const double x = std::exp(-0.5 * t * t / (sigma_voxels * sigma_voxels));
    w[static_cast<size_t>(t + radius)] = static_cast<float>(x);
    sum += x;
  }
  for (float& x : w) x = static_cast<float>(x / sum);
  return w;
}

// GCC's vector extension: 8 floats, at any float's alignment, read through float pointers.
using Lanes8 = float __attribute__((vector_size(32), aligned(4), may_alias));

// dst[i] = sum over taps t of w[t] * rows[t][i], for a symmetric kernel of 2 r + 1 taps: the
// mirrored rows are added before they are weighed, and 16 outputs at a time are summed in
// registers and stored once. Built twice, for AVX2 and for the baseline, and chosen when the
// program loads (GCC's target_clones), so one binary runs everywhere and uses the wide lanes
// where the processor has them.
__attribute__((target_clones("arch=x86-64-v3", "default")))
void weigh_rows(const float* const* __restrict rows, const float* __restrict w, int radius, float* __restrict dst, int64_t n) {
  const float* mid = rows[radius];
  const float wm = w[radius];
  int64_t i = 0;
  for (; i + 16 <= n; i += 16) {
    using In = const Lanes8*;
    Lanes8 a0 = wm * *In(mid + i), a1 = wm * *In(mid + i + 8);
    for (int t = 0; t < radius; ++t) {
      const float* lo = rows[t] + i;
      const float* hi = rows[2 * radius - t] + i;
      const float wt = w[t];
      a0 += wt * (*In(lo) + *In(hi));
      a1 += wt * (*In(lo + 8) + *In(hi + 8));
    }
    *reinterpret_cast<Lanes8*>(dst + i) = a0;
    *reinterpret_cast<Lanes8*>(dst + i + 8) = a1;
  }
  for (; i < n; ++i) {
    float acc = wm * mid[i];
    for (int t = 0; t < radius; ++t) acc += w[t] * (rows[t][i] + rows[2 * radius - t][i]);
    dst[i] = acc;
  }
}

// Felzenszwalb-Huttenlocher lower envelope of parabolas along one line of squared distances
// f (infinity where no feature is known yet), sample pitch h. Writes the squared distances to d.
// `inv` holds 1 / (2 h dq) for every index distance dq, so the envelope needs no division.
struct EnvelopeScratch {
  std::vector<int64_t> v;  // parabolas of the envelope
  std::vector<double> g;   // their f + x^2
  std::vector<double> z;   // where each begins
};

void edt_line(const double* f, double* d, int64_t n, double h, const std::vector<double>& inv, EnvelopeScratch& e) {
  e.v.resize(static_cast<size_t>(n));
  e.g.resize(static_cast<size_t>(n));
  e.z.resize(static_cast<size_t>(n) + 1);
  int64_t* v = e.v.data();
  double* g = e.g.data();
  double* z = e.z.data();
  constexpr double kInfD = std::numeric_limits<double>::infinity();
  int64_t count = -1;
  for (int64_t q = 0; q < n; ++q) {
    if (!(f[q] < kInfD)) continue;
    const double xq = static_cast<double>(q) * h;
    const double gq = f[q] + xq * xq;
    double s = -kInfD;
    while (count >= 0) {
      s = (gq - g[count]) * inv[static_cast<size_t>(q - v[count])];
      if (s > z[count]) break;
      --count;
    }
    ++count;
    v[count] = q;
    g[count] = gq;
    z[count] = count == 0 ? -kInfD : s;
    z[count + 1] = kInfD;
  }
  if (count < 0) {
    for (int64_t q = 0; q < n; ++q) d[q] = kInfD;
    return;
  }
  int64_t c = 0;
  for (int64_t q = 0; q < n; ++q) {
    const double xq = static_cast<double>(q) * h;
    while (z[c + 1] < xq) ++c;
    const double dx = xq - static_cast<double>(v[c]) * h;
    d[q] = dx * dx + f[v[c]];
  }
}

constexpr int64_t kBlock = 16;  // lines solved together

// The lines of a block side by side, position-major (f[c * kBlock + t], lane t): for every
// position the best of f(c') + ((c' - c) h)^2 over samples ever farther away, all lanes at once,
// until the next sample's (k h)^2 alone reaches every lane's best (none farther can do better)
// or the line ends: the exact answer, found without the envelope's unpredictable branches, in
// about as many steps as the distance in samples. False, with d left unfinished, as soon as the
// block has taken `budget` steps (its voxels far from every feature): the block then goes to
// the lower envelope. kk[k] is (k h)^2. Built for AVX2 and for the baseline (target_clones);
// filters.cpp is compiled without contraction, so both give the same bits.
__attribute__((target_clones("arch=x86-64-v3", "default")))
bool edt_block_window(const float* __restrict f, float* __restrict d, int64_t n, const float* __restrict kk, int64_t budget) {
  static_assert(kBlock == 16, "two vectors of eight lanes");
  using In = const Lanes8*;
  using Mask8 = int __attribute__((vector_size(32)));
  for (int64_t c = 0; c < n; ++c) {
    Lanes8 best0 = *In(f + c * kBlock), best1 = *In(f + c * kBlock + 8);
    const int64_t reach = std::max(c, n - 1 - c);
    for (int64_t k = 1; k <= reach; ++k) {
      const float step = kk[k];
      if (k & 1) {  // every other step: one step too many does no harm, the test costs as much as a step
        const Mask8 open = (best0 > step) | (best1 > step);  // lanes a farther sample could still improve
        int any = 0;
        for (int t = 0; t < 8; ++t) any |= open[t];
        if (!any) break;
        budget -= 2;
        if (budget < 0) return false;
      }
      if (c - k >= 0) {
        const Lanes8 a0 = *In(f + (c - k) * kBlock) + step, a1 = *In(f + (c - k) * kBlock + 8) + step;
        best0 = a0 < best0 ? a0 : best0;
        best1 = a1 < best1 ? a1 : best1;
      }
      if (c + k < n) {
        const Lanes8 a0 = *In(f + (c + k) * kBlock) + step, a1 = *In(f + (c + k) * kBlock + 8) + step;
        best0 = a0 < best0 ? a0 : best0;
        best1 = a1 < best1 ? a1 : best1;
      }
    }
    *reinterpret_cast<Lanes8*>(d + c * kBlock) = best0;
    *reinterpret_cast<Lanes8*>(d + c * kBlock + 8) = best1;
  }
  return true;
}

// The squared-distance pass along axis 1 or 2: lines are gathered, solved and scattered a
// block of i at a time, so every cache line of the strided reads and writes serves the whole
// block instead of one line. A block is solved by widening windows (edt_block_window) where
// its voxels are near features along the axis, else by the lower envelope.
void edt_axis(Volume<float>& sq, int axis, bool take_sqrt) {
  const int64_t nx = sq.grid.dims[0], ny = sq.grid.dims[1], nz = sq.grid.dims[2];
  const int64_t n = axis == 1 ? ny : nz;
  const int64_t outer = axis == 1 ? nz : ny;
  const double h = sq.grid.spacing[axis];
  // The windows may take 24 steps a sample on average over a block, about half what the
  // envelope costs; a block that needs more is handed to the envelope.
  const int64_t budget = 24 * n;
  std::vector<double> inv(static_cast<size_t>(n) + 1, 0.0);
  for (int64_t dq = 1; dq <= n; ++dq) inv[static_cast<size_t>(dq)] = 1.0 / (2.0 * h * static_cast<double>(dq));
  std::vector<float> kk(static_cast<size_t>(n) + 1);
  for (int64_t k = 0; k <= n; ++k) kk[static_cast<size_t>(k)] = static_cast<float>((static_cast<double>(k) * h) * (static_cast<double>(k) * h));
  tbb::parallel_for(tbb::blocked_range<int64_t>(0, outer), [&](const tbb::blocked_range<int64_t>& r) {
    std::vector<float> fw(static_cast<size_t>(n * kBlock)), dw(static_cast<size_t>(n * kBlock));
    std::vector<double> f(static_cast<size_t>(n * kBlock)), d(static_cast<size_t>(n * kBlock));
    EnvelopeScratch scratch;
    for (int64_t o = r.begin(); o != r.end(); ++o) {
      for (int64_t i0 = 0; i0 < nx; i0 += kBlock) {
        const int64_t b = std::min(kBlock, nx - i0);
        for (int64_t c = 0; c < n; ++c) {
          const float* src = &sq.data[static_cast<size_t>(axis == 1 ? sq.index(i0, c, o) : sq.index(i0, o, c))];
          float* row = &fw[static_cast<size_t>(c * kBlock)];
          for (int64_t t = 0; t < b; ++t) row[t] = src[t];
          for (int64_t t = b; t < kBlock; ++t) row[t] = 0.0f;  // lanes past the volume's edge: settled at once
        }
        if (!edt_block_window(fw.data(), dw.data(), n, kk.data(), budget)) {
          for (int64_t t = 0; t < b; ++t) {
            for (int64_t c = 0; c < n; ++c) f[static_cast<size_t>(t * n + c)] = fw[static_cast<size_t>(c * kBlock + t)];
            edt_line(&f[static_cast<size_t>(t * n)], &d[static_cast<size_t>(t * n)], n, h, inv, scratch);
            for (int64_t c = 0; c < n; ++c) dw[static_cast<size_t>(c * kBlock + t)] = static_cast<float>(d[static_cast<size_t>(t * n + c)]);
          }
        }
        for (int64_t c = 0; c < n; ++c) {
          float* dst = &sq.data[static_cast<size_t>(axis == 1 ? sq.index(i0, c, o) : sq.index(i0, o, c))];
          const float* row = &dw[static_cast<size_t>(c * kBlock)];
          for (int64_t t = 0; t < b; ++t) dst[t] = take_sqrt ? std::sqrt(row[t]) : row[t];
        }
      }
    }
  });
}

}  // namespace

Volume<float> gaussian_smooth(const Volume<float>& v, const GaussianOptions& opt) {
  if (!(opt.sigma >= 0) || !std::isfinite(opt.sigma)) {
    throw InputError("gaussian sigma = " + std::to_string(opt.sigma) + " mm; it must be finite and >= 0");
  }
  if (!(opt.truncate > 0) || opt.truncate > 10) {
    throw InputError("gaussian truncate = " + std::to_string(opt.truncate) + "; it must be in (0, 10]");
  }
  if (v.data.empty()) return v;
  // A kernel under one voxel wide leaves the axis as it is (no kernel); one wider than the axis
  // is cut to the axis (beyond it the repeated border adds nothing new).
  std::array<std::vector<float>, 3> kernel;
  size_t taps = 1;
  for (int axis = 0; axis < 3; ++axis) {
    double s = opt.sigma / v.grid.spacing[axis];
    if (v.grid.dims[axis] < 2 || opt.truncate * s < 0.5) continue;
    s = std::min(s, static_cast<double>(v.grid.dims[axis]) / opt.truncate);
    kernel[static_cast<size_t>(axis)] = gaussian_kernel(s, opt.truncate);
    taps = std::max(taps, kernel[static_cast<size_t>(axis)].size());
  }
  if (kernel[0].empty() && kernel[1].empty() && kernel[2].empty()) return v;
  const int64_t nx = v.grid.dims[0], ny = v.grid.dims[1], nz = v.grid.dims[2];
  const int ri = static_cast<int>(kernel[0].size() / 2), rj = static_cast<int>(kernel[1].size() / 2),
            rk = static_cast<int>(kernel[2].size() / 2);
  // The output is the only volume written: the filters' cost beside a copy is mostly the pages
  // the kernel must clear for a new volume, so no intermediate volume is made. Along i and j a
  // slice at a time: its rows along i into a slice buffer, then along j into the output (every
  // inner loop over contiguous i). Then along k in place, a plane of constant j at a time.
  Volume<float> out = Volume<float>::uninitialized(v.grid);
  tbb::parallel_for(tbb::blocked_range<int64_t>(0, nz), [&](const tbb::blocked_range<int64_t>& r) {
    // The slice buffer is needed only between an i and a j pass, and is written before it is read.
    const bool both = !kernel[0].empty() && !kernel[1].empty();
    const auto slice = std::make_unique_for_overwrite<float[]>(both ? static_cast<size_t>(nx * ny) : 0);
    std::vector<float> line(static_cast<size_t>(nx + 2 * ri));
    std::vector<const float*> rows(taps);
    for (int64_t k = r.begin(); k != r.end(); ++k) {
      const float* src = &v.data[static_cast<size_t>(v.index(0, 0, k))];
      float* dst = &out.data[static_cast<size_t>(out.index(0, 0, k))];
      if (!kernel[0].empty()) {
        float* rows_out = both ? slice.get() : dst;  // the j pass reads the slice
        for (int64_t j = 0; j < ny; ++j) {
          const float* row = src + j * nx;
          for (int t = 0; t < ri; ++t) {
            line[static_cast<size_t>(t)] = row[0];
            line[static_cast<size_t>(nx + ri + t)] = row[nx - 1];
          }
          std::copy(row, row + nx, line.begin() + ri);
          for (size_t t = 0; t < kernel[0].size(); ++t) rows[t] = line.data() + t;
          weigh_rows(rows.data(), kernel[0].data(), ri, rows_out + j * nx, nx);
        }
        if (!both) continue;  // the i pass wrote the output itself
        src = slice.get();
      } else if (kernel[1].empty()) {
        std::copy(src, src + nx * ny, dst);  // only the k pass smooths
        continue;
      }
      for (int64_t j = 0; j < ny; ++j) {
        for (int t = -rj; t <= rj; ++t) rows[static_cast<size_t>(t + rj)] = src + std::clamp<int64_t>(j + t, 0, ny - 1) * nx;
        weigh_rows(rows.data(), kernel[1].data(), rj, dst + j * nx, nx);
      }
    }
  });
  if (kernel[2].empty()) return out;
  tbb::parallel_for(tbb::blocked_range<int64_t>(0, ny), [&](const tbb::blocked_range<int64_t>& r) {
    std::vector<float> plane(static_cast<size_t>(nx * nz));
    std::vector<const float*> rows(taps);
    for (int64_t j = r.begin(); j != r.end(); ++j) {
      for (int64_t k = 0; k < nz; ++k) {
        const float* row = &out.data[static_cast<size_t>(out.index(0, j, k))];
        std::copy(row, row + nx, plane.begin() + k * nx);
      }
      for (int64_t k = 0; k < nz; ++k) {
        for (int t = -rk; t <= rk; ++t) rows[static_cast<size_t>(t + rk)] = plane.data() + std::clamp<int64_t>(k + t, 0, nz - 1) * nx;
        weigh_rows(rows.data(), kernel[2].data(), rk, &out.data[static_cast<size_t>(out.index(0, j, k))], nx);
      }
    }
  });
  return out;
}

Gradient gradient(const Volume<float>& v) {
  Gradient g{Volume<float>::uninitialized(v.grid), Volume<float>::uninitialized(v.grid), Volume<float>::uninitialized(v.grid)};
  const int64_t nx = v.grid.dims[0], ny = v.grid.dims[1], nz = v.grid.dims[2];
  const Mat3 dir = v.grid.direction;
  const bool axis_aligned = dir.isIdentity(1e-12);
  const Vec3 sp = v.grid.spacing;
  tbb::parallel_for(tbb::blocked_range<int64_t>(0, nz), [&](const tbb::blocked_range<int64_t>& r) {
    for (int64_t k = r.begin(); k != r.end(); ++k) {
      // Central differences, one-sided at the border; an axis of one voxel has no slope.
      const int64_t k0 = std::max<int64_t>(k - 1, 0), k1 = std::min(k + 1, nz - 1);
      const float sk = k1 > k0 ? static_cast<float>(1.0 / (static_cast<double>(k1 - k0) * sp[2])) : 0.0f;
      for (int64_t j = 0; j < ny; ++j) {
        const int64_t j0 = std::max<int64_t>(j - 1, 0), j1 = std::min(j + 1, ny - 1);
        const float sj = j1 > j0 ? static_cast<float>(1.0 / (static_cast<double>(j1 - j0) * sp[1])) : 0.0f;
        const float* row = &v.data[static_cast<size_t>(v.index(0, j, k))];
        const float* yl = &v.data[static_cast<size_t>(v.index(0, j0, k))];
        const float* yh = &v.data[static_cast<size_t>(v.index(0, j1, k))];
        const float* zl = &v.data[static_cast<size_t>(v.index(0, j, k0))];
        const float* zh = &v.data[static_cast<size_t>(v.index(0, j, k1))];
        const size_t at = static_cast<size_t>(v.index(0, j, k));
        float* __restrict gx = &g.x.data[at];
        float* __restrict gy = &g.y.data[at];
        float* __restrict gz = &g.z.data[at];
        const float si = static_cast<float>(0.5 / sp[0]);
        for (int64_t i = 1; i + 1 < nx; ++i) gx[i] = (row[i + 1] - row[i - 1]) * si;
        if (nx > 1) {
          gx[0] = (row[1] - row[0]) * (2 * si);
          gx[nx - 1] = (row[nx - 1] - row[nx - 2]) * (2 * si);
        } else {
          gx[0] = 0;
        }
        for (int64_t i = 0; i < nx; ++i) gy[i] = (yh[i] - yl[i]) * sj;
        for (int64_t i = 0; i < nx; ++i) gz[i] = (zh[i] - zl[i]) * sk;
        if (!axis_aligned) {
          for (int64_t i = 0; i < nx; ++i) {
            const Vec3 d = dir * Vec3(gx[i], gy[i], gz[i]);
            gx[i] = static_cast<float>(d[0]);
            gy[i] = static_cast<float>(d[1]);
            gz[i] = static_cast<float>(d[2]);
          }
        }
      }
    }
  });
  return g;
}

Volume<float> gradient_magnitude(const Gradient& g) {
  Volume<float> m = Volume<float>::uninitialized(g.x.grid);
  tbb::parallel_for(tbb::blocked_range<size_t>(0, m.data.size(), 1 << 16), [&](const tbb::blocked_range<size_t>& r) {
    for (size_t n = r.begin(); n != r.end(); ++n) {
      m.data[n] = std::sqrt(g.x.data[n] * g.x.data[n] + g.y.data[n] * g.y.data[n] + g.z.data[n] * g.z.data[n]);
    }
  });
  return m;
}

Volume<float> distance_transform(const Volume<uint8_t>& mask) {
  Volume<float> sq = Volume<float>::uninitialized(mask.grid);
  if (mask.data.empty()) return sq;
  const int64_t nx = mask.grid.dims[0], ny = mask.grid.dims[1], nz = mask.grid.dims[2];
  const double h = mask.grid.spacing[0];
  // Along i: the squared distance to the nearest feature of the same line, by two scans, in
  // whole samples; the squares come from a table (its last entry, for no feature on the line,
  // infinity) and are the same floats as c * c * h * h in double would give.
  std::vector<float> square(static_cast<size_t>(nx) + 2);
  for (int64_t c = 0; c <= nx; ++c) square[static_cast<size_t>(c)] = static_cast<float>(static_cast<double>(c) * static_cast<double>(c) * h * h);
  square[static_cast<size_t>(nx) + 1] = kInf;
  const int64_t none = nx + 1;  // farther than any feature on the line can be
  tbb::parallel_for(tbb::blocked_range<int64_t>(0, ny * nz), [&](const tbb::blocked_range<int64_t>& r) {
    std::vector<int64_t> run(static_cast<size_t>(nx));
    for (int64_t line = r.begin(); line != r.end(); ++line) {
      const uint8_t* m = &mask.data[static_cast<size_t>(line * nx)];
      float* out = &sq.data[static_cast<size_t>(line * nx)];
      int64_t last = -none;  // the nearest feature before i, as a position
      for (int64_t i = 0; i < nx; ++i) {
        last = m[i] ? i : last;
        run[static_cast<size_t>(i)] = std::min(i - last, none);
      }
      last = nx + none;  // after i
      for (int64_t i = nx - 1; i >= 0; --i) {
        last = m[i] ? i : last;
        out[i] = square[static_cast<size_t>(std::min({run[static_cast<size_t>(i)], last - i, none}))];
      }
    }
  });
  edt_axis(sq, 1, false);
  edt_axis(sq, 2, true);  // the last pass also takes the square root
  return sq;
}

Volume<float> signed_distance(const Volume<uint8_t>& mask) {
  Volume<uint8_t> outside = mask;
  for (uint8_t& x : outside.data) x = x ? 0 : 1;
  Volume<float> d = distance_transform(mask);
  const Volume<float> in = distance_transform(outside);
  for (size_t n = 0; n < d.data.size(); ++n) d.data[n] -= in.data[n];
  return d;
}

template <typename T>
Volume<uint8_t> threshold(const Volume<T>& v, double lo, double hi) {
  if (std::isnan(lo) || std::isnan(hi) || lo > hi) {
    throw InputError("threshold [" + std::to_string(lo) + ", " + std::to_string(hi) + "] is not a range");
  }
  Volume<uint8_t> m;
  m.grid = v.grid;
  m.data.resize(v.data.size());
  tbb::parallel_for(tbb::blocked_range<size_t>(0, v.data.size(), 1 << 16), [&](const tbb::blocked_range<size_t>& r) {
    for (size_t n = r.begin(); n != r.end(); ++n) {
      const double x = static_cast<double>(v.data[n]);
      m.data[n] = x >= lo && x <= hi ? 1 : 0;
    }
  });
  return m;
}
template Volume<uint8_t> threshold(const Volume<uint8_t>&, double, double);
template Volume<uint8_t> threshold(const Volume<uint16_t>&, double, double);
template Volume<uint8_t> threshold(const Volume<float>&, double, double);

Volume<uint8_t> threshold(const AnyVolume& v, double lo, double hi) {
  return std::visit([&](const auto& x) { return threshold(x, lo, hi); }, v);
}

}  // namespace anthesis::volume
