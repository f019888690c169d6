#include "volume/filters.h"

#include <algorithm>
#include <cmath>
#include <limits>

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

// One pass of a 1D convolution along axis `axis`, border repeated. The inner loops run over i,
// which is contiguous, for every axis: rows of the input are weighted and added.
void convolve_axis(const Volume<float>& in, Volume<float>& out, int axis, const std::vector<float>& w) {
  const int64_t nx = in.grid.dims[0], ny = in.grid.dims[1], nz = in.grid.dims[2];
  const int radius = static_cast<int>(w.size() / 2);
  tbb::parallel_for(tbb::blocked_range<int64_t>(0, nz), [&](const tbb::blocked_range<int64_t>& r) {
    std::vector<float> line(static_cast<size_t>(nx + 2 * radius));
    for (int64_t k = r.begin(); k != r.end(); ++k) {
      for (int64_t j = 0; j < ny; ++j) {
        float* dst = &out.data[static_cast<size_t>(in.index(0, j, k))];
        if (axis == 0) {
          const float* src = &in.data[static_cast<size_t>(in.index(0, j, k))];
          for (int t = 0; t < radius; ++t) {
            line[static_cast<size_t>(t)] = src[0];
            line[static_cast<size_t>(nx + radius + t)] = src[nx - 1];
          }
          std::copy(src, src + nx, line.begin() + radius);
          for (int64_t i = 0; i < nx; ++i) {
            float acc = 0;
            for (size_t t = 0; t < w.size(); ++t) acc += w[t] * line[static_cast<size_t>(i) + t];
            dst[i] = acc;
          }
        } else {
          std::fill(dst, dst + nx, 0.0f);
          const int64_t n = axis == 1 ? ny : nz;
          for (int t = -radius; t <= radius; ++t) {
            const int64_t c = std::clamp<int64_t>((axis == 1 ? j : k) + t, 0, n - 1);
            const float* src = &in.data[static_cast<size_t>(axis == 1 ? in.index(0, c, k) : in.index(0, j, c))];
            const float wt = w[static_cast<size_t>(t + radius)];
            for (int64_t i = 0; i < nx; ++i) dst[i] += wt * src[i];
          }
        }
      }
    }
  });
}

// Felzenszwalb-Huttenlocher lower envelope of parabolas along one line of squared distances
// f (infinity where no feature is known yet), sample pitch h. Writes the squared distances to d.
void edt_line(const double* f, double* d, int64_t n, double h, std::vector<int64_t>& v, std::vector<double>& z) {
  v.resize(static_cast<size_t>(n));
  z.resize(static_cast<size_t>(n) + 1);
  int64_t count = -1;
  for (int64_t q = 0; q < n; ++q) {
    if (!std::isfinite(f[q])) continue;
    const double xq = static_cast<double>(q) * h;
    while (count >= 0) {
      const int64_t p = v[static_cast<size_t>(count)];
      const double xp = static_cast<double>(p) * h;
      const double s = ((f[q] + xq * xq) - (f[p] + xp * xp)) / (2 * (xq - xp));
      if (s > z[static_cast<size_t>(count)]) {
        ++count;
        v[static_cast<size_t>(count)] = q;
        z[static_cast<size_t>(count)] = s;
        z[static_cast<size_t>(count) + 1] = std::numeric_limits<double>::infinity();
        break;
      }
      --count;
    }
    if (count < 0) {
      count = 0;
      v[0] = q;
      z[0] = -std::numeric_limits<double>::infinity();
      z[1] = std::numeric_limits<double>::infinity();
    }
  }
  if (count < 0) {
    for (int64_t q = 0; q < n; ++q) d[q] = std::numeric_limits<double>::infinity();
    return;
  }
  int64_t c = 0;
  for (int64_t q = 0; q < n; ++q) {
    const double xq = static_cast<double>(q) * h;
    while (z[static_cast<size_t>(c) + 1] < xq) ++c;
    const int64_t p = v[static_cast<size_t>(c)];
    const double dx = xq - static_cast<double>(p) * h;
    d[q] = dx * dx + f[p];
  }
}

