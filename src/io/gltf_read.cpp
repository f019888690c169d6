/// glTF 2.0 / GLB reading: accessors bounds-checked, organs from named nodes.
#include "io/gltf.h"

#include <tiny_gltf.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <limits>
#include <map>
#include <optional>

#include "core/error.h"
#include "core/image.h"
#include "core/file_io.h"

namespace anthesis::io {

namespace {

using core::Vec2;
using core::Vec3;
using core::Vec4;

/// An accessor without a bufferView is zeros; more of them than this is no mesh.
constexpr size_t kMaxZeroElements = size_t{1} << 24;
// EXT_mesh_gpu_instancing: instances a node may hold (each becomes its organs' copies).
constexpr size_t kMaxInstances = 200000;
constexpr size_t kMaxInstancedVertices = size_t{1} << 27;

/// Reads accessor data with full bounds checks, converting to doubles.
class AccessorReader {
 public:
  AccessorReader(const tinygltf::Model& m, std::string what) : m_(m), what_(std::move(what)) {}

  std::vector<double> read(int index, int want_components, const char* role) const {
    if (index < 0 || index >= static_cast<int>(m_.accessors.size()))
      fail(std::string(role) + " accessor " + std::to_string(index) + " does not exist");
    const tinygltf::Accessor& a = m_.accessors[index];
    const int comps = tinygltf::GetNumComponentsInType(a.type);
    if (comps != want_components)
      fail(std::string(role) + " accessor " + std::to_string(index) + " has " + std::to_string(comps) +
           " components, expected " + std::to_string(want_components));
    if (a.sparse.isSparse) fail(std::string(role) + " accessor " + std::to_string(index) + " is sparse (not supported)");
    const int csize = tinygltf::GetComponentSizeInBytes(a.componentType);
    if (csize <= 0) fail(std::string(role) + " accessor has an unknown component type");
    // Every size is checked before anything is allocated, without overflow: a count is what
    // the file claims, and a claim of 10^11 elements must not become an allocation.
    const std::string name = std::string(role) + " accessor " + std::to_string(index);
    if (a.count == 0) return {};
    if (a.bufferView < 0) {  // all zeros, as the spec says; no real mesh holds millions of them
      if (a.count > kMaxZeroElements) fail(name + " claims " + std::to_string(a.count) + " elements without a bufferView");
      return std::vector<double>(a.count * comps, 0.0);
    }
    if (a.bufferView >= static_cast<int>(m_.bufferViews.size())) fail(std::string(role) + " accessor's bufferView does not exist");
    const tinygltf::BufferView& v = m_.bufferViews[a.bufferView];
    if (v.buffer < 0 || v.buffer >= static_cast<int>(m_.buffers.size())) fail("bufferView's buffer does not exist");
    const auto& buf = m_.buffers[v.buffer].data;
    const size_t elem = static_cast<size_t>(csize) * comps;
    const size_t stride = v.byteStride ? v.byteStride : elem;
    if (v.byteOffset > buf.size() || v.byteLength > buf.size() - v.byteOffset || a.byteOffset > v.byteLength ||
        elem > v.byteLength - a.byteOffset || stride < elem || (a.count - 1) > (v.byteLength - a.byteOffset - elem) / stride)
      fail(name + " (" + std::to_string(a.count) + " elements) reads past the end of its buffer");
    std::vector<double> out(a.count * comps, 0.0);
    const uint8_t* base = buf.data() + v.byteOffset + a.byteOffset;
    for (size_t i = 0; i < a.count; ++i)
      for (int k = 0; k < comps; ++k) {
        const uint8_t* p = base + i * stride + static_cast<size_t>(k) * csize;
        out[i * comps + k] = component(p, a.componentType, a.normalized);
      }
    for (double d : out)
      if (!std::isfinite(d)) fail(std::string(role) + " accessor " + std::to_string(index) + " holds a non-finite value");
    return out;
  }

  [[noreturn]] void fail(const std::string& msg) const { throw FormatError(what_ + ": " + msg); }

