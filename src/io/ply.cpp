#include <algorithm>
#include <cmath>
#include <cstring>
#include <sstream>

#include "core/error.h"
#include "core/file_io.h"
#include "io/mesh_io.h"

namespace anthesis::io {

void write_ply(const core::TriangleMesh& mesh, const std::string& path) {
  mesh.check(path.c_str());
  const bool hn = mesh.has_normals(), hu = mesh.has_uvs(), hc = mesh.has_colors();
  std::ostringstream h;
  h << "ply\nformat binary_little_endian 1.0\ncomment Anthesis\nelement vertex " << mesh.vertex_count()
    << "\nproperty float x\nproperty float y\nproperty float z\n";
  if (hn) h << "property float nx\nproperty float ny\nproperty float nz\n";
  if (hu) h << "property float s\nproperty float t\n";
  if (hc) h << "property uchar red\nproperty uchar green\nproperty uchar blue\nproperty uchar alpha\n";
  h << "element face " << mesh.triangle_count() << "\nproperty list uchar int vertex_indices\nend_header\n";
  const std::string header = h.str();
  std::vector<uint8_t> out(header.begin(), header.end());
  auto put = [&](const void* p, size_t n) {
    const auto* b = static_cast<const uint8_t*>(p);
    out.insert(out.end(), b, b + n);
  };
  auto putf = [&](double d) {
    const float f = static_cast<float>(d);
    put(&f, 4);
  };
  for (int i = 0; i < mesh.vertex_count(); ++i) {
    for (int k = 0; k < 3; ++k) putf(mesh.positions[i][k]);
    if (hn)
      for (int k = 0; k < 3; ++k) putf(mesh.normals[i][k]);
    if (hu)
      for (int k = 0; k < 2; ++k) putf(mesh.uvs[i][k]);
    if (hc)
      for (int k = 0; k < 4; ++k) {
        const uint8_t c = static_cast<uint8_t>(std::lround(std::clamp(mesh.colors[i][k], 0.0, 1.0) * 255.0));
        put(&c, 1);
      }
  }
  for (const auto& t : mesh.triangles) {
    const uint8_t three = 3;
    put(&three, 1);
    for (int v : t) {
      const int32_t x = v;
      put(&x, 4);
    }
  }
  core::write_file_atomic(path, out);
}

namespace {

enum class PlyFormat { Ascii, BinaryLE, BinaryBE };

struct PlyProperty {
  std::string name;
  std::string type;        ///< scalar type, or the item type of a list
  std::string count_type;  ///< non-empty for lists
};

struct PlyElement {
  std::string name;
  size_t count = 0;
  std::vector<PlyProperty> props;
};

int type_size(const std::string& t) {
  if (t == "char" || t == "uchar" || t == "int8" || t == "uint8") return 1;
  if (t == "short" || t == "ushort" || t == "int16" || t == "uint16") return 2;
  if (t == "int" || t == "uint" || t == "float" || t == "int32" || t == "uint32" || t == "float32") return 4;
  if (t == "double" || t == "float64") return 8;
  return 0;
}

class PlyParser {
 public:
  PlyParser(const std::vector<uint8_t>& b, std::string what) : b_(b), what_(std::move(what)) {}

  core::TriangleMesh parse() {
    read_header();
    core::TriangleMesh m;
    for (const PlyElement& e : elements_) {
      if (e.name == "vertex")
        read_vertices(e, m);
      else if (e.name == "face")
        read_faces(e, m);
      else
        skip_element(e);
    }
    for (const auto& t : m.triangles)
      for (int v : t)
        if (v < 0 || v >= m.vertex_count())
          fail("face has vertex index " + std::to_string(v) + " outside [0, " + std::to_string(m.vertex_count()) + ")");
    m.check(what_.c_str());
    return m;
  }

 private:
  [[noreturn]] void fail(const std::string& msg) const { throw FormatError(what_ + ": " + msg); }

