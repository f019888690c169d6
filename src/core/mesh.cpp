#include "core/mesh.h"

#include <cmath>
#include <map>
#include <string>

#include "core/error.h"
#include "core/polyline.h"

namespace anthesis::core {

void Bounds::add(const Vec3& p) {
  min = min.cwiseMin(p);
  max = max.cwiseMax(p);
}

void Bounds::add(const Bounds& b) {
  if (b.empty()) return;
  add(b.min);
  add(b.max);
}

int TriangleMesh::add_vertex(const Vec3& p) {
  positions.push_back(p);
  return vertex_count() - 1;
}

std::vector<Vec4> TriangleMesh::tangents() const {
  if (!has_normals() || !has_uvs()) return {};
  std::vector<Vec3> t(positions.size(), Vec3::Zero()), up(positions.size(), Vec3::Zero());
  for (const Triangle& tri : triangles) {
    const Vec3 e1 = positions[tri[1]] - positions[tri[0]], e2 = positions[tri[2]] - positions[tri[0]];
    const Vec2 d1 = uvs[tri[1]] - uvs[tri[0]], d2 = uvs[tri[2]] - uvs[tri[0]];
    const double det = d1.x() * d2.y() - d2.x() * d1.y();
    if (!(std::abs(det) > 1e-20)) continue;
    const Vec3 du = (e1 * d2.y() - e2 * d1.y()) / det, dv = (e2 * d1.x() - e1 * d2.x()) / det;
    for (int k : tri) {
      t[static_cast<size_t>(k)] += du;
      up[static_cast<size_t>(k)] -= dv;  // toward decreasing v
    }
  }
  std::vector<Vec4> out(positions.size());
  for (size_t i = 0; i < positions.size(); ++i) {
    const Vec3 n = normals[i].normalized();
    Vec3 x = t[i] - n * n.dot(t[i]);
    if (!(x.norm() > 1e-12)) x = any_perpendicular(n);
    x.normalize();
    const double w = n.cross(x).dot(up[i]) < 0.0 ? -1.0 : 1.0;
    out[i] = Vec4(x.x(), x.y(), x.z(), w);
  }
  return out;
}

void TriangleMesh::compute_normals() {
  normals.assign(positions.size(), Vec3::Zero());
  for (const Triangle& t : triangles) {
    const Vec3 n = (positions[t[1]] - positions[t[0]]).cross(positions[t[2]] - positions[t[0]]);
    for (int k = 0; k < 3; ++k) normals[t[k]] += n;
  }
  for (Vec3& n : normals) {
    const double len = n.norm();
    n = len > 0.0 ? Vec3(n / len) : Vec3::UnitY();
  }
}

Bounds TriangleMesh::bounds() const {
  Bounds b;
  for (const Vec3& p : positions) b.add(p);
  return b;
}

void TriangleMesh::transform(const Mat4& m) {
  const Mat3 a = m.block<3, 3>(0, 0);
  const Vec3 t = m.block<3, 1>(0, 3);
  for (Vec3& p : positions) p = a * p + t;
  if (!normals.empty()) {
    const Mat3 nm = a.inverse().transpose();
    for (Vec3& n : normals) {
      n = nm * n;
      const double len = n.norm();
      n = len > 0.0 ? Vec3(n / len) : Vec3::UnitY();
    }
  }
  if (a.determinant() < 0.0) {  // a mirror reverses the winding; keep triangles facing out
    for (Triangle& tri : triangles) std::swap(tri[1], tri[2]);
  }
}

namespace {
template <typename T>
void append_attribute(std::vector<T>& mine, const std::vector<T>& theirs, size_t my_count,
                      size_t their_count, const T& fill) {
  if (mine.empty() && theirs.empty()) return;
  if (mine.empty()) mine.assign(my_count, fill);
  if (theirs.empty())
    mine.insert(mine.end(), their_count, fill);
  else
    mine.insert(mine.end(), theirs.begin(), theirs.end());
}
}  // namespace

void TriangleMesh::append(const TriangleMesh& other) {
  const size_t n0 = positions.size();
  const size_t n1 = other.positions.size();
  append_attribute(normals, other.normals, n0, n1, Vec3(Vec3::UnitY()));
  append_attribute(uvs, other.uvs, n0, n1, Vec2(Vec2::Zero()));
  append_attribute(colors, other.colors, n0, n1, Vec4(Vec4::Ones()));
  positions.insert(positions.end(), other.positions.begin(), other.positions.end());
  const int offset = static_cast<int>(n0);
  triangles.reserve(triangles.size() + other.triangles.size());
  for (const Triangle& t : other.triangles)
    triangles.push_back({t[0] + offset, t[1] + offset, t[2] + offset});
}

void TriangleMesh::flip_orientation() {
  for (Triangle& t : triangles) std::swap(t[1], t[2]);
  for (Vec3& n : normals) n = -n;
}

double TriangleMesh::triangle_area(int t) const {
  const Triangle& f = triangles[t];
  return 0.5 * (positions[f[1]] - positions[f[0]]).cross(positions[f[2]] - positions[f[0]]).norm();
}

Vec3 TriangleMesh::triangle_normal(int t) const {
  const Triangle& f = triangles[t];
  const Vec3 n = (positions[f[1]] - positions[f[0]]).cross(positions[f[2]] - positions[f[0]]);
  const double len = n.norm();
  return len > 0.0 ? Vec3(n / len) : Vec3::Zero();
}

double TriangleMesh::area() const {
  double a = 0.0;
  for (int t = 0; t < triangle_count(); ++t) a += triangle_area(t);
  return a;
}

double TriangleMesh::volume() const {
  // Sum of signed tetrahedra against the centroid of the bounds (less cancellation than the
  // origin for meshes far from it).
  const Vec3 c = bounds().center();
  double v = 0.0;
  for (const Triangle& t : triangles)
    v += (positions[t[0]] - c).dot((positions[t[1]] - c).cross(positions[t[2]] - c));
  return v / 6.0;
}

void TriangleMesh::check(const char* what) const {
  const size_t n = positions.size();
  auto size_error = [&](const char* attr, size_t got) {
    throw InputError(std::string(what) + ": " + attr + " has " + std::to_string(got) +
                     " entries for " + std::to_string(n) + " vertices");
  };
  if (!normals.empty() && normals.size() != n) size_error("normals", normals.size());
  if (!uvs.empty() && uvs.size() != n) size_error("uvs", uvs.size());
  if (!colors.empty() && colors.size() != n) size_error("colors", colors.size());
  for (size_t i = 0; i < n; ++i)
    if (!positions[i].allFinite())
      throw InputError(std::string(what) + ": position " + std::to_string(i) + " is not finite");
  for (size_t i = 0; i < normals.size(); ++i)
    if (!normals[i].allFinite())
      throw InputError(std::string(what) + ": normal " + std::to_string(i) + " is not finite");
  for (size_t i = 0; i < uvs.size(); ++i)
    if (!uvs[i].allFinite())
      throw InputError(std::string(what) + ": uv " + std::to_string(i) + " is not finite");
  for (size_t t = 0; t < triangles.size(); ++t)
    for (int k = 0; k < 3; ++k)
      if (triangles[t][k] < 0 || static_cast<size_t>(triangles[t][k]) >= n)
        throw InputError(std::string(what) + ": triangle " + std::to_string(t) + " has vertex index " +
                         std::to_string(triangles[t][k]) + " outside [0, " + std::to_string(n) + ")");
}

int TriangleMesh::weld_exact() {
  std::map<std::array<double, 3>, int> seen;
  std::vector<int> remap(positions.size());
  TriangleMesh out;
  const bool hn = has_normals(), hu = has_uvs(), hc = has_colors();
  for (size_t i = 0; i < positions.size(); ++i) {
    const Vec3& p = positions[i];
    auto [it, inserted] = seen.try_emplace({p.x(), p.y(), p.z()}, out.vertex_count());
    if (inserted) {
      out.positions.push_back(p);
      if (hn) out.normals.push_back(normals[i]);
      if (hu) out.uvs.push_back(uvs[i]);
      if (hc) out.colors.push_back(colors[i]);
    }
    remap[i] = it->second;
  }
  const int removed = vertex_count() - out.vertex_count();
  for (Triangle& t : triangles)
    for (int& v : t) v = remap[v];
  out.triangles = std::move(triangles);
  *this = std::move(out);
  return removed;
}

void TriangleMesh::remove_unused_vertices() {
  // Kept vertices stay in their original order.
  std::vector<int> remap(positions.size(), -1);
  for (const Triangle& t : triangles)
    for (int v : t) remap[v] = 0;
  int next = 0;
  for (int& r : remap)
    if (r == 0) r = next++;
  auto compact = [&](auto& attr) {
    if (attr.empty()) return;
    std::remove_reference_t<decltype(attr)> out(next);
    for (size_t i = 0; i < attr.size(); ++i)
      if (remap[i] >= 0) out[remap[i]] = attr[i];
    attr = std::move(out);
  };
  compact(positions);
  compact(normals);
  compact(uvs);
  compact(colors);
  for (Triangle& t : triangles)
    for (int& v : t) v = remap[v];
}

}  // namespace anthesis::core
