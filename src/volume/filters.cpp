#include "volume/filters.h"

#include <algorithm>
#include <array>
#include <cstdint>
#include <cmath>
#include <limits>
#include <memory>

#include <tbb/blocked_range.h>
#include <tbb/enumerable_thread_specific.h>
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

// The vector extension of GCC and Clang: 8 floats, read and written where floats lie, at any
// float's alignment, through a packed wrapper (Clang ignores a vector typedef's lowered
// alignment, so a cast vector pointer would promise 32 bytes; and a function returning a vector
// would change the ABI of code built without AVX, hence macros).
using Lanes8 = float __attribute__((vector_size(32)));
struct __attribute__((packed, may_alias)) Unaligned8 {
  Lanes8 v;
};
#define ANTHESIS_LOAD8(p) (Lanes8(reinterpret_cast<const Unaligned8*>(p)->v))  // a copy: a reference would be misaligned
#define ANTHESIS_STORE8(p, x) (reinterpret_cast<Unaligned8*>(p)->v = (x))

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
    Lanes8 a0 = wm * ANTHESIS_LOAD8(mid + i), a1 = wm * ANTHESIS_LOAD8(mid + i + 8);
    for (int t = 0; t < radius; ++t) {
      const float* lo = rows[t] + i;
      const float* hi = rows[2 * radius - t] + i;
      const float wt = w[t];
      a0 += wt * (ANTHESIS_LOAD8(lo) + ANTHESIS_LOAD8(hi));
      a1 += wt * (ANTHESIS_LOAD8(lo + 8) + ANTHESIS_LOAD8(hi + 8));
    }
    ANTHESIS_STORE8(dst + i, a0);
    ANTHESIS_STORE8(dst + i + 8, a1);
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

constexpr int64_t kBlock = 32;  // samples solved together: four vectors of eight lanes

using Mask8 = int __attribute__((vector_size(32)));
using Mask64 = long long __attribute__((vector_size(32)));
inline bool any_lane(const Mask8& m) {
  const Mask64 q = __builtin_bit_cast(Mask64, m);  // four ORs instead of eight lane extractions
  return ((q[0] | q[1]) | (q[2] | q[3])) != 0;
}
inline void take_min(Lanes8& best, const Lanes8& a) { best = a < best ? a : best; }
// The nearer of two samples the same step away: min(a, b) + s rounds as min(a + s, b + s)
// does, with one add fewer.
inline void take_nearer(Lanes8& best, const Lanes8& a, const Lanes8& b, float step) {
  const Lanes8 m = a < b ? a : b;
  take_min(best, m + step);
}