 private:
  static double component(const uint8_t* p, int type, bool normalized) {
    switch (type) {
      case TINYGLTF_COMPONENT_TYPE_FLOAT: {
        float f;
        std::memcpy(&f, p, 4);
        return f;
      }
      case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE: return normalized ? p[0] / 255.0 : p[0];
      case TINYGLTF_COMPONENT_TYPE_BYTE: {
        const double x = static_cast<int8_t>(p[0]);
        return normalized ? std::max(x / 127.0, -1.0) : x;
      }
      case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT: {
        uint16_t s;
        std::memcpy(&s, p, 2);
        return normalized ? s / 65535.0 : s;
      }
      case TINYGLTF_COMPONENT_TYPE_SHORT: {
        int16_t s;
        std::memcpy(&s, p, 2);
        return normalized ? std::max(s / 32767.0, -1.0) : s;
      }
      case TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT: {
        uint32_t u;
        std::memcpy(&u, p, 4);
        return u;
      }
      default: return 0.0;
    }
  }
  const tinygltf::Model& m_;
  std::string what_;
};

core::Mat4 node_matrix(const tinygltf::Node& n) {
  core::Mat4 m = core::Mat4::Identity();
  if (n.matrix.size() == 16) {
    for (int c = 0; c < 4; ++c)
      for (int r = 0; r < 4; ++r) m(r, c) = n.matrix[c * 4 + r];
    return m;
  }
  core::Transform t;
  if (n.translation.size() == 3) t.translation = Vec3(n.translation[0], n.translation[1], n.translation[2]);
  if (n.rotation.size() == 4) t.rotation = core::Quat(n.rotation[3], n.rotation[0], n.rotation[1], n.rotation[2]).normalized();
  if (n.scale.size() == 3) t.scale = Vec3(n.scale[0], n.scale[1], n.scale[2]);
  return t.matrix();
}

struct GltfImporter {
  const tinygltf::Model& model;
  AccessorReader reader;
  flower::Plant plant;
  std::map<int, std::shared_ptr<const core::Image>> images;
  std::map<int, int> node_organ;  ///< node -> the organ its transform is
  int depth_limit = 64;

  /// The file's animations whose channels target organs, on the first sampler's times (other
  /// samplers' keys interpolated onto them; cubic splines by their values).
  void read_animations() {
    for (const tinygltf::Animation& ga : model.animations) {
      if (ga.samplers.empty() || ga.channels.empty()) continue;
      flower::Animation a;
      a.name = ga.name;
      const auto times = reader.read(ga.samplers.front().input, 1, "animation input");
      if (times.empty()) continue;
      for (size_t k = 1; k < times.size(); ++k)
        if (!(times[k] > times[k - 1])) reader.fail("animation '" + ga.name + "' has times that do not increase");
      a.times = times;
      for (const tinygltf::AnimationChannel& gc : ga.channels) {
        const auto it = node_organ.find(gc.target_node);
        if (it == node_organ.end() || gc.sampler < 0 || gc.sampler >= static_cast<int>(ga.samplers.size())) continue;
        flower::AnimationChannel c;
        c.organ = it->second;
        const std::string& path = gc.target_path;
        int width = 0;
        if (path == "translation") c.path = flower::AnimationChannel::Path::Translation, width = 3;
        else if (path == "rotation") c.path = flower::AnimationChannel::Path::Rotation, width = 4;
        else if (path == "scale") c.path = flower::AnimationChannel::Path::Scale, width = 3;
        else if (path == "weights") c.path = flower::AnimationChannel::Path::Weights,
                                    width = static_cast<int>(plant.organs[static_cast<size_t>(c.organ)].morph_targets.size());
        if (width == 0) continue;
        const tinygltf::AnimationSampler& gs = ga.samplers[static_cast<size_t>(gc.sampler)];
        const auto in = gs.input == ga.samplers.front().input ? times : reader.read(gs.input, 1, "animation input");
        const int comps = tinygltf::GetNumComponentsInType(model.accessors.at(static_cast<size_t>(gs.output)).type);
        auto out = reader.read(gs.output, comps, "animation output");
        const size_t per = gs.interpolation == "CUBICSPLINE" ? 3 : 1;  // in-tangent, value, out-tangent
        if (in.empty() || out.size() != in.size() * per * static_cast<size_t>(width)) continue;
        auto value = [&](size_t k, int j) { return out[(k * per + (per == 3 ? 1 : 0)) * static_cast<size_t>(width) + static_cast<size_t>(j)]; };
        for (const double t : a.times) {  // onto the shared times, linearly (normalised for rotations)
          const size_t hi = std::min(in.size() - 1, static_cast<size_t>(std::upper_bound(in.begin(), in.end(), t) - in.begin()));
          const size_t lo = hi == 0 ? 0 : hi - 1;
          const double span = in[hi] - in[lo];
          const double f = gs.interpolation == "STEP" || !(span > 0.0) ? (t >= in[hi] ? 1.0 : 0.0) : std::clamp((t - in[lo]) / span, 0.0, 1.0);
          std::vector<double> v(static_cast<size_t>(width));
          for (int j = 0; j < width; ++j) v[static_cast<size_t>(j)] = (1.0 - f) * value(lo, j) + f * value(hi, j);
          if (width == 4 && c.path == flower::AnimationChannel::Path::Rotation) {
            double norm = 0.0;
            for (double x : v) norm += x * x;
            norm = std::sqrt(norm);
            if (norm > 0.0)
              for (double& x : v) x /= norm;
          }
          c.values.insert(c.values.end(), v.begin(), v.end());
        }
        a.channels.push_back(std::move(c));
      }
      if (!a.channels.empty()) plant.animations.push_back(std::move(a));
    }
  }

