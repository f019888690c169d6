#include <gtest/gtest.h>

#include <cstring>
#include <filesystem>
#include <fstream>

#include "core/error.h"
#include "core/file_io.h"
#include "core/random.h"
#include "core/shapes.h"
#include "fixtures.h"
#include "io/gltf.h"
#include "io/mesh_io.h"
#include "io/threemf.h"
#include "test_util.h"

using namespace anthesis;
using core::Vec3;

namespace {
double max_position_error(const core::TriangleMesh& a, const core::TriangleMesh& b) {
  EXPECT_EQ(a.vertex_count(), b.vertex_count());
  double e = 0;
  for (int i = 0; i < std::min(a.vertex_count(), b.vertex_count()); ++i) e = std::max(e, (a.positions[i] - b.positions[i]).norm());
  return e;
}
void write_bytes(const std::string& path, const std::vector<uint8_t>& b) { core::write_file_atomic(path, b); }
}  // namespace

TEST(Gltf, GlbRoundTripKeepsOrgansTreeMaterialsAndTextures) {
  const flower::Plant p = test::small_plant();
  const std::vector<uint8_t> glb = io::gltf_bytes(p);
  ASSERT_GT(glb.size(), 12u);
  EXPECT_EQ(std::memcmp(glb.data(), "glTF", 4), 0);
  uint32_t version, length;
  std::memcpy(&version, glb.data() + 4, 4);
  std::memcpy(&length, glb.data() + 8, 4);
  EXPECT_EQ(version, 2u);
  EXPECT_EQ(length, glb.size());
  const flower::Plant q = io::gltf_from_bytes(glb);
  ASSERT_EQ(q.organs.size(), p.organs.size());
  for (size_t i = 0; i < p.organs.size(); ++i) {
    EXPECT_EQ(q.organs[i].kind, p.organs[i].kind);
    EXPECT_EQ(q.organs[i].parent, p.organs[i].parent);
    EXPECT_EQ(q.organs[i].mesh.triangles, p.organs[i].mesh.triangles);
    EXPECT_LT(max_position_error(q.organs[i].mesh, p.organs[i].mesh), 1e-7);  // float32
    EXPECT_LT((q.world_matrix(static_cast<int>(i)) - p.world_matrix(static_cast<int>(i))).norm(), 1e-6);
    EXPECT_LT((q.organs[i].material.base_color - p.organs[i].material.base_color).norm(), 1e-6);
    EXPECT_EQ(q.organs[i].material.double_sided, p.organs[i].material.double_sided);
    EXPECT_EQ(q.organs[i].mesh.uvs.size(), p.organs[i].mesh.uvs.size());
    // Skeletons (shaft axes, veins) travel in the node extras, exactly (JSON numbers).
    ASSERT_EQ(q.organs[i].skeleton.has_value(), p.organs[i].skeleton.has_value());
    if (p.organs[i].skeleton) {
      EXPECT_EQ(q.organs[i].skeleton->points, p.organs[i].skeleton->points);
    }
  }
  ASSERT_TRUE(p.organs[0].skeleton.has_value());
  ASSERT_TRUE(q.organs[2].material.texture);
  EXPECT_TRUE(*q.organs[2].material.texture == *p.organs[2].material.texture);
  EXPECT_EQ(q.organs[2].material.texture.get(), q.organs[3].material.texture.get());
  EXPECT_EQ(q.name, "test plant");
}

TEST(Gltf, TextGltfRoundTripAndNodeNames) {
  test::ScratchDir dir;
  const flower::Plant p = test::small_plant();
  io::write_gltf(p, dir.file("p.gltf"));
  const std::string text = core::read_text_file(dir.file("p.gltf"));
  for (const char* name : {"\"stem.0\"", "\"receptacle.0\"", "\"petal.0\"", "\"petal.2\"", "\"doubleSided\""})
    EXPECT_NE(text.find(name), std::string::npos) << name;
  const flower::Plant q = io::read_gltf(dir.file("p.gltf"));
  EXPECT_EQ(q.organs.size(), 5u);
  EXPECT_EQ(q.organs[0].attributes.count("source_name"), 0u);
  EXPECT_THROW(io::write_gltf(p, dir.file("p.txt")), InputError);
}

