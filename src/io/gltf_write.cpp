/// glTF 2.0 / GLB writing: one node per organ, PBR materials, textures, morph-target animation.
#include "io/gltf.h"

#include <tiny_gltf.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <sstream>
#include <tuple>

#include "core/error.h"
#include "core/file_io.h"

namespace anthesis::io {

namespace {

using core::Vec2;
using core::Vec3;
using core::Vec4;

constexpr int kArrayBuffer = 34962;
constexpr int kElementArrayBuffer = 34963;

class Builder {
 public:
  using PngEncoder = std::function<std::vector<uint8_t>(const core::Image&)>;
  explicit Builder(tinygltf::Model& m, PngEncoder encode = {}) : model_(m), encode_(std::move(encode)) { model_.buffers.emplace_back(); }

  int add_view(const void* data, size_t bytes, int target) {
    auto& buf = model_.buffers[0].data;
    while (buf.size() % 4) buf.push_back(0);
    tinygltf::BufferView v;
    v.buffer = 0;
    v.byteOffset = buf.size();
    v.byteLength = bytes;
    if (target) v.target = target;
    const auto* b = static_cast<const uint8_t*>(data);
    buf.insert(buf.end(), b, b + bytes);
    model_.bufferViews.push_back(v);
    return static_cast<int>(model_.bufferViews.size()) - 1;
  }

  /// `target` 0: a buffer view without a target (EXT_mesh_gpu_instancing's per-instance values).
  template <int N, typename V>
  int add_float_accessor(const std::vector<V>& values, int type, bool minmax, bool normalize = false, int target = kArrayBuffer) {
    std::vector<float> f;
    f.reserve(values.size() * N);
    std::vector<double> lo(N, INFINITY), hi(N, -INFINITY);
    for (const V& v : values) {
      V w = v;
      if (normalize) {
        const double len = w.norm();
        w = len > 0.0 ? V(w / len) : V(V::UnitY());
      }
      for (int k = 0; k < N; ++k) {
        const float x = static_cast<float>(w[k]);
        f.push_back(x);
        lo[k] = std::min(lo[k], static_cast<double>(x));
        hi[k] = std::max(hi[k], static_cast<double>(x));
      }
    }
    tinygltf::Accessor a;
    a.bufferView = add_view(f.data(), f.size() * sizeof(float), target);
    a.componentType = TINYGLTF_COMPONENT_TYPE_FLOAT;
    a.count = values.size();
    a.type = type;
    if (minmax) {
      a.minValues = lo;
      a.maxValues = hi;
    }
    model_.accessors.push_back(a);
    return static_cast<int>(model_.accessors.size()) - 1;
  }

  int add_indices(const std::vector<core::Triangle>& tris, int vertex_count) {
    tinygltf::Accessor a;
    a.count = tris.size() * 3;
    a.type = TINYGLTF_TYPE_SCALAR;
    if (vertex_count <= 65535) {
      std::vector<uint16_t> idx;
      for (const auto& t : tris)
        for (int v : t) idx.push_back(static_cast<uint16_t>(v));
      a.componentType = TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT;
      a.bufferView = add_view(idx.data(), idx.size() * 2, kElementArrayBuffer);
    } else {
      std::vector<uint32_t> idx;
      for (const auto& t : tris)
        for (int v : t) idx.push_back(static_cast<uint32_t>(v));
      a.componentType = TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT;
      a.bufferView = add_view(idx.data(), idx.size() * 4, kElementArrayBuffer);
    }
    model_.accessors.push_back(a);
    return static_cast<int>(model_.accessors.size()) - 1;
  }