  /// The triangle primitives of a mesh, each with its material and morph targets.
  struct Primitive {
    core::TriangleMesh first;
    flower::Material second;
    std::vector<flower::MorphTarget> targets;
  };
  std::vector<Primitive> primitives(int index) {
    std::vector<Primitive> out;
    const tinygltf::Mesh& gm = model.meshes[index];
    for (const tinygltf::Primitive& p : gm.primitives) {
      if (p.mode != TINYGLTF_MODE_TRIANGLES && p.mode != -1) continue;  // points and lines are not surfaces
      auto pos_it = p.attributes.find("POSITION");
      if (pos_it == p.attributes.end()) reader.fail("mesh " + std::to_string(index) + " has a primitive without POSITION");
      core::TriangleMesh m;
      const auto pos = reader.read(pos_it->second, 3, "POSITION");
      const size_t n = pos.size() / 3;
      for (size_t i = 0; i < n; ++i) m.positions.emplace_back(pos[3 * i], pos[3 * i + 1], pos[3 * i + 2]);
      if (auto it = p.attributes.find("NORMAL"); it != p.attributes.end()) {
        const auto nr = reader.read(it->second, 3, "NORMAL");
        if (nr.size() == pos.size())
          for (size_t i = 0; i < n; ++i) m.normals.emplace_back(nr[3 * i], nr[3 * i + 1], nr[3 * i + 2]);
      }
      if (auto it = p.attributes.find("TEXCOORD_0"); it != p.attributes.end()) {
        const auto uv = reader.read(it->second, 2, "TEXCOORD_0");
        if (uv.size() == 2 * n)
          for (size_t i = 0; i < n; ++i) m.uvs.emplace_back(uv[2 * i], uv[2 * i + 1]);
      }
      if (auto it = p.attributes.find("COLOR_0"); it != p.attributes.end()) {
        const int comps = tinygltf::GetNumComponentsInType(model.accessors.at(it->second).type);
        const auto c = reader.read(it->second, comps == 3 ? 3 : 4, "COLOR_0");
        if (c.size() == static_cast<size_t>(comps) * n)
          for (size_t i = 0; i < n; ++i)
            m.colors.emplace_back(c[comps * i], c[comps * i + 1], c[comps * i + 2], comps == 4 ? c[4 * i + 3] : 1.0);
      }
      std::vector<double> idx;
      if (p.indices >= 0) {
        idx = reader.read(p.indices, 1, "indices");
      } else {
        for (size_t i = 0; i < n; ++i) idx.push_back(static_cast<double>(i));
      }
      if (idx.size() % 3) reader.fail("mesh " + std::to_string(index) + " has an index count that is not a multiple of 3");
      for (size_t i = 0; i < idx.size(); i += 3) {
        core::Triangle t;
        for (int k = 0; k < 3; ++k) {
          if (idx[i + k] < 0 || idx[i + k] >= static_cast<double>(n))
            reader.fail("mesh " + std::to_string(index) + " has vertex index " + std::to_string(static_cast<long long>(idx[i + k])) +
                        " outside [0, " + std::to_string(n) + ")");
          t[k] = static_cast<int>(idx[i + k]);
        }
        m.triangles.push_back(t);
      }
      flower::Material material;
      if (p.material >= 0 && p.material < static_cast<int>(model.materials.size())) material = read_material(model.materials[p.material]);
      std::vector<flower::MorphTarget> targets;
      for (size_t ti = 0; ti < p.targets.size(); ++ti) {
        flower::MorphTarget t;
        t.name = ti < gm.extras.Get("targetNames").ArrayLen() ? gm.extras.Get("targetNames").Get(static_cast<int>(ti)).Get<std::string>()
                                                                : "target." + std::to_string(ti);
        const auto& attrs = p.targets[ti];
        if (auto it = attrs.find("POSITION"); it != attrs.end()) {
          const auto d = reader.read(it->second, 3, "morph POSITION");
          if (d.size() != pos.size()) reader.fail("mesh " + std::to_string(index) + " has a morph target of another vertex count");
          for (size_t i = 0; i < n; ++i) t.positions.emplace_back(d[3 * i], d[3 * i + 1], d[3 * i + 2]);
        } else {
          t.positions.assign(n, Vec3::Zero());
        }
        if (auto it = attrs.find("NORMAL"); it != attrs.end() && m.has_normals()) {
          const auto d = reader.read(it->second, 3, "morph NORMAL");
          if (d.size() == pos.size())
            for (size_t i = 0; i < n; ++i) t.normals.emplace_back(d[3 * i], d[3 * i + 1], d[3 * i + 2]);
        }
        targets.push_back(std::move(t));
      }
      out.push_back({std::move(m), material, std::move(targets)});
    }
    return out;
  }