// Widening windows, the distance passes' solver. For every sample c of a line of squared
// distances f (infinity where no feature is known yet) the best of f(c') + ((c' - c) h)^2 over
// ever farther samples, until the next sample's (k h)^2 alone reaches the best (none farther can
// do better): the exact answer, found without the lower envelope's unpredictable branches, in
// about as many steps as the distance in samples. 32 samples go together, in four vectors
// whose minima are independent chains (16 samples in one vector pair took 15% longer):
//  - lines side by side (edt_lines_window): the 32 lanes are 32 neighbouring lines, sample c
//    of lane t at f[c * stride + t] (d[c * d_stride + t]), so a slice's columns are solved
//    side by side, in rows of `stride` floats;
//  - one line (edt_row_window): the 32 lanes are 32 neighbouring samples of one line, which
//    lies in a buffer with infinity for n samples on either side, so no step checks the ends;
//    it writes the square roots, the distances themselves.
// Either returns false, with d unfinished, once `budget` steps of a block are spent (voxels far
// from every feature): those lines then go to the lower envelope. kk[k] is (k h)^2. Built for
// AVX2 and for the baseline (target_clones); filters.cpp is compiled without contraction, so
// both give the same bits.
__attribute__((target_clones("arch=x86-64-v3", "default")))
bool edt_lines_window(const float* __restrict f, int64_t stride, float* __restrict d, int64_t d_stride, int64_t n,
                      const float* __restrict kk, int64_t budget) {
  static_assert(kBlock == 32, "four vectors of eight lanes");
  for (int64_t c = 0; c < n; ++c) {
    const float* at = f + c * stride;
    Lanes8 b0 = ANTHESIS_LOAD8(at), b1 = ANTHESIS_LOAD8(at + 8), b2 = ANTHESIS_LOAD8(at + 16), b3 = ANTHESIS_LOAD8(at + 24);
    const int64_t both = std::min(c, n - 1 - c), reach = std::max(c, n - 1 - c);
    int64_t k = 1;
    bool closed = false;
    // While samples lie on both sides, the nearer of the two.
    for (; k <= both; ++k) {
      const float step = kk[k];
      if ((k & 3) == 1) {  // every fourth step: a few steps too many do no harm, and cost about as much as the tests
        if (!any_lane((b0 > step) | (b1 > step) | (b2 > step) | (b3 > step))) {  // no lane a farther sample could improve
          closed = true;
          break;
        }
        budget -= 4;
        if (budget < 0) return false;
      }
      const float* lo = at - k * stride;
      const float* hi = at + k * stride;
      take_nearer(b0, ANTHESIS_LOAD8(lo), ANTHESIS_LOAD8(hi), step);
      take_nearer(b1, ANTHESIS_LOAD8(lo + 8), ANTHESIS_LOAD8(hi + 8), step);
      take_nearer(b2, ANTHESIS_LOAD8(lo + 16), ANTHESIS_LOAD8(hi + 16), step);
      take_nearer(b3, ANTHESIS_LOAD8(lo + 24), ANTHESIS_LOAD8(hi + 24), step);
    }
    for (const int64_t side = c - both > 0 ? -stride : stride; !closed && k <= reach; ++k) {  // then on one side only
      const float step = kk[k];
      if ((k & 3) == 1) {
        if (!any_lane((b0 > step) | (b1 > step) | (b2 > step) | (b3 > step))) break;
        budget -= 4;
        if (budget < 0) return false;
      }
      const float* p = at + k * side;
      take_min(b0, ANTHESIS_LOAD8(p) + step);
      take_min(b1, ANTHESIS_LOAD8(p + 8) + step);
      take_min(b2, ANTHESIS_LOAD8(p + 16) + step);
      take_min(b3, ANTHESIS_LOAD8(p + 24) + step);
    }
    float* out = d + c * d_stride;
    ANTHESIS_STORE8(out, b0);
    ANTHESIS_STORE8(out + 8, b1);
    ANTHESIS_STORE8(out + 16, b2);
    ANTHESIS_STORE8(out + 24, b3);
  }
  return true;
}

// One line of n >= kBlock samples at f[0, n), padded with infinity over f[-n, 0) and [n, 2n).
// The last 32 samples are solved as one block ending at the line's end, overlapping the one
// before it (their answers are the same).
__attribute__((target_clones("arch=x86-64-v3", "default")))
bool edt_row_window(const float* __restrict f, float* __restrict d, int64_t n, const float* __restrict kk, int64_t budget) {
  for (int64_t c0 = 0; c0 < n; c0 += kBlock) {
    const int64_t c = std::min(c0, n - kBlock);
    Lanes8 b0 = ANTHESIS_LOAD8(f + c), b1 = ANTHESIS_LOAD8(f + c + 8), b2 = ANTHESIS_LOAD8(f + c + 16), b3 = ANTHESIS_LOAD8(f + c + 24);
    const int64_t reach = std::max(c + kBlock - 1, n - 1 - c);
    for (int64_t k = 1; k <= reach; ++k) {
      const float step = kk[k];
      if ((k & 3) == 1) {
        if (!any_lane((b0 > step) | (b1 > step) | (b2 > step) | (b3 > step))) break;
        budget -= 4;
        if (budget < 0) return false;
      }
      take_nearer(b0, ANTHESIS_LOAD8(f + c - k), ANTHESIS_LOAD8(f + c + k), step);
      take_nearer(b1, ANTHESIS_LOAD8(f + c - k + 8), ANTHESIS_LOAD8(f + c + k + 8), step);
      take_nearer(b2, ANTHESIS_LOAD8(f + c - k + 16), ANTHESIS_LOAD8(f + c + k + 16), step);
      take_nearer(b3, ANTHESIS_LOAD8(f + c - k + 24), ANTHESIS_LOAD8(f + c + k + 24), step);
    }
    for (int t = 0; t < 8; ++t) d[c + t] = std::sqrt(b0[t]);
    for (int t = 0; t < 8; ++t) d[c + 8 + t] = std::sqrt(b1[t]);
    for (int t = 0; t < 8; ++t) d[c + 16 + t] = std::sqrt(b2[t]);
    for (int t = 0; t < 8; ++t) d[c + 24 + t] = std::sqrt(b3[t]);
  }
  return true;
}