  /// A triangle primitive of the mesh's attributes, indices and a material; with `tangents`
  /// (a normal texture), TANGENT too.
  tinygltf::Primitive primitive(const core::TriangleMesh& m, int material_index, bool tangents = false) {
    tinygltf::Primitive p;
    p.mode = TINYGLTF_MODE_TRIANGLES;
    p.attributes["POSITION"] = add_float_accessor<3>(m.positions, TINYGLTF_TYPE_VEC3, true);
    if (m.has_normals()) p.attributes["NORMAL"] = add_float_accessor<3>(m.normals, TINYGLTF_TYPE_VEC3, false, true);
    if (tangents && m.has_normals() && m.has_uvs()) p.attributes["TANGENT"] = add_float_accessor<4>(m.tangents(), TINYGLTF_TYPE_VEC4, false);
    if (m.has_uvs()) p.attributes["TEXCOORD_0"] = add_float_accessor<2>(m.uvs, TINYGLTF_TYPE_VEC2, false);
    if (m.has_colors()) {
      std::vector<Vec4> c = m.colors;
      for (Vec4& x : c) x = x.cwiseMax(0.0).cwiseMin(1.0);
      p.attributes["COLOR_0"] = add_float_accessor<4>(c, TINYGLTF_TYPE_VEC4, false);
    }
    p.indices = add_indices(m.triangles, m.vertex_count());
    p.material = material_index;
    return p;
  }

  int material(const flower::Material& m) {
    for (size_t i = 0; i < materials_.size(); ++i)
      if (materials_[i] == m) return static_cast<int>(i);
    tinygltf::Material g;
    g.name = "material." + std::to_string(materials_.size());
    g.pbrMetallicRoughness.baseColorFactor = {m.base_color[0], m.base_color[1], m.base_color[2], m.base_color[3]};
    g.pbrMetallicRoughness.metallicFactor = m.metallic;
    g.pbrMetallicRoughness.roughnessFactor = m.roughness;
    g.doubleSided = m.double_sided;
    if (m.alpha_cutoff > 0.0) {
      g.alphaMode = "MASK";
      g.alphaCutoff = m.alpha_cutoff;
    } else if (m.base_color[3] < 1.0) {
      g.alphaMode = "BLEND";
    }
    if (m.texture) g.pbrMetallicRoughness.baseColorTexture.index = texture(m.texture.get());
    if (m.normal_texture) g.normalTexture.index = texture(m.normal_texture.get());
    model_.materials.push_back(g);
    materials_.push_back(m);
    return static_cast<int>(materials_.size()) - 1;
  }

 private:
  int texture(const core::Image* img) {
    auto it = textures_.find(img);
    if (it != textures_.end()) return it->second;
    if (model_.samplers.empty()) {
      tinygltf::Sampler s;
      s.magFilter = TINYGLTF_TEXTURE_FILTER_LINEAR;
      s.minFilter = TINYGLTF_TEXTURE_FILTER_LINEAR_MIPMAP_LINEAR;
      s.wrapS = TINYGLTF_TEXTURE_WRAP_CLAMP_TO_EDGE;
      s.wrapT = TINYGLTF_TEXTURE_WRAP_CLAMP_TO_EDGE;
      model_.samplers.push_back(s);
    }
    const std::vector<uint8_t> png = encode_ ? encode_(*img) : core::encode_png(*img);
    tinygltf::Image gi;
    gi.name = "texture." + std::to_string(model_.images.size());
    gi.mimeType = "image/png";
    gi.bufferView = add_view(png.data(), png.size(), 0);
    model_.images.push_back(gi);
    tinygltf::Texture t;
    t.source = static_cast<int>(model_.images.size()) - 1;
    t.sampler = 0;
    model_.textures.push_back(t);
    const int index = static_cast<int>(model_.textures.size()) - 1;
    textures_[img] = index;
    return index;
  }