TEST(Gltf, MalformedFilesAreRejectedNeverCrash) {
  const std::vector<uint8_t> glb = io::gltf_bytes(test::small_plant());
  EXPECT_THROW(io::gltf_from_bytes({}), FormatError);
  EXPECT_THROW(io::gltf_from_bytes({'g', 'l', 'T', 'F', 2, 0, 0, 0}), FormatError);
  for (size_t n = 0; n < glb.size(); n += glb.size() / 61 + 1)
    EXPECT_THROW(io::gltf_from_bytes(std::vector<uint8_t>(glb.begin(), glb.begin() + n)), FormatError) << n;
  const std::string garbage = "{\"asset\": {\"version\": \"2.0\"}, \"nodes\": [{\"mesh\": 5}]}";
  EXPECT_THROW(io::gltf_from_bytes(std::vector<uint8_t>(garbage.begin(), garbage.end())), FormatError);
  // Random byte flips: either a clean error or a valid plant, never a crash.
  core::Random rng(5);
  for (int k = 0; k < 300; ++k) {
    std::vector<uint8_t> b = glb;
    for (int f = 0; f < 4; ++f) b[rng.below(static_cast<uint32_t>(b.size()))] = static_cast<uint8_t>(rng.next_u32());
    try {
      (void)io::gltf_from_bytes(b);
    } catch (const FormatError&) {
    } catch (const InputError&) {
    }
  }
}

TEST(Obj, RoundTripByObjectName) {
  test::ScratchDir dir;
  const flower::Plant p = test::small_plant();
  io::write_obj(p, dir.file("p.obj"));
  EXPECT_TRUE(std::filesystem::exists(dir.file("p.mtl")));
  EXPECT_TRUE(std::filesystem::exists(dir.file("p_texture0.png")));
  const flower::Plant q = io::read_obj(dir.file("p.obj"));
  ASSERT_EQ(q.organs.size(), 5u);
  EXPECT_EQ(q.organs[0].kind, flower::OrganKind::Stem);
  EXPECT_EQ(q.organs[4].kind, flower::OrganKind::Petal);
  // Vertices come back in face order; the same surface shows in area and bounds.
  const core::TriangleMesh w = p.world_mesh(2);
  EXPECT_NEAR(q.organs[2].mesh.area(), w.area(), 1e-6 * w.area());  // tinyobjloader reads float32
  EXPECT_LT((q.organs[2].mesh.bounds().min - w.bounds().min).norm(), 1e-7);
  EXPECT_LT((q.organs[2].mesh.bounds().max - w.bounds().max).norm(), 1e-7);
  EXPECT_TRUE(q.organs[2].material.texture);
  EXPECT_NEAR(q.organs[0].material.base_color[1], 0.4, 1e-6);
}

TEST(Obj, MalformedFiles) {
  test::ScratchDir dir;
  core::write_file_atomic(dir.file("bad.obj"), std::string_view("v 0 0 0\nv 1 0 0\nf 1 2 9\n"));
  EXPECT_THROW(io::read_obj(dir.file("bad.obj")), FormatError);
  EXPECT_THROW(io::read_obj(dir.file("missing.obj")), IoError);
  core::write_file_atomic(dir.file("junk.obj"), std::string_view("\x01\x02garbage\nf x y z\n"));
  try {
    const auto q = io::read_obj(dir.file("junk.obj"));
    EXPECT_TRUE(q.organs.empty());
  } catch (const FormatError&) {
  }
}

TEST(Ply, BinaryRoundTripWithAttributes) {
  test::ScratchDir dir;
  core::TriangleMesh m = core::icosphere(0.5, 2);
  m.uvs.assign(m.positions.size(), core::Vec2(0.25, 0.75));
  m.colors.assign(m.positions.size(), core::Vec4(1, 0, 0, 1));
  io::write_ply(m, dir.file("s.ply"));
  const core::TriangleMesh q = io::read_ply(dir.file("s.ply"));
  EXPECT_EQ(q.triangles, m.triangles);
  EXPECT_LT(max_position_error(q, m), 1e-7);
  ASSERT_EQ(q.normals.size(), m.normals.size());
  ASSERT_EQ(q.colors.size(), m.colors.size());
  EXPECT_NEAR(q.colors[3][0], 1.0, 1e-12);
  EXPECT_NEAR(q.uvs[3][1], 0.75, 1e-7);
}