  flower::Material read_material(const tinygltf::Material& gm) {
    flower::Material m;
    const auto& f = gm.pbrMetallicRoughness.baseColorFactor;
    if (f.size() == 4) m.base_color = Vec4(f[0], f[1], f[2], f[3]);
    m.metallic = gm.pbrMetallicRoughness.metallicFactor;
    m.roughness = gm.pbrMetallicRoughness.roughnessFactor;
    m.double_sided = gm.doubleSided;
    const int ti = gm.pbrMetallicRoughness.baseColorTexture.index;
    if (ti >= 0 && ti < static_cast<int>(model.textures.size())) {
      const int src = model.textures[ti].source;
      if (src >= 0 && src < static_cast<int>(model.images.size())) m.texture = image(src);
    }
    const int ni = gm.normalTexture.index;
    if (ni >= 0 && ni < static_cast<int>(model.textures.size())) {
      const int src = model.textures[ni].source;
      if (src >= 0 && src < static_cast<int>(model.images.size())) m.normal_texture = image(src);
    }
    if (gm.alphaMode == "MASK") m.alpha_cutoff = std::isfinite(gm.alphaCutoff) ? std::clamp(gm.alphaCutoff, 1e-6, 1.0) : 0.5;
    return m;
  }

  std::shared_ptr<const core::Image> image(int src) {
    if (auto it = images.find(src); it != images.end()) return it->second;
    const tinygltf::Image& gi = model.images[src];
    std::shared_ptr<const core::Image> out;
    if (gi.width > 0 && gi.height > 0 && gi.bits == 8 && (gi.component == 3 || gi.component == 4) &&
        gi.image.size() == static_cast<size_t>(gi.width) * gi.height * gi.component) {
      core::Image img;
      img.width = gi.width;
      img.height = gi.height;
      img.rgba.resize(static_cast<size_t>(gi.width) * gi.height * 4, 255);
      for (size_t i = 0; i < static_cast<size_t>(gi.width) * gi.height; ++i)
        for (int k = 0; k < gi.component; ++k) img.rgba[i * 4 + k] = gi.image[i * gi.component + k];
      out = std::make_shared<const core::Image>(std::move(img));
    }
    images[src] = out;
    return out;
  }

