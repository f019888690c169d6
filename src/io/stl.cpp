#include <algorithm>
#include <cmath>
#include <cstring>
#include <sstream>

#include "core/error.h"
#include "core/file_io.h"
#include "io/mesh_io.h"

namespace anthesis::io {

void write_stl(const core::TriangleMesh& mesh, const std::string& path) {
  mesh.check(path.c_str());
  std::vector<uint8_t> out(84 + 50 * mesh.triangles.size(), 0);
  const char header[] = "Anthesis binary STL";
  std::memcpy(out.data(), header, sizeof header - 1);
  const uint32_t n = static_cast<uint32_t>(mesh.triangles.size());
  std::memcpy(out.data() + 80, &n, 4);
  uint8_t* p = out.data() + 84;
  for (int t = 0; t < mesh.triangle_count(); ++t) {
    float f[12];
    for (int v = 0; v < 3; ++v)
      for (int k = 0; k < 3; ++k) f[3 + 3 * v + k] = static_cast<float>(mesh.positions[mesh.triangles[t][v]][k]);
    // The normal of the facet as stored: from the float corners, computed in double (a needle's
    // float cross product loses the bits that give its direction; readers such as admesh check
    // the stored normal against the double one).
    const Eigen::Vector3d a(f[3], f[4], f[5]), b(f[6], f[7], f[8]), c(f[9], f[10], f[11]);
    Eigen::Vector3d nr = (b - a).cross(c - a);
    if (nr.norm() > 0.0) nr /= nr.norm();
    for (int k = 0; k < 3; ++k) f[k] = static_cast<float>(nr[k]);
    std::memcpy(p, f, 48);
    p += 50;
  }
  core::write_file_atomic(path, out);
}

core::TriangleMesh stl_from_bytes(const std::vector<uint8_t>& b, const std::string& what) {
  core::TriangleMesh m;
  const bool binary_size_matches = [&] {
    if (b.size() < 84) return false;
    uint32_t n;
    std::memcpy(&n, b.data() + 80, 4);
    return b.size() == 84 + 50ull * n;
  }();
  const bool looks_ascii = b.size() >= 5 && std::memcmp(b.data(), "solid", 5) == 0 && !binary_size_matches;
  if (!looks_ascii) {
    if (b.size() < 84) throw FormatError(what + ": too short for a binary STL (" + std::to_string(b.size()) + " bytes)");
    uint32_t n;
    std::memcpy(&n, b.data() + 80, 4);
    if (b.size() < 84 + 50ull * n)
      throw FormatError(what + ": binary STL claims " + std::to_string(n) + " triangles but holds " +
                        std::to_string((b.size() - 84) / 50));
    for (uint32_t t = 0; t < n; ++t) {
      float f[12];
      std::memcpy(f, b.data() + 84 + 50ull * t, 48);
      core::Triangle tri;
      for (int v = 0; v < 3; ++v) {
        tri[v] = m.add_vertex(core::Vec3(f[3 + 3 * v], f[4 + 3 * v], f[5 + 3 * v]));
      }
      m.triangles.push_back(tri);
    }
  } else {
    std::istringstream in(std::string(b.begin(), b.end()));
    std::string word;
    int in_facet = 0;
    core::Triangle tri{};
    while (in >> word) {
      if (word == "facet") {
        in_facet = 0;
      } else if (word == "vertex") {
        double x, y, z;
        if (!(in >> x >> y >> z)) throw FormatError(what + ": ascii STL has a malformed vertex line");
        if (in_facet >= 3) throw FormatError(what + ": ascii STL facet has more than 3 vertices");
        tri[in_facet++] = m.add_vertex(core::Vec3(x, y, z));
      } else if (word == "endfacet") {
        if (in_facet != 3) throw FormatError(what + ": ascii STL facet has " + std::to_string(in_facet) + " vertices");
        m.triangles.push_back(tri);
        in_facet = 0;
      }
    }
    if (m.triangles.empty()) throw FormatError(what + ": ascii STL holds no facets");
  }
  for (const auto& p : m.positions)
    if (!p.allFinite()) throw FormatError(what + ": STL holds a non-finite coordinate");
  m.weld_exact();
  m.compute_normals();
  return m;
}

core::TriangleMesh read_stl(const std::string& path) { return stl_from_bytes(core::read_file(path), path); }

}  // namespace anthesis::io