  void read_header() {
    if (b_.size() < 4 || std::memcmp(b_.data(), "ply", 3) != 0) fail("not a PLY file (no 'ply' magic)");
    const std::string text(b_.begin(), b_.begin() + std::min<size_t>(b_.size(), 1 << 16));
    size_t end = text.find("end_header");
    if (end == std::string::npos) fail("PLY header has no end_header");
    size_t body = text.find('\n', end);
    if (body == std::string::npos) fail("PLY header is not terminated");
    pos_ = body + 1;
    std::istringstream in(text.substr(0, end));
    std::string line;
    bool have_format = false;
    while (std::getline(in, line)) {
      std::istringstream ls(line);
      std::string word;
      ls >> word;
      if (word == "format") {
        std::string f;
        ls >> f;
        if (f == "ascii")
          format_ = PlyFormat::Ascii;
        else if (f == "binary_little_endian")
          format_ = PlyFormat::BinaryLE;
        else if (f == "binary_big_endian")
          format_ = PlyFormat::BinaryBE;
        else
          fail("unknown PLY format '" + f + "'");
        have_format = true;
      } else if (word == "element") {
        PlyElement e;
        long long count = -1;
        ls >> e.name >> count;
        if (count < 0 || count > (1LL << 31)) fail("element '" + e.name + "' has an invalid count");
        e.count = static_cast<size_t>(count);
        elements_.push_back(e);
      } else if (word == "property") {
        if (elements_.empty()) fail("property before any element");
        PlyProperty p;
        std::string t;
        ls >> t;
        if (t == "list") {
          ls >> p.count_type >> p.type >> p.name;
          if (!type_size(p.count_type) || !type_size(p.type)) fail("list property '" + p.name + "' has an unknown type");
        } else {
          p.type = t;
          ls >> p.name;
          if (!type_size(p.type)) fail("property '" + p.name + "' has unknown type '" + t + "'");
        }
        elements_.back().props.push_back(p);
      }
    }
    if (!have_format) fail("PLY header has no format line");
    if (format_ == PlyFormat::Ascii) {
      ascii_.str(std::string(b_.begin() + pos_, b_.end()));
    }
  }

  double read_scalar(const std::string& type) {
    if (format_ == PlyFormat::Ascii) {
      double d;
      if (!(ascii_ >> d)) fail("PLY data ends early or holds a non-number");
      return d;
    }
    const int n = type_size(type);
    if (pos_ + n > b_.size()) fail("PLY data is truncated");
    uint8_t tmp[8];
    std::memcpy(tmp, b_.data() + pos_, n);
    pos_ += n;
    if (format_ == PlyFormat::BinaryBE) std::reverse(tmp, tmp + n);
    if (type == "char" || type == "int8") return static_cast<int8_t>(tmp[0]);
    if (type == "uchar" || type == "uint8") return tmp[0];
    if (type == "short" || type == "int16") { int16_t v; std::memcpy(&v, tmp, 2); return v; }
    if (type == "ushort" || type == "uint16") { uint16_t v; std::memcpy(&v, tmp, 2); return v; }
    if (type == "int" || type == "int32") { int32_t v; std::memcpy(&v, tmp, 4); return v; }
    if (type == "uint" || type == "uint32") { uint32_t v; std::memcpy(&v, tmp, 4); return v; }
    if (type == "float" || type == "float32") { float v; std::memcpy(&v, tmp, 4); return v; }
    double v;
    std::memcpy(&v, tmp, 8);
    return v;
  }

  void check_room(const PlyElement& e) const {
    if (format_ == PlyFormat::Ascii) return;
    size_t min_row = 0;
    for (const auto& p : e.props) min_row += type_size(p.count_type.empty() ? p.type : p.count_type);
    if (min_row > 0 && e.count > (b_.size() - pos_) / min_row)
      fail("element '" + e.name + "' claims " + std::to_string(e.count) + " rows but the file is too short");
  }