  tinygltf::Model& model_;
  std::vector<flower::Material> materials_;
  std::map<const core::Image*, int> textures_;
  PngEncoder encode_;
};

tinygltf::Value attribute_value(const flower::AttributeValue& v) {
  return std::visit(
      [](const auto& x) -> tinygltf::Value {
        using T = std::decay_t<decltype(x)>;
        if constexpr (std::is_same_v<T, std::vector<double>>) {
          tinygltf::Value::Array a;
          for (double d : x) a.emplace_back(d);
          return tinygltf::Value(std::move(a));
        } else {
          return tinygltf::Value(x);
        }
      },
      v);
}

uint64_t mesh_hash(const flower::Organ& o) {
  // FNV-1a over the bytes of positions and indices: cheap, and equal meshes hash equal.
  uint64_t h = 1469598103934665603ULL;
  auto mix = [&](const void* data, size_t n) {
    const auto* b = static_cast<const uint8_t*>(data);
    for (size_t i = 0; i < n; ++i) h = (h ^ b[i]) * 1099511628211ULL;
  };
  mix(o.mesh.positions.data(), o.mesh.positions.size() * sizeof(Vec3));
  mix(o.mesh.triangles.data(), o.mesh.triangles.size() * sizeof(core::Triangle));
  const size_t n = o.morph_targets.size();
  mix(&n, sizeof n);
  return h;
}

bool same_mesh(const flower::Organ& a, const flower::Organ& b) {
  return a.mesh.positions == b.mesh.positions && a.mesh.triangles == b.mesh.triangles && a.mesh.normals == b.mesh.normals &&
         a.mesh.uvs == b.mesh.uvs && a.mesh.colors == b.mesh.colors && a.morph_targets == b.morph_targets;
}

/// `first_node`: the glTF node of the plant's organ 0.
void write_animation(const flower::Animation& a, const flower::Plant& plant, Builder& b, tinygltf::Model& model, int first_node) {
  if (a.times.empty() || a.channels.empty()) return;
  tinygltf::Animation ga;
  ga.name = a.name;
  std::vector<float> times(a.times.begin(), a.times.end());
  tinygltf::Accessor ta;
  ta.bufferView = b.add_view(times.data(), times.size() * sizeof(float), 0);
  ta.componentType = TINYGLTF_COMPONENT_TYPE_FLOAT;
  ta.count = times.size();
  ta.type = TINYGLTF_TYPE_SCALAR;
  ta.minValues = {times.front()};
  ta.maxValues = {times.back()};
  model.accessors.push_back(ta);
  const int time_accessor = static_cast<int>(model.accessors.size()) - 1;
  for (const flower::AnimationChannel& c : a.channels) {
    const int w = a.width(c, plant);
    std::vector<float> v(c.values.begin(), c.values.end());
    tinygltf::Accessor va;
    va.bufferView = b.add_view(v.data(), v.size() * sizeof(float), 0);
    va.componentType = TINYGLTF_COMPONENT_TYPE_FLOAT;
    using P = flower::AnimationChannel::Path;
    va.count = c.path == P::Weights ? v.size() : v.size() / w;
    va.type = c.path == P::Weights ? TINYGLTF_TYPE_SCALAR : (w == 4 ? TINYGLTF_TYPE_VEC4 : TINYGLTF_TYPE_VEC3);
    model.accessors.push_back(va);
    tinygltf::AnimationSampler s;
    s.input = time_accessor;
    s.output = static_cast<int>(model.accessors.size()) - 1;
    s.interpolation = "LINEAR";
    ga.samplers.push_back(s);
    tinygltf::AnimationChannel ch;
    ch.sampler = static_cast<int>(ga.samplers.size()) - 1;
    ch.target_node = first_node + c.organ;
    ch.target_path = c.path == P::Translation ? "translation" : c.path == P::Rotation ? "rotation" : c.path == P::Scale ? "scale" : "weights";
    ga.channels.push_back(ch);
  }
  model.animations.push_back(ga);
}

/// The plant's organs as nodes from model.nodes' end on (organ i at that index + i), its meshes
/// and its animations; returns the root organs' nodes.
std::vector<int> add_plant(tinygltf::Model& model, Builder& b, const flower::Plant& plant, const GltfWriteOptions& opt) {
  const int first = static_cast<int>(model.nodes.size());
  std::vector<int> roots;
  const std::vector<int> rank = plant.kind_indices();
  std::vector<std::tuple<uint64_t, int, int>> mesh_cache;  // hash, organ, glTF mesh
  for (size_t i = 0; i < plant.organs.size(); ++i) {
    const flower::Organ& o = plant.organs[i];
    const std::string name = std::string(flower::organ_kind_name(o.kind)) + "." + std::to_string(rank[i]);
    tinygltf::Node node;
    node.name = name;
    const core::Transform& t = o.local;
    if (t.translation != Vec3::Zero()) node.translation = {t.translation.x(), t.translation.y(), t.translation.z()};
    if (!t.rotation.coeffs().isApprox(core::Quat::Identity().coeffs())) {
      const core::Quat q = t.rotation.normalized();
      node.rotation = {q.x(), q.y(), q.z(), q.w()};
    }
    if (t.scale != Vec3::Ones()) node.scale = {t.scale.x(), t.scale.y(), t.scale.z()};
    if (!o.mesh.empty()) {
      const int material = b.material(o.material);
      // Organs with equal meshes (petals of one layer, stamens, garden instances) share one.
      const uint64_t h = mesh_hash(o);
      int found = -1;
      for (const auto& [hash, organ_index, mesh_index] : mesh_cache)
        if (hash == h && same_mesh(plant.organs[organ_index], o) && model.meshes[mesh_index].primitives[0].material == material) {
          found = mesh_index;
          break;
        }
      if (found < 0) {
        tinygltf::Primitive p = b.primitive(o.mesh, material, o.material.normal_texture != nullptr);
        for (const flower::MorphTarget& mt : o.morph_targets) {
          std::map<std::string, int> target;
          target["POSITION"] = b.add_float_accessor<3>(mt.positions, TINYGLTF_TYPE_VEC3, true);
          if (!mt.normals.empty() && o.mesh.has_normals()) target["NORMAL"] = b.add_float_accessor<3>(mt.normals, TINYGLTF_TYPE_VEC3, false);
          p.targets.push_back(target);
        }
        tinygltf::Mesh mesh;
        mesh.name = name;
        mesh.primitives.push_back(p);
        if (!o.morph_targets.empty()) {
          mesh.weights = o.morph_weights.empty() ? std::vector<double>(o.morph_targets.size(), 0.0) : o.morph_weights;
          tinygltf::Value::Array names;
          for (const auto& mt : o.morph_targets) names.emplace_back(mt.name);
          tinygltf::Value::Object ex;
          ex["targetNames"] = tinygltf::Value(std::move(names));
          mesh.extras = tinygltf::Value(std::move(ex));
        }
        model.meshes.push_back(mesh);
        found = static_cast<int>(model.meshes.size()) - 1;
        mesh_cache.emplace_back(h, static_cast<int>(i), found);
      }
      node.mesh = found;
      if (!o.morph_weights.empty()) node.weights = o.morph_weights;
    }
    if (opt.write_extras) {
      tinygltf::Value::Object extras;
      extras["kind"] = tinygltf::Value(std::string(flower::organ_kind_name(o.kind)));
      if (!o.attributes.empty()) {
        tinygltf::Value::Object attrs;
        for (const auto& [k, v] : o.attributes) attrs[k] = attribute_value(v);
        extras["attributes"] = tinygltf::Value(std::move(attrs));
      }
      if (o.skeleton && !o.skeleton->points.empty()) {  // shaft axis or vein, organ frame
        tinygltf::Value::Array pts;
        for (const Vec3& q : o.skeleton->points)
          for (int k = 0; k < 3; ++k) pts.emplace_back(q[k]);
        extras["skeleton"] = tinygltf::Value(std::move(pts));
      }
      tinygltf::Value::Object root;
      root["anthesis"] = tinygltf::Value(std::move(extras));
      node.extras = tinygltf::Value(std::move(root));
    }
    model.nodes.push_back(node);
    if (o.parent < 0)
      roots.push_back(first + static_cast<int>(i));
    else
      model.nodes[static_cast<size_t>(first + o.parent)].children.push_back(first + static_cast<int>(i));
  }
  for (const flower::Animation& a : plant.animations) write_animation(a, plant, b, model, first);
  return roots;
}

/// True for a .glb path, false for .gltf; InputError for any other.
bool binary_for(const std::string& path) {
  const std::string ext = core::file_extension(path);
  if (ext != "glb" && ext != "gltf") throw InputError(path + ": a glTF file must end in .glb or .gltf");
  return ext == "glb";
}

std::vector<uint8_t> serialise(tinygltf::Model& model, bool binary) {
  model.defaultScene = 0;
  if (model.buffers[0].data.empty()) model.buffers.clear();
  tinygltf::TinyGLTF writer;
  std::ostringstream out;
  if (!writer.WriteGltfSceneToStream(&model, out, !binary, binary)) throw IoError("glTF: serialisation failed");
  const std::string s = out.str();
  return {s.begin(), s.end()};
}

}  // namespace

std::vector<uint8_t> gltf_bytes(const flower::Plant& plant, const GltfWriteOptions& opt) {
  plant.check();
  tinygltf::Model model;
  model.asset.version = "2.0";
  model.asset.generator = "Anthesis";
  Builder b(model, opt.encode_png);
  tinygltf::Scene scene;
  scene.name = plant.name;
  scene.nodes = add_plant(model, b, plant, opt);
  model.scenes.push_back(scene);
  return serialise(model, opt.binary);
}

std::vector<uint8_t> lod_gltf_bytes(const std::vector<flower::Plant>& levels, const std::vector<double>& coverage,
                                    const GltfWriteOptions& opt) {
  if (levels.empty()) throw InputError("glTF: no levels of detail to write");
  if (coverage.size() != levels.size())
    throw InputError("glTF: " + std::to_string(coverage.size()) + " screen coverages for " + std::to_string(levels.size()) + " levels");
  for (size_t l = 0; l < coverage.size(); ++l)
    if (!(coverage[l] >= 0.0 && coverage[l] <= 1.0) || (l > 0 && !(coverage[l] < coverage[l - 1])))
      throw InputError("glTF: screen coverage " + std::to_string(coverage[l]) + " of level " + std::to_string(l) +
                       " is not in [0, 1] below the level before it");
  for (const flower::Plant& p : levels) p.check();
  tinygltf::Model model;
  model.asset.version = "2.0";
  model.asset.generator = "Anthesis";
  Builder b(model, opt.encode_png);
  // Each level under a node of its own, named as its plant; the first carries MSFT_lod.
  std::vector<int> level_nodes;
  for (const flower::Plant& p : levels) {
    const std::vector<int> roots = add_plant(model, b, p, opt);
    tinygltf::Node n;
    n.name = p.name;
    n.children = roots;
    model.nodes.push_back(n);
    level_nodes.push_back(static_cast<int>(model.nodes.size()) - 1);
  }
  tinygltf::Node& top = model.nodes[static_cast<size_t>(level_nodes.front())];
  if (levels.size() > 1) {
    tinygltf::Value::Array ids, cover;
    for (size_t l = 1; l < level_nodes.size(); ++l) ids.emplace_back(level_nodes[l]);
    for (double c : coverage) cover.emplace_back(c);
    tinygltf::Value::Object ext;
    ext["ids"] = tinygltf::Value(std::move(ids));
    top.extensions["MSFT_lod"] = tinygltf::Value(std::move(ext));
    tinygltf::Value::Object extras;
    extras["MSFT_screencoverage"] = tinygltf::Value(std::move(cover));
    top.extras = tinygltf::Value(std::move(extras));
    model.extensionsUsed.push_back("MSFT_lod");
  }
  tinygltf::Scene scene;
  scene.name = levels.front().name;
  scene.nodes = {level_nodes.front()};
  model.scenes.push_back(scene);
  return serialise(model, opt.binary);
}

void write_lod_gltf(const std::vector<flower::Plant>& levels, const std::vector<double>& coverage, const std::string& path) {
  GltfWriteOptions opt;
  opt.binary = binary_for(path);
  core::write_file_atomic(path, lod_gltf_bytes(levels, coverage, opt));
}

namespace {

// A node an instance, named as it.
void add_instance_nodes(tinygltf::Model& model, const flower::Scene& scene, const std::vector<int>& proto_mesh, tinygltf::Scene& gs) {
  for (const flower::Scene::Instance& inst : scene.instances) {
    const int mesh = proto_mesh[static_cast<size_t>(inst.prototype)];
    if (mesh < 0) continue;
    tinygltf::Node node;
    node.name = inst.name;
    node.mesh = mesh;
    const core::Transform& t = inst.transform;
    node.translation = {t.translation.x(), t.translation.y(), t.translation.z()};
    const core::Quat q = t.rotation.normalized();
    node.rotation = {q.x(), q.y(), q.z(), q.w()};
    if (t.scale != Vec3::Ones()) node.scale = {t.scale.x(), t.scale.y(), t.scale.z()};
    model.nodes.push_back(node);
    gs.nodes.push_back(static_cast<int>(model.nodes.size()) - 1);
  }
}

// A node a prototype with EXT_mesh_gpu_instancing: its instances' TRS as float accessors
// (buffer views without a target, as the extension asks), SCALE only where some scale is not 1.
void add_instanced_nodes(tinygltf::Model& model, Builder& b, const flower::Scene& scene, const std::vector<int>& proto_mesh, tinygltf::Scene& gs) {
  bool used = false;
  std::vector<std::vector<const flower::Scene::Instance*>> of(scene.prototypes.size());  // in the scene's order
  for (const flower::Scene::Instance& inst : scene.instances) of[static_cast<size_t>(inst.prototype)].push_back(&inst);
  for (size_t pi = 0; pi < scene.prototypes.size(); ++pi) {
    if (proto_mesh[pi] < 0) continue;
    std::vector<Vec3> translation, scale;
    std::vector<Vec4> rotation;
    bool scaled = false;
    for (const flower::Scene::Instance* inst : of[pi]) {
      const core::Transform& t = inst->transform;
      translation.push_back(t.translation);
      const core::Quat q = t.rotation.normalized();
      rotation.emplace_back(q.x(), q.y(), q.z(), q.w());
      scale.push_back(t.scale);
      scaled = scaled || t.scale != Vec3::Ones();
    }
    if (translation.empty()) continue;
    tinygltf::Node node;
    node.name = scene.prototypes[pi].name + ".instances";
    node.mesh = proto_mesh[pi];
    tinygltf::Value::Object attributes;
    attributes["TRANSLATION"] = tinygltf::Value(b.add_float_accessor<3>(translation, TINYGLTF_TYPE_VEC3, false, false, 0));
    attributes["ROTATION"] = tinygltf::Value(b.add_float_accessor<4>(rotation, TINYGLTF_TYPE_VEC4, false, false, 0));
    if (scaled) attributes["SCALE"] = tinygltf::Value(b.add_float_accessor<3>(scale, TINYGLTF_TYPE_VEC3, false, false, 0));
    tinygltf::Value::Object ext;
    ext["attributes"] = tinygltf::Value(attributes);
    node.extensions["EXT_mesh_gpu_instancing"] = tinygltf::Value(ext);
    model.nodes.push_back(node);
    gs.nodes.push_back(static_cast<int>(model.nodes.size()) - 1);
    used = true;
  }
  if (used) model.extensionsUsed.push_back("EXT_mesh_gpu_instancing");
}

}  // namespace

std::vector<uint8_t> scene_gltf_bytes(const flower::Scene& scene, bool binary, bool instancing) {
  scene.check();
  tinygltf::Model model;
  model.asset.version = "2.0";
  model.asset.generator = "Anthesis";
  Builder b(model);
  std::vector<int> proto_mesh(scene.prototypes.size(), -1);
  for (size_t pi = 0; pi < scene.prototypes.size(); ++pi) {
    const flower::Plant& p = scene.prototypes[pi];
    const std::vector<std::vector<int>> groups = flower::organs_by_material(p);
    if (groups.empty()) continue;
    tinygltf::Mesh mesh;
    mesh.name = p.name;
    for (const std::vector<int>& g : groups) {
      core::TriangleMesh merged;
      for (int i : g) {
        core::TriangleMesh m = p.world_mesh(i);
        if (!m.has_uvs()) m.uvs.assign(m.positions.size(), core::Vec2(0.5, 0.5));
        if (!m.has_normals()) m.compute_normals();
        merged.append(m);
      }
      const flower::Material& mat = p.organs[static_cast<size_t>(g.front())].material;
      mesh.primitives.push_back(b.primitive(merged, b.material(mat), mat.normal_texture != nullptr));
    }
    model.meshes.push_back(mesh);
    proto_mesh[pi] = static_cast<int>(model.meshes.size()) - 1;
  }
  tinygltf::Scene gs;
  gs.name = scene.name;
  if (instancing) {
    add_instanced_nodes(model, b, scene, proto_mesh, gs);
  } else {
    add_instance_nodes(model, scene, proto_mesh, gs);
  }
  model.scenes.push_back(gs);
  return serialise(model, binary);
}

void write_scene_gltf(const flower::Scene& scene, const std::string& path, bool instancing) {
  core::write_file_atomic(path, scene_gltf_bytes(scene, binary_for(path), instancing));
}

void write_gltf(const flower::Plant& plant, const std::string& path) {
  GltfWriteOptions opt;
  opt.binary = binary_for(path);
  core::write_file_atomic(path, gltf_bytes(plant, opt));
}

}  // namespace anthesis::io