// What one axis's pass needs: the samples, the pitch and the tables.
struct Axis {
  int64_t n = 0;
  double h = 0.0;
  std::vector<float> kk;    // (k h)^2
  std::vector<double> inv;  // 1 / (2 h dq), for the envelope
  Axis(int64_t samples, double pitch) : n(samples), h(pitch) {
    kk.resize(static_cast<size_t>(n) + 1);
    for (int64_t k = 0; k <= n; ++k) {
      const double x = static_cast<double>(k) * h;
      kk[static_cast<size_t>(k)] = static_cast<float>(x * x);
    }
    inv.assign(static_cast<size_t>(n) + 1, 0.0);
    for (int64_t dq = 1; dq <= n; ++dq) inv[static_cast<size_t>(dq)] = 1.0 / (2.0 * h * static_cast<double>(dq));
  }
  // The window steps a block may take, on average per position along its lines, before its
  // lines go to the envelope (in the i pass, a row's blocks share the row's budget, and the
  // whole row goes). A step serves the block's 32 samples in about a nanosecond; the envelope
  // costs about 8 ns a sample (PERFORMANCE.md), so the windows stay cheaper well beyond this.
  static constexpr int64_t kStepsPerSample = 96;
};

// The envelope on one line read and written with strides (floats).
void envelope_line(const Axis& a, const float* src, int64_t stride, float* dst, int64_t d_stride, std::vector<double>& f,
                   std::vector<double>& d, EnvelopeScratch& e) {
  f.resize(static_cast<size_t>(a.n));
  d.resize(static_cast<size_t>(a.n));
  for (int64_t c = 0; c < a.n; ++c) f[static_cast<size_t>(c)] = src[c * stride];
  edt_line(f.data(), d.data(), a.n, a.h, a.inv, e);
  for (int64_t c = 0; c < a.n; ++c) dst[c * d_stride] = static_cast<float>(d[static_cast<size_t>(c)]);
}

// One plane of the k pass's sweeps over n columns: near holds each column's samples since the
// last feature met (none: no feature yet). The forward sweep writes the counts; the backward
// one the nearer of the two counts, squared in double as c * c * h * h (infinity for a column
// without features), into dst. Built for AVX2 and the baseline.
__attribute__((target_clones("arch=x86-64-v3", "default")))
void sweep_forward(const uint8_t* __restrict m, uint32_t* __restrict counts, uint32_t* __restrict near, int64_t n, uint32_t none) {
  for (int64_t c = 0; c < n; ++c) {
    const uint32_t up = std::min(near[c] + 1, none);
    const uint32_t next = m[c] ? 0 : up;
    near[c] = next;
    counts[c] = next;
  }
}

__attribute__((target_clones("arch=x86-64-v3", "default")))
void sweep_backward(const uint8_t* __restrict m, uint32_t* __restrict counts, uint32_t* __restrict near, float* __restrict dst,
                    int64_t n, uint32_t none, double h) {
  // Loops of one element width each, so that all become vector code.
  for (int64_t c = 0; c < n; ++c) {
    const uint32_t up = std::min(near[c] + 1, none);
    const uint32_t next = m[c] ? 0 : up;
    near[c] = next;
    counts[c] = std::min(counts[c], next);
  }
  // A finite count is below nz <= 2^31, so the signed conversion (a vector instruction, where
  // the unsigned one is not before AVX-512) is exact; `none` becomes infinity after.
  for (int64_t c = 0; c < n; ++c) {
    const double x = static_cast<double>(static_cast<int32_t>(counts[c]));
    dst[c] = static_cast<float>(x * x * h * h);
  }
  // A loop of its own: with the float arithmetic in one arm of a select the loop stays scalar.
  for (int64_t c = 0; c < n; ++c) dst[c] = counts[c] < none ? dst[c] : kInf;
}