  // The organs of node n's mesh (one a primitive) at `local`, under parent_organ; returns the
  // organ the node's children hang from. `animated`: an animation of the node may move it.
  int add_mesh(const tinygltf::Node& n, int node_index, int parent_organ, const core::Mat4& local, bool animated) {
    int organ_index = parent_organ;
    if (n.mesh >= static_cast<int>(model.meshes.size())) reader.fail("node '" + n.name + "' uses a mesh that does not exist");
    auto prims = primitives(n.mesh);
    if (prims.empty()) prims.emplace_back();
    const std::string prefix = n.name.substr(0, n.name.find('.'));
    auto kind = flower::organ_kind_from_name(prefix);
    if (!kind && n.extras.IsObject() && n.extras.Has("anthesis")) {
      const auto& ex = n.extras.Get("anthesis");
      if (ex.Has("kind") && ex.Get("kind").IsString()) kind = flower::organ_kind_from_name(ex.Get("kind").Get<std::string>());
    }
    if (!kind) kind = flower::organ_kind_guess(n.name);  // a foreign file's "Leaf.003", "stalk"
    // One organ a primitive: the first takes the node, the others (other materials) are its
    // children with no transform of their own.
    flower::Attributes attrs;
    if (n.extras.IsObject() && n.extras.Has("anthesis") && n.extras.Get("anthesis").Has("attributes")) {
      const tinygltf::Value& av = n.extras.Get("anthesis").Get("attributes");
      for (const std::string& key : av.Keys()) {
        const tinygltf::Value& v = av.Get(key);
        if (v.IsBool()) attrs[key] = v.Get<bool>();
        else if (v.IsNumber()) attrs[key] = v.GetNumberAsDouble();
        else if (v.IsString()) attrs[key] = v.Get<std::string>();
        else if (v.IsArray()) {
          std::vector<double> d;
          for (size_t i = 0; i < v.ArrayLen(); ++i)
            if (v.Get(static_cast<int>(i)).IsNumber()) d.push_back(v.Get(static_cast<int>(i)).GetNumberAsDouble());
          attrs[key] = d;
        }
      }
    }
    std::optional<core::Polyline> skeleton;
    if (n.extras.IsObject() && n.extras.Has("anthesis") && n.extras.Get("anthesis").Has("skeleton")) {
      const tinygltf::Value& sv = n.extras.Get("anthesis").Get("skeleton");
      core::Polyline pl;
      if (sv.IsArray() && sv.ArrayLen() % 3 == 0)
        for (size_t i = 0; i + 2 < sv.ArrayLen(); i += 3) {
          Vec3 q;
          for (int k = 0; k < 3; ++k) {
            const tinygltf::Value& c = sv.Get(static_cast<int>(i) + k);
            q[k] = c.IsNumber() ? c.GetNumberAsDouble() : std::numeric_limits<double>::quiet_NaN();
          }
          if (!q.allFinite()) reader.fail("node '" + n.name + "': the skeleton has a value that is not a number");
          pl.points.push_back(q);
        }
      if (!pl.points.empty()) skeleton = std::move(pl);
    }
    bool baked = false;
    for (size_t pi = 0; pi < prims.size(); ++pi) {
      flower::Organ o;
      if (pi == 0) o.attributes = attrs;
      if (pi == 0) o.skeleton = skeleton;
      o.mesh = std::move(prims[pi].first);
      o.material = prims[pi].second;
      o.morph_targets = std::move(prims[pi].targets);
      if (!o.morph_targets.empty()) {
        const std::vector<double>& w = !n.weights.empty() ? n.weights : model.meshes[n.mesh].weights;
        o.morph_weights.assign(o.morph_targets.size(), 0.0);
        for (size_t k = 0; k < w.size() && k < o.morph_weights.size(); ++k) o.morph_weights[k] = w[k];
      }
      o.kind = kind.value_or(flower::OrganKind::Other);
      if (!n.name.empty() && !kind) o.attributes["source_name"] = n.name;
      if (pi == 0) {
        o.parent = parent_organ;
        try {
          o.local = core::Transform::from_matrix(local);
        } catch (const InputError&) {  // shear or mirror chains: bake into the vertices
          o.mesh.transform(local);
          if (o.skeleton)
            for (Vec3& q : o.skeleton->points) q = (local * q.homogeneous()).head<3>();
          o.local = core::Transform();
          baked = true;
        }
      } else {
        o.parent = organ_index;
        if (baked) o.mesh.transform(local);
      }
      if (o.mesh.has_normals())
        for (Vec3& v : o.mesh.normals) v = v.norm() > 0 ? Vec3(v.normalized()) : Vec3(Vec3::UnitY());
      const int added = plant.add(std::move(o));
      if (pi == 0) organ_index = added;
      // An animation of this node moves this organ, when nothing above it was folded in.
      if (pi == 0 && !baked && animated) node_organ[node_index] = added;
    }
    return organ_index;
  }