// The squared-distance pass along axis 1 or 2: lines are gathered a block of i at a time so
// each cache line of the strided reads is used for several lines.
void edt_axis(Volume<float>& sq, int axis) {
  const int64_t nx = sq.grid.dims[0], ny = sq.grid.dims[1], nz = sq.grid.dims[2];
  const int64_t n = axis == 1 ? ny : nz;
  const int64_t outer = axis == 1 ? nz : ny;
  const double h = sq.grid.spacing[axis];
  constexpr int64_t kBlock = 16;
  tbb::parallel_for(tbb::blocked_range<int64_t>(0, outer), [&](const tbb::blocked_range<int64_t>& r) {
    std::vector<double> f(static_cast<size_t>(n * kBlock)), d(static_cast<size_t>(n));
    std::vector<int64_t> v;
    std::vector<double> z;
    for (int64_t o = r.begin(); o != r.end(); ++o) {
      for (int64_t i0 = 0; i0 < nx; i0 += kBlock) {
        const int64_t b = std::min(kBlock, nx - i0);
        for (int64_t c = 0; c < n; ++c) {
          const int64_t base = axis == 1 ? sq.index(i0, c, o) : sq.index(i0, o, c);
          for (int64_t t = 0; t < b; ++t) f[static_cast<size_t>(t * n + c)] = sq.data[static_cast<size_t>(base + t)];
        }
        for (int64_t t = 0; t < b; ++t) {
          edt_line(&f[static_cast<size_t>(t * n)], d.data(), n, h, v, z);
          for (int64_t c = 0; c < n; ++c) {
            const int64_t at = axis == 1 ? sq.index(i0 + t, c, o) : sq.index(i0 + t, o, c);
            sq.data[static_cast<size_t>(at)] = static_cast<float>(d[static_cast<size_t>(c)]);
          }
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
  Volume<float> a = v;
  if (v.data.empty()) return a;
  Volume<float> b(v.grid);
  for (int axis = 0; axis < 3; ++axis) {
    const double s = opt.sigma / v.grid.spacing[axis];
    if (v.grid.dims[axis] < 2 || std::ceil(opt.truncate * s) < 1) continue;
    convolve_axis(a, b, axis, gaussian_kernel(s, opt.truncate));
    std::swap(a.data, b.data);
  }
  return a;
}

Gradient gradient(const Volume<float>& v) {
  Gradient g{Volume<float>(v.grid), Volume<float>(v.grid), Volume<float>(v.grid)};
  const int64_t nx = v.grid.dims[0], ny = v.grid.dims[1], nz = v.grid.dims[2];
  const Mat3& dir = v.grid.direction;
  const bool axis_aligned = dir.isIdentity(1e-12);
  const Vec3 sp = v.grid.spacing;
  tbb::parallel_for(tbb::blocked_range<int64_t>(0, nz), [&](const tbb::blocked_range<int64_t>& r) {
    for (int64_t k = r.begin(); k != r.end(); ++k) {
      for (int64_t j = 0; j < ny; ++j) {
        for (int64_t i = 0; i < nx; ++i) {
          // Central differences, one-sided at the border; an axis of one voxel has no slope.
          auto diff = [&](int64_t lo_i, int64_t lo_j, int64_t lo_k, int64_t hi_i, int64_t hi_j, int64_t hi_k,
                          double h) {
            return h > 0 ? (v.at(hi_i, hi_j, hi_k) - v.at(lo_i, lo_j, lo_k)) / h : 0.0;
          };
          const int64_t i0 = std::max<int64_t>(i - 1, 0), i1 = std::min(i + 1, nx - 1);
          const int64_t j0 = std::max<int64_t>(j - 1, 0), j1 = std::min(j + 1, ny - 1);
          const int64_t k0 = std::max<int64_t>(k - 1, 0), k1 = std::min(k + 1, nz - 1);
          Vec3 d(diff(i0, j, k, i1, j, k, static_cast<double>(i1 - i0) * sp[0]),
                 diff(i, j0, k, i, j1, k, static_cast<double>(j1 - j0) * sp[1]),
                 diff(i, j, k0, i, j, k1, static_cast<double>(k1 - k0) * sp[2]));
          if (!axis_aligned) d = dir * d;
          const size_t n = static_cast<size_t>(v.index(i, j, k));
          g.x.data[n] = static_cast<float>(d[0]);
          g.y.data[n] = static_cast<float>(d[1]);
          g.z.data[n] = static_cast<float>(d[2]);
        }
      }
    }
  });
  return g;
}

Volume<float> gradient_magnitude(const Gradient& g) {
  Volume<float> m(g.x.grid);
  tbb::parallel_for(tbb::blocked_range<size_t>(0, m.data.size(), 1 << 16), [&](const tbb::blocked_range<size_t>& r) {
    for (size_t n = r.begin(); n != r.end(); ++n) {
      m.data[n] = std::sqrt(g.x.data[n] * g.x.data[n] + g.y.data[n] * g.y.data[n] + g.z.data[n] * g.z.data[n]);
    }
  });
  return m;
}

Volume<float> distance_transform(const Volume<uint8_t>& mask) {
  Volume<float> sq(mask.grid);
  if (mask.data.empty()) return sq;
  const int64_t nx = mask.grid.dims[0], ny = mask.grid.dims[1], nz = mask.grid.dims[2];
  const double h = mask.grid.spacing[0];
  // Along i: the squared distance to the nearest feature of the same line, by two scans.
  tbb::parallel_for(tbb::blocked_range<int64_t>(0, ny * nz), [&](const tbb::blocked_range<int64_t>& r) {
    std::vector<double> run(static_cast<size_t>(nx));
    for (int64_t line = r.begin(); line != r.end(); ++line) {
      const int64_t base = line * nx;
      double last = -std::numeric_limits<double>::infinity();
      for (int64_t i = 0; i < nx; ++i) {
        if (mask.data[static_cast<size_t>(base + i)]) last = static_cast<double>(i);
        run[static_cast<size_t>(i)] = static_cast<double>(i) - last;
      }
      last = std::numeric_limits<double>::infinity();
      for (int64_t i = nx - 1; i >= 0; --i) {
        if (mask.data[static_cast<size_t>(base + i)]) last = static_cast<double>(i);
        const double cells = std::min(run[static_cast<size_t>(i)], last - static_cast<double>(i));
        sq.data[static_cast<size_t>(base + i)] =
            std::isfinite(cells) ? static_cast<float>(cells * cells * h * h) : kInf;
      }
    }
  });
  edt_axis(sq, 1);
  edt_axis(sq, 2);
  tbb::parallel_for(tbb::blocked_range<size_t>(0, sq.data.size(), 1 << 16), [&](const tbb::blocked_range<size_t>& r) {
    for (size_t n = r.begin(); n != r.end(); ++n) sq.data[n] = std::sqrt(sq.data[n]);
  });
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