  void read_vertices(const PlyElement& e, core::TriangleMesh& m) {
    check_room(e);
    auto find = [&](std::initializer_list<const char*> names) {
      for (size_t i = 0; i < e.props.size(); ++i)
        for (const char* n : names)
          if (e.props[i].name == n) return static_cast<int>(i);
      return -1;
    };
    const int ix = find({"x"}), iy = find({"y"}), iz = find({"z"});
    if (ix < 0 || iy < 0 || iz < 0) fail("vertex element lacks x, y or z");
    const int inx = find({"nx"}), iny = find({"ny"}), inz = find({"nz"});
    const int iu = find({"s", "u", "texture_u"}), iv = find({"t", "v", "texture_v"});
    const int ir = find({"red", "r"}), ig = find({"green", "g"}), ib = find({"blue", "b"}), ia = find({"alpha", "a"});
    const bool hn = inx >= 0 && iny >= 0 && inz >= 0, hu = iu >= 0 && iv >= 0, hc = ir >= 0 && ig >= 0 && ib >= 0;
    std::vector<double> row(e.props.size());
    m.positions.reserve(std::min(e.count, b_.size()));
    for (size_t i = 0; i < e.count; ++i) {
      for (size_t p = 0; p < e.props.size(); ++p) {
        if (!e.props[p].count_type.empty()) {  // a list inside vertices: skip it
          const double n = read_scalar(e.props[p].count_type);
          if (n < 0 || n > 1e6) fail("vertex list property has an invalid length");
          for (int k = 0; k < static_cast<int>(n); ++k) read_scalar(e.props[p].type);
          row[p] = 0;
        } else {
          row[p] = read_scalar(e.props[p].type);
        }
      }
      m.positions.emplace_back(row[ix], row[iy], row[iz]);
      if (hn) m.normals.emplace_back(row[inx], row[iny], row[inz]);
      if (hu) m.uvs.emplace_back(row[iu], row[iv]);
      if (hc) {
        const double s = (e.props[ir].type == "float" || e.props[ir].type == "double") ? 1.0 : 255.0;
        m.colors.emplace_back(row[ir] / s, row[ig] / s, row[ib] / s, ia >= 0 ? row[ia] / s : 1.0);
      }
    }
  }

  void read_faces(const PlyElement& e, core::TriangleMesh& m) {
    check_room(e);
    for (size_t i = 0; i < e.count; ++i) {
      for (const PlyProperty& p : e.props) {
        if (p.count_type.empty()) {
          read_scalar(p.type);
          continue;
        }
        const double nd = read_scalar(p.count_type);
        if (nd < 0 || nd > 1e6 || nd != std::floor(nd)) fail("face " + std::to_string(i) + " has an invalid vertex count");
        const int n = static_cast<int>(nd);
        std::vector<int> poly(n);
        for (int k = 0; k < n; ++k) {
          const double v = read_scalar(p.type);
          if (!(v >= 0 && v < 2147483647.0)) fail("face " + std::to_string(i) + " has an invalid vertex index");
          poly[k] = static_cast<int>(v);
        }
        if (p.name != "vertex_indices" && p.name != "vertex_index") continue;
        for (int k = 1; k + 1 < n; ++k) m.triangles.push_back({poly[0], poly[k], poly[k + 1]});
      }
    }
  }

  void skip_element(const PlyElement& e) {
    for (size_t i = 0; i < e.count; ++i)
      for (const PlyProperty& p : e.props) {
        if (p.count_type.empty()) {
          read_scalar(p.type);
        } else {
          const double n = read_scalar(p.count_type);
          if (n < 0 || n > 1e6) fail("element '" + e.name + "' has an invalid list length");
          for (int k = 0; k < static_cast<int>(n); ++k) read_scalar(p.type);
        }
      }
  }

  const std::vector<uint8_t>& b_;
  std::string what_;
  PlyFormat format_ = PlyFormat::Ascii;
  std::vector<PlyElement> elements_;
  size_t pos_ = 0;
  std::istringstream ascii_;
};

}  // namespace

core::TriangleMesh ply_from_bytes(const std::vector<uint8_t>& bytes, const std::string& what) {
  return PlyParser(bytes, what).parse();
}

core::TriangleMesh read_ply(const std::string& path) { return ply_from_bytes(core::read_file(path), path); }

}  // namespace anthesis::io
