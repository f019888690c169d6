#include "flower/plant_json.h"

#include <cmath>
#include <map>
#include <nlohmann/json.hpp>

#include "core/base64.h"
#include "core/error.h"
#include "core/json_reader.h"
#include "core/file_io.h"

namespace anthesis::flower {

using nlohmann::json;

namespace {

template <int N, typename V>
json flat(const std::vector<V>& v) {
  json a = json::array();
  a.get_ref<json::array_t&>().reserve(v.size() * N);
  for (const V& x : v)
    for (int k = 0; k < N; ++k) a.push_back(x[k]);
  return a;
}

json vec(const Eigen::VectorXd& v) {
  json a = json::array();
  for (Eigen::Index i = 0; i < v.size(); ++i) a.push_back(v[i]);
  return a;
}

json attribute_json(const AttributeValue& v) {
  return std::visit([](const auto& x) -> json { return json(x); }, v);
}

/// Reading context: names the JSON path in every error.
struct Reader {
  std::string what;

  [[noreturn]] void fail(const std::string& path, const std::string& msg) const {
    throw FormatError(what + ": " + path + " " + msg);
  }
  const json& member(const json& obj, const char* key, const std::string& path) const {
    if (!obj.is_object()) fail(path, "is not an object");
    auto it = obj.find(key);
    if (it == obj.end()) fail(path + "." + key, "is missing");
    return *it;
  }
  double number(const json& j, const std::string& path) const {
    if (!j.is_number()) fail(path, "is not a number");
    const double d = j.get<double>();
    if (!std::isfinite(d)) fail(path, "is not finite");
    return d;
  }
  template <int N>
  Eigen::Matrix<double, N, 1> fixed(const json& j, const std::string& path) const {
    if (!j.is_array() || j.size() != N) fail(path, "is not an array of " + std::to_string(N) + " numbers");
    Eigen::Matrix<double, N, 1> v;
    for (int k = 0; k < N; ++k) v[k] = number(j[k], path + "[" + std::to_string(k) + "]");
    return v;
  }
  template <int N, typename V>
  std::vector<V> flat_array(const json& j, const std::string& path) const {
    if (!j.is_array()) fail(path, "is not an array");
    if (j.size() % N != 0) fail(path, "has " + std::to_string(j.size()) + " numbers, not a multiple of " + std::to_string(N));
    std::vector<V> out(j.size() / N);
    for (size_t i = 0; i < j.size(); ++i) out[i / N][i % N] = number(j[i], path + "[" + std::to_string(i) + "]");
    return out;
  }
};

core::TriangleMesh read_mesh(const Reader& r, const json& j, const std::string& path) {
  core::TriangleMesh m;
  m.positions = r.flat_array<3, core::Vec3>(r.member(j, "positions", path), path + ".positions");
  if (j.contains("normals")) m.normals = r.flat_array<3, core::Vec3>(j["normals"], path + ".normals");
  if (j.contains("uvs")) m.uvs = r.flat_array<2, core::Vec2>(j["uvs"], path + ".uvs");
  if (j.contains("colors")) m.colors = r.flat_array<4, core::Vec4>(j["colors"], path + ".colors");
  const json& t = r.member(j, "triangles", path);
  const std::string tp = path + ".triangles";
  if (!t.is_array() || t.size() % 3 != 0) r.fail(tp, "is not an array of index triples");
  const size_t n = m.positions.size();
  m.triangles.resize(t.size() / 3);
  for (size_t i = 0; i < t.size(); ++i) {
    const std::string ip = tp + "[" + std::to_string(i) + "]";
    if (!t[i].is_number_integer()) r.fail(ip, "is not an integer");
    const long long v = t[i].get<long long>();
    if (v < 0 || static_cast<size_t>(v) >= n)
      r.fail(ip, "= " + std::to_string(v) + " is out of range [0, " + std::to_string(n) + ")");
    m.triangles[i / 3][i % 3] = static_cast<int>(v);
  }
  auto check_size = [&](size_t got, const char* name) {
    if (got != 0 && got != n)
      r.fail(path + "." + name, "has " + std::to_string(got) + " entries for " + std::to_string(n) + " positions");
  };
  check_size(m.normals.size(), "normals");
  check_size(m.uvs.size(), "uvs");
  check_size(m.colors.size(), "colors");
  return m;
}

AttributeValue read_attribute(const Reader& r, const json& j, const std::string& path) {
  if (j.is_boolean()) return j.get<bool>();
  if (j.is_number()) return r.number(j, path);
  if (j.is_string()) return j.get<std::string>();
  if (j.is_array()) {
    std::vector<double> v;
    for (size_t i = 0; i < j.size(); ++i) v.push_back(r.number(j[i], path + "[" + std::to_string(i) + "]"));
    return v;
  }
  r.fail(path, "is not a boolean, number, string or array of numbers");
}

}  // namespace

std::string plant_to_json(const Plant& plant, bool pretty) {
  json root;
  root["format"] = "anthesis.plant";
  root["schema_version"] = kPlantSchemaVersion;
  root["name"] = plant.name;
  std::map<const core::Image*, std::string> texture_ids;
  json textures = json::object();
  json organs = json::array();
  for (const Organ& o : plant.organs) {
    json jo;
    jo["kind"] = std::string(organ_kind_name(o.kind));
    jo["parent"] = o.parent;
    jo["transform"] = {{"translation", vec(o.local.translation)},
                       {"rotation", vec(o.local.rotation.coeffs())},  // x, y, z, w as glTF
                       {"scale", vec(o.local.scale)}};
    json mat = {{"base_color", vec(o.material.base_color)},
                {"metallic", o.material.metallic},
                {"roughness", o.material.roughness},
                {"double_sided", o.material.double_sided}};
    auto texture_id = [&](const std::shared_ptr<const core::Image>& tex) {
      auto [it, inserted] = texture_ids.try_emplace(tex.get(), "tex" + std::to_string(texture_ids.size()));
      if (inserted)
        textures[it->second] = {{"width", tex->width}, {"height", tex->height},
                                {"png_base64", core::base64_encode(core::encode_png(*tex))}};
      return it->second;
    };
    if (o.material.texture) mat["texture"] = texture_id(o.material.texture);
    if (o.material.normal_texture) mat["normal_texture"] = texture_id(o.material.normal_texture);
    if (o.material.alpha_cutoff > 0.0) mat["alpha_cutoff"] = o.material.alpha_cutoff;
    jo["material"] = mat;
    if (o.skeleton) jo["skeleton"] = {{"points", flat<3>(o.skeleton->points)}, {"closed", o.skeleton->closed}};
    json attrs = json::object();
    for (const auto& [k, v] : o.attributes) attrs[k] = attribute_json(v);
    jo["attributes"] = attrs;
    json mesh;
    mesh["positions"] = flat<3>(o.mesh.positions);
    if (o.mesh.has_normals()) mesh["normals"] = flat<3>(o.mesh.normals);
    if (o.mesh.has_uvs()) mesh["uvs"] = flat<2>(o.mesh.uvs);
    if (o.mesh.has_colors()) mesh["colors"] = flat<4>(o.mesh.colors);
    mesh["triangles"] = flat<3>(o.mesh.triangles);
    jo["mesh"] = mesh;
    if (!o.morph_targets.empty()) {
      json targets = json::array();
      for (const MorphTarget& t : o.morph_targets) {
        json jt = {{"name", t.name}, {"positions", flat<3>(t.positions)}};
        if (!t.normals.empty()) jt["normals"] = flat<3>(t.normals);
        targets.push_back(jt);
      }
      jo["morph_targets"] = targets;
      jo["morph_weights"] = o.morph_weights;
    }
    organs.push_back(std::move(jo));
  }
  root["organs"] = organs;
  root["textures"] = textures;
  json flowers = json::array();
  for (const FlowerUnit& f : plant.inflorescence.flowers) flowers.push_back({{"name", f.name}, {"root", f.root}});
  root["inflorescence"] = {{"type", plant.inflorescence.type}, {"flowers", flowers}};
  json animations = json::array();
  static const char* paths[] = {"translation", "rotation", "scale", "weights"};
  for (const Animation& a : plant.animations) {
    json channels = json::array();
    for (const AnimationChannel& c : a.channels)
      channels.push_back({{"organ", c.organ}, {"path", paths[static_cast<int>(c.path)]}, {"values", c.values}});
    animations.push_back({{"name", a.name}, {"times", a.times}, {"channels", channels}});
  }
  if (!animations.empty()) root["animations"] = animations;
  return root.dump(pretty ? 1 : -1);
}

namespace {

using Textures = std::map<std::string, std::shared_ptr<const core::Image>>;

Textures read_textures(const Reader& r, const json& root) {
  Textures textures;
  if (root.contains("textures")) {
    const json& t = root["textures"];
    if (!t.is_object()) r.fail("textures", "is not an object");
    for (const auto& [id, tj] : t.items()) {
      const std::string path = "textures." + id;
      const json& data = r.member(tj, "png_base64", path);
      if (!data.is_string()) r.fail(path + ".png_base64", "is not a string");
      std::vector<uint8_t> bytes;
      try {
        bytes = core::base64_decode(data.get<std::string>());
      } catch (const FormatError& e) {
        r.fail(path + ".png_base64", std::string("is not valid: ") + e.what());
      }
      textures[id] = std::make_shared<const core::Image>(core::decode_image(bytes, r.what + ": " + path));
    }
  }
  return textures;
}

Organ read_organ(const Reader& r, const json& jo, size_t i, const Textures& textures) {
  const std::string p = "organs[" + std::to_string(i) + "]";
  Organ o;
  const json& kind = r.member(jo, "kind", p);
  if (!kind.is_string()) r.fail(p + ".kind", "is not a string");
  const auto k = organ_kind_from_name(kind.get<std::string>());
  if (!k) r.fail(p + ".kind", "= \"" + kind.get<std::string>() + "\" is not an organ kind");
  o.kind = *k;
  const json& parent = r.member(jo, "parent", p);
  if (!parent.is_number_integer()) r.fail(p + ".parent", "is not an integer");
  const long long par = parent.get<long long>();
  if (par < -1 || par >= static_cast<long long>(i))
    r.fail(p + ".parent", "= " + std::to_string(par) + " is not -1 or an earlier organ");
  o.parent = static_cast<int>(par);
  if (jo.contains("transform")) {
    const json& t = jo["transform"];
    const std::string tp = p + ".transform";
    if (t.contains("translation")) o.local.translation = r.fixed<3>(t["translation"], tp + ".translation");
    if (t.contains("rotation")) {
      const core::Vec4 q = r.fixed<4>(t["rotation"], tp + ".rotation");
      if (q.norm() < 1e-9) r.fail(tp + ".rotation", "is a zero quaternion");
      o.local.rotation = core::Quat(q[3], q[0], q[1], q[2]);
      // Keep a unit quaternion bit for bit; normalise only what is not one.
      if (std::abs(q.norm() - 1.0) > 1e-12) o.local.rotation.normalize();
    }
    if (t.contains("scale")) o.local.scale = r.fixed<3>(t["scale"], tp + ".scale");
    if (o.local.scale.cwiseAbs().minCoeff() <= 0.0) r.fail(tp + ".scale", "has a zero component");
  }
  if (jo.contains("material")) {
    const json& m = jo["material"];
    const std::string mp = p + ".material";
    if (m.contains("base_color")) o.material.base_color = r.fixed<4>(m["base_color"], mp + ".base_color");
    if (m.contains("metallic")) o.material.metallic = r.number(m["metallic"], mp + ".metallic");
    if (m.contains("roughness")) o.material.roughness = r.number(m["roughness"], mp + ".roughness");
    if (m.contains("double_sided")) {
      if (!m["double_sided"].is_boolean()) r.fail(mp + ".double_sided", "is not a boolean");
      o.material.double_sided = m["double_sided"].get<bool>();
    }
    auto texture = [&](const char* key) {
      const std::string kp = mp + "." + key;
      if (!m[key].is_string()) r.fail(kp, "is not a string");
      auto it = textures.find(m[key].get<std::string>());
      if (it == textures.end()) r.fail(kp, "= \"" + m[key].get<std::string>() + "\" names no texture");
      return it->second;
    };
    if (m.contains("texture")) o.material.texture = texture("texture");
    if (m.contains("normal_texture")) o.material.normal_texture = texture("normal_texture");
    if (m.contains("alpha_cutoff")) {
      o.material.alpha_cutoff = r.number(m["alpha_cutoff"], mp + ".alpha_cutoff");
      if (!(o.material.alpha_cutoff >= 0.0 && o.material.alpha_cutoff <= 1.0)) r.fail(mp + ".alpha_cutoff", "is not in [0, 1]");
    }
  }
  if (jo.contains("skeleton")) {
    core::Polyline s;
    s.points = r.flat_array<3, core::Vec3>(r.member(jo["skeleton"], "points", p + ".skeleton"), p + ".skeleton.points");
    if (jo["skeleton"].contains("closed")) s.closed = jo["skeleton"]["closed"].is_boolean() && jo["skeleton"]["closed"].get<bool>();
    o.skeleton = std::move(s);
  }
  if (jo.contains("attributes")) {
    if (!jo["attributes"].is_object()) r.fail(p + ".attributes", "is not an object");
    for (const auto& [key, v] : jo["attributes"].items())
      o.attributes[key] = read_attribute(r, v, p + ".attributes." + key);
  }
  o.mesh = read_mesh(r, r.member(jo, "mesh", p), p + ".mesh");
  if (jo.contains("morph_targets")) {
    const json& mts = jo["morph_targets"];
    if (!mts.is_array()) r.fail(p + ".morph_targets", "is not an array");
    for (size_t t = 0; t < mts.size(); ++t) {
      const std::string tp = p + ".morph_targets[" + std::to_string(t) + "]";
      MorphTarget mt;
      if (mts[t].contains("name") && mts[t]["name"].is_string()) mt.name = mts[t]["name"].get<std::string>();
      mt.positions = r.flat_array<3, core::Vec3>(r.member(mts[t], "positions", tp), tp + ".positions");
      if (mts[t].contains("normals")) mt.normals = r.flat_array<3, core::Vec3>(mts[t]["normals"], tp + ".normals");
      if (mt.positions.size() != o.mesh.positions.size()) r.fail(tp + ".positions", "does not have one offset a vertex");
      if (!mt.normals.empty() && mt.normals.size() != o.mesh.positions.size()) r.fail(tp + ".normals", "does not have one offset a vertex");
      o.morph_targets.push_back(std::move(mt));
    }
    if (jo.contains("morph_weights")) {
      const json& w = jo["morph_weights"];
      if (!w.is_array() || w.size() != o.morph_targets.size()) r.fail(p + ".morph_weights", "is not one number a morph target");
      for (size_t t = 0; t < w.size(); ++t) o.morph_weights.push_back(r.number(w[t], p + ".morph_weights[" + std::to_string(t) + "]"));
    }
  }
  return o;
}

void read_inflorescence(const Reader& r, const json& root, Plant& plant) {
  if (root.contains("inflorescence")) {
    const json& inf = root["inflorescence"];
    if (!inf.is_object()) r.fail("inflorescence", "is not an object");
    if (inf.contains("type")) {
      if (!inf["type"].is_string()) r.fail("inflorescence.type", "is not a string");
      plant.inflorescence.type = inf["type"].get<std::string>();
    }
    if (inf.contains("flowers")) {
      const json& fl = inf["flowers"];
      if (!fl.is_array()) r.fail("inflorescence.flowers", "is not an array");
      for (size_t i = 0; i < fl.size(); ++i) {
        const std::string fp = "inflorescence.flowers[" + std::to_string(i) + "]";
        FlowerUnit f;
        const json& root_organ = r.member(fl[i], "root", fp);
        if (!root_organ.is_number_integer()) r.fail(fp + ".root", "is not an integer");
        const long long ro = root_organ.get<long long>();
        if (ro < 0 || ro >= static_cast<long long>(plant.organs.size()))
          r.fail(fp + ".root", "= " + std::to_string(ro) + " is not an organ index");
        f.root = static_cast<int>(ro);
        if (fl[i].contains("name") && fl[i]["name"].is_string()) f.name = fl[i]["name"].get<std::string>();
        plant.inflorescence.flowers.push_back(f);
      }
    }
  }
}

void read_animations(const Reader& r, const json& root, Plant& plant) {
  if (root.contains("animations")) {
    const json& as = root["animations"];
    if (!as.is_array()) r.fail("animations", "is not an array");
    for (size_t i = 0; i < as.size(); ++i) {
      const std::string ap = "animations[" + std::to_string(i) + "]";
      Animation a;
      if (as[i].contains("name") && as[i]["name"].is_string()) a.name = as[i]["name"].get<std::string>();
      const json& times = r.member(as[i], "times", ap);
      if (!times.is_array()) r.fail(ap + ".times", "is not an array");
      for (size_t k = 0; k < times.size(); ++k) a.times.push_back(r.number(times[k], ap + ".times[" + std::to_string(k) + "]"));
      const json& chans = r.member(as[i], "channels", ap);
      if (!chans.is_array()) r.fail(ap + ".channels", "is not an array");
      for (size_t c = 0; c < chans.size(); ++c) {
        const std::string cp = ap + ".channels[" + std::to_string(c) + "]";
        AnimationChannel ch;
        const json& organ = r.member(chans[c], "organ", cp);
        if (!organ.is_number_integer()) r.fail(cp + ".organ", "is not an integer");
        ch.organ = organ.get<int>();
        const json& path = r.member(chans[c], "path", cp);
        const std::string ps = path.is_string() ? path.get<std::string>() : "";
        if (ps == "translation") ch.path = AnimationChannel::Path::Translation;
        else if (ps == "rotation") ch.path = AnimationChannel::Path::Rotation;
        else if (ps == "scale") ch.path = AnimationChannel::Path::Scale;
        else if (ps == "weights") ch.path = AnimationChannel::Path::Weights;
        else r.fail(cp + ".path", "is not translation, rotation, scale or weights");
        const json& vals = r.member(chans[c], "values", cp);
        if (!vals.is_array()) r.fail(cp + ".values", "is not an array");
        for (size_t k = 0; k < vals.size(); ++k) ch.values.push_back(r.number(vals[k], cp + ".values[" + std::to_string(k) + "]"));
        a.channels.push_back(std::move(ch));
      }
      plant.animations.push_back(std::move(a));
    }
  }
}

}  // namespace

Plant plant_from_json(const std::string& text, const std::string& what) {
  const json root = core::parse_json(text, what);
  Reader r{what};
  if (!root.is_object()) r.fail("(root)", "is not an object");
  const json& format = r.member(root, "format", "(root)");
  if (format != "anthesis.plant") r.fail("format", "is not \"anthesis.plant\"");
  const json& ver = r.member(root, "schema_version", "(root)");
  if (!ver.is_number_integer() || ver.get<long long>() != kPlantSchemaVersion)
    r.fail("schema_version", "= " + ver.dump() + " is not supported (this build reads version " +
                                 std::to_string(kPlantSchemaVersion) + ")");
  Plant plant;
  if (root.contains("name")) {
    if (!root["name"].is_string()) r.fail("name", "is not a string");
    plant.name = root["name"].get<std::string>();
  }
  const Textures textures = read_textures(r, root);
  const json& organs = r.member(root, "organs", "(root)");
  if (!organs.is_array()) r.fail("organs", "is not an array");
  for (size_t i = 0; i < organs.size(); ++i) plant.organs.push_back(read_organ(r, organs[i], i, textures));
  read_inflorescence(r, root, plant);
  read_animations(r, root, plant);
  try {
    plant.check();
  } catch (const InputError& e) {
    throw FormatError(what + ": " + e.what());
  }
  return plant;
}

void write_plant_json(const Plant& plant, const std::string& path) {
  plant.check();
  core::write_file_atomic(path, plant_to_json(plant, false));
}

Plant read_plant_json(const std::string& path) { return plant_from_json(core::read_text_file(path), path); }

}  // namespace anthesis::flower