TEST(Ply, AsciiQuadsAndErrors) {
  const std::string ascii =
      "ply\nformat ascii 1.0\nelement vertex 4\nproperty float x\nproperty float y\nproperty float z\n"
      "element face 1\nproperty list uchar int vertex_indices\nend_header\n0 0 0\n1 0 0\n1 1 0\n0 1 0\n4 0 1 2 3\n";
  const core::TriangleMesh m = io::ply_from_bytes(std::vector<uint8_t>(ascii.begin(), ascii.end()), "q.ply");
  EXPECT_EQ(m.vertex_count(), 4);
  EXPECT_EQ(m.triangle_count(), 2);
  EXPECT_NEAR(m.area(), 1.0, 1e-12);
  auto bytes = [](const std::string& s) { return std::vector<uint8_t>(s.begin(), s.end()); };
  EXPECT_THROW(io::ply_from_bytes(bytes("plx"), "x"), FormatError);
  EXPECT_THROW(io::ply_from_bytes(bytes("ply\nformat ascii 1.0\nelement vertex 2\n"), "x"), FormatError);
  std::string bad = ascii;
  bad.replace(bad.find("4 0 1 2 3"), 9, "3 0 1 7");
  EXPECT_THROW(io::ply_from_bytes(bytes(bad), "x"), FormatError);
  const std::string huge =
      "ply\nformat binary_little_endian 1.0\nelement vertex 2000000000\nproperty float x\nproperty float y\n"
      "property float z\nend_header\n";
  EXPECT_THROW(io::ply_from_bytes(bytes(huge), "x"), FormatError);
  // Truncations of a binary file.
  test::ScratchDir dir;
  io::write_ply(core::icosphere(1.0, 1), dir.file("s.ply"));
  const auto b = core::read_file(dir.file("s.ply"));
  for (size_t n = 0; n + 1 < b.size(); n += b.size() / 53 + 1)
    EXPECT_THROW(io::ply_from_bytes(std::vector<uint8_t>(b.begin(), b.begin() + n), "t.ply"), FormatError) << n;
}

TEST(Stl, BinaryAndAsciiRoundTripWeldVertices) {
  test::ScratchDir dir;
  const core::TriangleMesh cube = core::box(Vec3(0, 0, 0), Vec3(1, 1, 1));
  io::write_stl(cube, dir.file("c.stl"));
  EXPECT_EQ(std::filesystem::file_size(dir.file("c.stl")), 84u + 50u * 12u);
  const core::TriangleMesh q = io::read_stl(dir.file("c.stl"));
  EXPECT_EQ(q.vertex_count(), 8);
  EXPECT_EQ(q.triangle_count(), 12);
  EXPECT_NEAR(q.volume(), 1.0, 1e-12);
  const std::string ascii =
      "solid t\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0 0\nvertex 0 1 0\nendloop\nendfacet\nendsolid t\n";
  const core::TriangleMesh a = io::stl_from_bytes(std::vector<uint8_t>(ascii.begin(), ascii.end()), "a.stl");
  EXPECT_EQ(a.triangle_count(), 1);
  EXPECT_NEAR(a.area(), 0.5, 1e-12);
  const auto b = core::read_file(dir.file("c.stl"));
  EXPECT_THROW(io::stl_from_bytes(std::vector<uint8_t>(b.begin(), b.begin() + 300), "t.stl"), FormatError);
  EXPECT_THROW(io::stl_from_bytes({1, 2, 3}, "t.stl"), FormatError);
  const std::string bad = "solid t\nfacet normal 0 0 1\nouter loop\nvertex 0 0\nendloop\nendfacet\n";
  EXPECT_THROW(io::stl_from_bytes(std::vector<uint8_t>(bad.begin(), bad.end()), "b.stl"), FormatError);
}

TEST(Stl, FacetNormalIsTheStoredNeedlesOwn) {
  // A needle 7e-6 mm high along a seam of a solid (float corners): its cross product in float
  // loses the bits of its direction (0.002 off); the stored normal is the double one of the
  // float corners, as admesh checks it.
  test::ScratchDir dir;
  core::TriangleMesh m;
  m.add_vertex(Vec3(-4.049407958984375, 189.2647247314453, 10.530685424804688));
  m.add_vertex(Vec3(-2.4802134037017822, 189.01437377929688, 9.709663391113281));
  m.add_vertex(Vec3(-2.4814116954803467, 189.0145721435547, 9.71028995513916));
  m.add_triangle(0, 1, 2);
  io::write_stl(m, dir.file("n.stl"));
  const auto b = core::read_file(dir.file("n.stl"));
  ASSERT_EQ(b.size(), 84u + 50u);
  float f[12];
  std::memcpy(f, b.data() + 84, sizeof f);
  const Vec3 a(f[3], f[4], f[5]), p(f[6], f[7], f[8]), c(f[9], f[10], f[11]);
  const Vec3 n = (p - a).cross(c - a).normalized();
  for (int k = 0; k < 3; ++k) EXPECT_NEAR(f[k], n[k], 1e-6) << k;
}