// The exact distance transform, in two passes over the volume's memory, each streaming:
//  1. along k, the strided axis: the squared distance to the nearest feature of the same
//     column, by a forward and a backward sweep over the planes, up to 4096 columns a task
//     (their counts, at most 4 MB, stay in cache between the sweeps, so the output is written
//     once);
//  2. slice by slice (constant k; the slice's copy and its result after the j pass stay in
//     cache, 1.2 MB a thread on the benchmark's volume): the j pass on the
//     slice's columns 32 at a time where they lie, then the i pass along each row, 32 samples
//     at a time, and the square root written back into the slice.
// No pass reads strided cache lines from memory: the earlier order (i scans, then j and k
// passes on the whole volume) spent as long moving the k pass's lines as solving them.
void distance_transform_into(const Volume<uint8_t>& mask, Volume<float>& out) {
  const int64_t nx = mask.grid.dims[0], ny = mask.grid.dims[1], nz = mask.grid.dims[2];
  const int64_t plane = nx * ny;
  const auto none = static_cast<uint32_t>(nz + 1);  // farther than any feature of the column can be
  const double hk = mask.grid.spacing[2];
  // Up to 4096 columns a task, their counts at most 4 MB (kept in each thread's buffers, since
  // fresh ones would cost the kernel's clearing of their pages task after task).
  const int64_t columns = std::clamp<int64_t>((int64_t{1} << 20) / nz / 16 * 16, 16, 4096);
  // Both are written before they are read, so they are not first filled with zeros.
  struct SweepScratch {
    std::unique_ptr<uint32_t[]> near, counts;
  };
  tbb::enumerable_thread_specific<SweepScratch> sweeps([&] {
    return SweepScratch{std::make_unique_for_overwrite<uint32_t[]>(static_cast<size_t>(columns)),
                        std::make_unique_for_overwrite<uint32_t[]>(static_cast<size_t>(std::min(columns, plane) * nz))};
  });
  tbb::parallel_for(tbb::blocked_range<int64_t>(0, (plane + columns - 1) / columns), [&](const tbb::blocked_range<int64_t>& r) {
    uint32_t* near = sweeps.local().near.get();
    uint32_t* counts = sweeps.local().counts.get();
    for (int64_t chunk = r.begin(); chunk != r.end(); ++chunk) {
      const int64_t c0 = chunk * columns, cn = std::min(columns, plane - c0);
      // Forward: samples since the last feature below (none before the first).
      std::fill_n(near, cn, none);
      for (int64_t k = 0; k < nz; ++k) sweep_forward(&mask.data[static_cast<size_t>(k * plane + c0)], counts + k * cn, near, cn, none);
      // Backward: the nearer of that and the samples to the next feature above, squared.
      std::fill_n(near, cn, none);
      for (int64_t k = nz - 1; k >= 0; --k)
        sweep_backward(&mask.data[static_cast<size_t>(k * plane + c0)], counts + k * cn, near,
                       &out.data[static_cast<size_t>(k * plane + c0)], cn, none, hk);
    }
  });
  const Axis along_j(ny, mask.grid.spacing[1]), along_i(nx, mask.grid.spacing[0]);
  // A column of a slice (constant i and k) holds no finite value exactly when the plane of
  // constant i holds no feature, whatever k (the k pass made every column with a feature
  // finite): found once, from the first slice. Its lane would keep the windows open to the
  // end and send its whole block to the envelope; it is solved as 0, and set to infinity after.
  // With no feature anywhere every distance is infinite.
  std::vector<char> empty_plane(static_cast<size_t>(nx), 1);
  for (int64_t j = 0; j < ny; ++j)
    for (int64_t i = 0; i < nx; ++i) empty_plane[static_cast<size_t>(i)] &= !(out.data[static_cast<size_t>(j * nx + i)] < kInf);
  if (std::all_of(empty_plane.begin(), empty_plane.end(), [](char e) { return e != 0; })) {
    std::fill(out.data.begin(), out.data.end(), kInf);
    return;
  }
  std::vector<int64_t> empty_columns;
  for (int64_t i = 0; i < nx; ++i)
    if (empty_plane[static_cast<size_t>(i)]) empty_columns.push_back(i);
  // The slice's rows padded to whole blocks (the padding lanes hold 0, settled at once) and to
  // whole cache lines: solving the columns in place, in rows as long as the volume's (371
  // floats on the benchmark's), took 20% longer than this copy does.
  const int64_t pitch = (nx + kBlock - 1) / kBlock * kBlock;
  // The i pass solves a row's blocks in one call: its budget is the row's.
  const int64_t budget_j = Axis::kStepsPerSample * ny, budget_i = Axis::kStepsPerSample * ((nx + kBlock - 1) / kBlock);
  // Each thread's buffers, kept across its tasks: fresh ones would cost the kernel's clearing
  // of their pages slice after slice.
  struct SliceScratch {
    std::vector<float> in, mid;       // the slice before and after the j pass, rows `pitch` long
    std::vector<float> line, solved;  // one row, with infinity for nx samples either side
    std::vector<double> f, d;
    EnvelopeScratch envelope;
  };
  tbb::enumerable_thread_specific<SliceScratch> scratch([&] {
    SliceScratch w;
    w.in.assign(static_cast<size_t>(pitch * ny), 0.0f);
    w.mid.resize(static_cast<size_t>(pitch * ny));
    w.line.assign(static_cast<size_t>(3 * nx), kInf);
    w.solved.resize(static_cast<size_t>(nx));
    return w;
  });
  tbb::parallel_for(tbb::blocked_range<int64_t>(0, nz), [&](const tbb::blocked_range<int64_t>& r) {
    SliceScratch& w = scratch.local();
    float* in = w.in.data();
    float* mid = w.mid.data();
    for (int64_t k = r.begin(); k != r.end(); ++k) {
      float* slice = &out.data[static_cast<size_t>(k * plane)];
      for (int64_t j = 0; j < ny; ++j) std::copy_n(slice + j * nx, nx, in + j * pitch);
      for (int64_t i : empty_columns)
        for (int64_t j = 0; j < ny; ++j) in[j * pitch + i] = 0.0f;
      for (int64_t i0 = 0; i0 < pitch; i0 += kBlock) {  // along j: 32 columns a block
        if (edt_lines_window(in + i0, pitch, mid + i0, pitch, ny, along_j.kk.data(), budget_j)) continue;
        for (int64_t t = 0; t < std::min(kBlock, nx - i0); ++t)
          envelope_line(along_j, in + i0 + t, pitch, mid + i0 + t, pitch, w.f, w.d, w.envelope);
      }
      for (int64_t i : empty_columns)
        for (int64_t j = 0; j < ny; ++j) mid[j * pitch + i] = kInf;
      // Every row now holds a finite value (a feature somewhere in the volume reaches every
      // column of planes that have one), so the windows along i close.
      for (int64_t j = 0; j < ny; ++j) {  // along i: one row at a time, 32 samples a block
        const float* row = mid + j * pitch;
        float* dst = slice + j * nx;
        std::copy_n(row, nx, &w.line[static_cast<size_t>(nx)]);
        if (nx >= kBlock && edt_row_window(&w.line[static_cast<size_t>(nx)], dst, nx, along_i.kk.data(), budget_i)) continue;
        envelope_line(along_i, row, 1, w.solved.data(), 1, w.f, w.d, w.envelope);
        for (int64_t i = 0; i < nx; ++i) dst[i] = std::sqrt(w.solved[static_cast<size_t>(i)]);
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
  distance_transform_into(mask, sq);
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