  // EXT_mesh_gpu_instancing: each instance's transform (TRANSLATION, ROTATION, SCALE, each
  // optional), applied before the node's; empty when the node has none.
  std::vector<core::Mat4> instances(const tinygltf::Node& n) {
    std::vector<core::Mat4> out;
    const auto it = n.extensions.find("EXT_mesh_gpu_instancing");
    if (it == n.extensions.end() || !it->second.IsObject() || !it->second.Has("attributes")) return out;
    const tinygltf::Value& at = it->second.Get("attributes");
    std::vector<double> t, r, sc;
    size_t count = 0;
    bool any = false;
    auto take = [&](const char* name, int comps, std::vector<double>& v) {
      if (!at.Has(name) || !at.Get(name).IsInt()) return;
      v = reader.read(at.Get(name).Get<int>(), comps, name);
      const size_t c = v.size() / static_cast<size_t>(comps);
      if (any && c != count) reader.fail("node '" + n.name + "': instance attributes of different counts");
      count = c;
      any = true;
    };
    take("TRANSLATION", 3, t);
    take("ROTATION", 4, r);
    take("SCALE", 3, sc);
    if (count > kMaxInstances) reader.fail("node '" + n.name + "' has " + std::to_string(count) + " instances (at most " + std::to_string(kMaxInstances) + ")");
    for (size_t i = 0; i < count; ++i) {
      core::Transform x;
      if (!t.empty()) x.translation = Vec3(t[3 * i], t[3 * i + 1], t[3 * i + 2]);
      if (!r.empty()) {
        const core::Quat q(r[4 * i + 3], r[4 * i], r[4 * i + 1], r[4 * i + 2]);
        // The extension asks for unit quaternions; one far from unit (zero, NaN) turns nothing.
        if (!(std::abs(q.norm() - 1.0) < 0.01))
          reader.fail("node '" + n.name + "': instance " + std::to_string(i) + "'s ROTATION is not a unit quaternion (length " +
                      std::to_string(q.norm()) + ")");
        x.rotation = q.normalized();
      }
      if (!sc.empty()) x.scale = Vec3(sc[3 * i], sc[3 * i + 1], sc[3 * i + 2]);
      out.push_back(x.matrix());
    }
    return out;
  }