TEST(MeshIo, DispatchByExtension) {
  test::ScratchDir dir;
  const flower::Plant p = test::small_plant();
  const double area = p.merged_mesh().area();
  for (const char* ext : {"glb", "gltf", "obj", "ply", "stl", "json"}) {
    const std::string path = dir.file(std::string("p.") + ext);
    io::write_plant(p, path);
    const core::TriangleMesh m = io::read_mesh(path);
    EXPECT_NEAR(m.area(), area, 1e-6 * area) << ext;
  }
  EXPECT_THROW(io::write_plant(p, dir.file("p.xyz")), InputError);
  EXPECT_THROW(io::read_plant(dir.file("p.xyz")), InputError);
  write_bytes(dir.file("empty.stl"), {});
  EXPECT_THROW(io::read_mesh(dir.file("empty.stl")), FormatError);
}

TEST(MeshIo, RealOrchidObjReads) {
  const std::string data = test::shared_data();
  if (data.empty()) GTEST_SKIP() << "shared real data not present";
  const std::string path = data + "/real/meshes/orchids/orchids.obj";
  if (!std::filesystem::exists(path)) GTEST_SKIP() << path << " not present";
  const flower::Plant p = io::read_plant(path);
  EXPECT_GT(p.organs.size(), 1u);
  int vertices = 0;
  for (const auto& o : p.organs) vertices += o.mesh.vertex_count();
  EXPECT_GE(vertices, 22369);  // the README's vertex count, before seams split vertices
}

TEST(ThreeMf, RoundTripKeepsTheMeshAndTheUnit) {
  test::ScratchDir dir;
  core::TriangleMesh m = core::box(core::Vec3(0, 0, 0), core::Vec3(10, 20, 30));
  m.weld_exact();
  io::write_3mf(m, dir.file("box.3mf"), "box");
  const io::ThreeMf r = io::read_3mf(dir.file("box.3mf"));
  EXPECT_EQ(r.unit, "millimeter");
  EXPECT_EQ(r.objects, 1);
  ASSERT_EQ(r.mesh.vertex_count(), m.vertex_count());
  ASSERT_EQ(r.mesh.triangle_count(), m.triangle_count());
  for (int i = 0; i < m.vertex_count(); ++i) EXPECT_EQ((r.mesh.positions[i] - m.positions[i]).norm(), 0.0);
  EXPECT_EQ(r.mesh.triangles, m.triangles);
  // The package is a zip (PK) holding the 3D model part.
  const std::vector<uint8_t> bytes = core::read_file(dir.file("box.3mf"));
  ASSERT_GE(bytes.size(), 4u);
  EXPECT_EQ(bytes[0], 'P');
  EXPECT_EQ(bytes[1], 'K');
  EXPECT_NE(std::string(bytes.begin(), bytes.end()).find("3D/3dmodel.model"), std::string::npos);
  // Read as a plant, 3MF millimetres become metres and its +Z up becomes +Y up.
  const core::TriangleMesh asm_m = io::read_mesh(dir.file("box.3mf"));
  EXPECT_NEAR(asm_m.bounds().extent().y(), 0.03, 1e-9);
  EXPECT_NEAR(asm_m.bounds().extent().z(), 0.02, 1e-9);
  // Not a package, and nothing to write.
  core::write_file_atomic(dir.file("junk.3mf"), std::string_view("PK but not really"));
  EXPECT_THROW(io::read_3mf(dir.file("junk.3mf")), FormatError);
  EXPECT_THROW(io::threemf_bytes(core::TriangleMesh{}), InputError);
}

TEST(ThreeMf, TheSameMeshGivesTheSameBytes) {
  // lib3mf draws random UUIDs unless given some: Anthesis names them from the contents.
  core::TriangleMesh m = core::box(core::Vec3(0, 0, 0), core::Vec3(10, 20, 30));
  m.weld_exact();
  const std::vector<uint8_t> a = io::threemf_bytes(m, "box"), b = io::threemf_bytes(m, "box");
  EXPECT_EQ(a, b);
  m.positions[0].x() = -1.0;
  EXPECT_NE(io::threemf_bytes(m, "box"), a);  // another solid, other UUIDs
}