  void visit(int node_index, int parent_organ, const core::Mat4& pending, int depth) {
    if (depth > depth_limit) reader.fail("node hierarchy is deeper than " + std::to_string(depth_limit) + " (a cycle?)");
    if (node_index < 0 || node_index >= static_cast<int>(model.nodes.size()))
      reader.fail("node " + std::to_string(node_index) + " does not exist");
    const tinygltf::Node& n = model.nodes[node_index];
    const core::Mat4 local = pending * node_matrix(n);
    if (!local.allFinite()) reader.fail("node '" + n.name + "' has a non-finite transform");
    int organ_index = parent_organ;
    core::Mat4 child_pending = local;
    if (n.mesh >= 0) {
      const std::vector<core::Mat4> each = instances(n);
      if (each.empty()) {
        organ_index = add_mesh(n, node_index, parent_organ, local, pending.isIdentity());
      } else {
        // The mesh once an instance; the node's children are not instanced. The copies' vertices
        // are bounded, so a small file cannot ask for unbounded memory.
        if (n.mesh < static_cast<int>(model.meshes.size())) {
          size_t vertices = 0;
          for (const tinygltf::Primitive& p : model.meshes[static_cast<size_t>(n.mesh)].primitives) {
            const auto pos = p.attributes.find("POSITION");
            if (pos != p.attributes.end() && pos->second >= 0 && pos->second < static_cast<int>(model.accessors.size()))
              vertices += model.accessors[static_cast<size_t>(pos->second)].count;
          }
          if (vertices * each.size() > kMaxInstancedVertices)
            reader.fail("node '" + n.name + "': " + std::to_string(each.size()) + " instances of " + std::to_string(vertices) +
                        " vertices are more than " + std::to_string(kMaxInstancedVertices) + " vertices in all");
        }
        for (const core::Mat4& m : each) add_mesh(n, node_index, parent_organ, local * m, false);
      }
      child_pending = core::Mat4::Identity();
    }
    for (int c : n.children) visit(c, organ_index, child_pending, depth + 1);
  }
};

// Textures decoded by core::decode_image, which checks the size a header claims before it
// allocates (tinygltf's own stb call would allocate whatever a few bytes of PNG claim).
bool load_texture(tinygltf::Image* image, const int index, std::string* err, std::string*, int, int, const unsigned char* bytes,
                  int size, void*) {
  try {
    const core::Image img = core::decode_image(std::vector<uint8_t>(bytes, bytes + size), "image " + std::to_string(index));
    image->width = img.width;
    image->height = img.height;
    image->component = 4;
    image->bits = 8;
    image->pixel_type = TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE;
    image->image = img.rgba;
    return true;
  } catch (const FormatError& e) {
    if (err) *err += e.what();
    return false;
  }
}

}  // namespace

flower::Plant gltf_from_bytes(const std::vector<uint8_t>& bytes, const std::string& what, const std::string& base_dir) {
  if (bytes.size() < 4) throw FormatError(what + ": file is too short to be glTF");
  tinygltf::TinyGLTF loader;
  loader.SetImageLoader(load_texture, nullptr);
  tinygltf::Model model;
  std::string err, warn;
  bool ok;
  if (std::memcmp(bytes.data(), "glTF", 4) == 0) {
    ok = loader.LoadBinaryFromMemory(&model, &err, &warn, bytes.data(), static_cast<unsigned>(bytes.size()), base_dir);
  } else {
    const std::string text(bytes.begin(), bytes.end());
    ok = loader.LoadASCIIFromString(&model, &err, &warn, text.c_str(), static_cast<unsigned>(text.size()), base_dir);
  }
  if (!ok) {
    while (!err.empty() && (err.back() == '\n' || err.back() == ' ')) err.pop_back();
    for (char& c : err)
      if (c == '\n') c = ' ';
    throw FormatError(what + ": not a valid glTF file (" + (err.empty() ? std::string("unknown error") : err) + ")");
  }
  GltfImporter imp{model, AccessorReader(model, what), {}, {}, {}};
  std::vector<int> roots;
  const int scene = model.defaultScene >= 0 ? model.defaultScene : 0;
  if (scene < static_cast<int>(model.scenes.size())) {
    roots = model.scenes[scene].nodes;
  } else {  // no scene: every node that is nobody's child
    std::vector<bool> child(model.nodes.size(), false);
    for (const auto& n : model.nodes)
      for (int c : n.children)
        if (c >= 0 && c < static_cast<int>(child.size())) child[c] = true;
    for (size_t i = 0; i < child.size(); ++i)
      if (!child[i]) roots.push_back(static_cast<int>(i));
  }
  for (int r : roots) imp.visit(r, -1, core::Mat4::Identity(), 0);
  imp.read_animations();
  if (scene < static_cast<int>(model.scenes.size()) && !model.scenes[scene].name.empty())
    imp.plant.name = model.scenes[scene].name;
  imp.plant.check();
  return std::move(imp.plant);
}

flower::Plant read_gltf(const std::string& path) {
  const std::string dir = std::filesystem::path(path).parent_path().string();
  return gltf_from_bytes(core::read_file(path), path, dir.empty() ? "." : dir);
}

}  // namespace anthesis::io
