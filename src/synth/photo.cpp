// Simulated photo: the renderer's image, plus what each pixel's centre ray met, which gives the
// masks, the visibility and the occlusion order of the petals exactly.
#include "synth/photo.h"

#include <algorithm>
#include <cmath>
#include <functional>
#include <map>

#include <nlohmann/json.hpp>

#include "core/error.h"
#include "core/random.h"

namespace anthesis::synth {
namespace {

using core::Vec2;
using core::Vec3;
using flower::OrganKind;

constexpr int kLayers = 16;  // organs followed along a pixel's centre ray, the renderer's most

bool is_petal(OrganKind k) { return k == OrganKind::Petal || k == OrganKind::Sepal; }

// A background of overlapping soft blobs in foliage, soil and sky colours: enough edges and
// colours near the flower's to make segmentation work for its living.
core::Image clutter(int w, int h, uint64_t seed) {
  core::Random rng(seed, 77);
  std::vector<Vec3> img(static_cast<size_t>(w) * h, Vec3(0.18, 0.22, 0.12));
  const Vec3 palette[] = {{0.20, 0.35, 0.12}, {0.32, 0.45, 0.18}, {0.12, 0.20, 0.08}, {0.45, 0.35, 0.22},
                          {0.60, 0.70, 0.80}, {0.55, 0.50, 0.30}, {0.75, 0.65, 0.55}, {0.25, 0.28, 0.30}};
  const int blobs = 70;
  for (int b = 0; b < blobs; ++b) {
    const double cx = rng.uniform(0, w), cy = rng.uniform(0, h);
    const double rx = rng.uniform(0.03, 0.18) * w, ry = rx * rng.uniform(0.25, 1.0);
    const double a = rng.uniform(0, core::kPi);
    const Vec3 c = palette[rng.below(8)] * rng.uniform(0.8, 1.2);
    const double ca = std::cos(a), sa = std::sin(a);
    const int x0 = std::max(0, static_cast<int>(cx - rx)), x1 = std::min(w - 1, static_cast<int>(cx + rx));
    const int y0 = std::max(0, static_cast<int>(cy - rx)), y1 = std::min(h - 1, static_cast<int>(cy + rx));
    for (int y = y0; y <= y1; ++y)
      for (int x = x0; x <= x1; ++x) {
        const double dx = x - cx, dy = y - cy;
        const double u = (ca * dx + sa * dy) / rx, v = (-sa * dx + ca * dy) / ry;
        const double r = u * u + v * v;
        if (r >= 1) continue;
        const double t = 0.85 * (1 - r * r);
        Vec3& p = img[static_cast<size_t>(y) * w + x];
        p = p * (1 - t) + c * t;
      }
  }
  core::Image out(w, h);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      const Vec3& p = img[static_cast<size_t>(y) * w + x];
      out.set(x, y, core::Vec4(std::clamp(p.x(), 0.0, 1.0), std::clamp(p.y(), 0.0, 1.0), std::clamp(p.z(), 0.0, 1.0), 1.0));
    }
  return out;
}

// Layers. Petal a is in front of petal b where it hides more of b than b hides of a; petals
// that are in front of each other in turn (an imbricate whorl, a rose's spiral) form a cycle
// and share a layer (strongly connected components, Tarjan). A layer is then the longest
// chain of petals in front of it: 0 for petals nothing hides. `hidden_by[n]`: pixels of petal
// n hidden, by organ; `slot`: organ -> index in `petals`.
void assign_layers(std::vector<PetalTruth>& petals, const std::vector<std::map<int, int>>& hidden_by, const std::map<int, size_t>& slot) {
  const size_t n_petals = petals.size();
  std::vector<std::vector<size_t>> front(n_petals);  // front[b]: petals in front of b
  for (size_t b = 0; b < n_petals; ++b) {
    for (const auto& [organ, count] : hidden_by[b]) {
      const auto it = slot.find(organ);
      if (it == slot.end() || it->second == b) continue;
      const size_t a = it->second;
      const auto back = hidden_by[a].find(petals[b].organ);
      const int reverse = back == hidden_by[a].end() ? 0 : back->second;
      if (count >= reverse) front[b].push_back(a);
    }
  }
  std::vector<int> component(n_petals, -1), low(n_petals, 0), order(n_petals, -1);
  std::vector<size_t> stack;
  std::vector<bool> on_stack(n_petals, false);
  int counter = 0, components = 0;
  std::function<void(size_t)> visit = [&](size_t v) {
    order[v] = low[v] = counter++;
    stack.push_back(v);
    on_stack[v] = true;
    for (size_t w : front[v]) {
      if (order[w] < 0) {
        visit(w);
        low[v] = std::min(low[v], low[w]);
      } else if (on_stack[w]) {
        low[v] = std::min(low[v], order[w]);
      }
    }
    if (low[v] == order[v]) {
      while (true) {
        const size_t w = stack.back();
        stack.pop_back();
        on_stack[w] = false;
        component[w] = components;
        if (w == v) break;
      }
      ++components;
    }
  };
  for (size_t v = 0; v < n_petals; ++v) {
    if (order[v] < 0) visit(v);
  }
  // Tarjan finishes a component after every component it reaches, so the petals in front of a
  // component always carry lower numbers: layers follow in increasing component number.
  std::vector<int> layer_of(static_cast<size_t>(components), 0);
  for (int c = 0; c < components; ++c) {
    for (size_t v = 0; v < n_petals; ++v) {
      if (component[v] != c) continue;
      for (size_t w : front[v]) {
        if (component[w] != c) layer_of[static_cast<size_t>(c)] = std::max(layer_of[static_cast<size_t>(c)], layer_of[static_cast<size_t>(component[w])] + 1);
      }
    }
  }
  for (size_t v = 0; v < n_petals; ++v) petals[v].layer = layer_of[static_cast<size_t>(component[v])];
}

// What a careful user of paper 001's method gives for this photo.
flower::PhotoSession make_session(const Photo& p, const flower::Plant& plant, const Vec3& axis) {
  flower::PhotoSession s;
  s.image = "photo.png";
  s.width = p.image.width;
  s.height = p.image.height;
  // Sec. 3, Fig. 3a: the user clicks the flower centre o, where the receptacle's top shows (a
  // click cannot fall outside the photo).
  s.centre = Vec2(std::clamp(p.centre_pixel.x(), 0.0, static_cast<double>(s.width)),
                  std::clamp(p.centre_pixel.y(), 0.0, static_cast<double>(s.height)));
  // GrabCut's box (Sec. 3): about the head's pixels, stems and leaves left out, with a margin
  // of background all round as GrabCut needs.
  int x0 = s.width, y0 = s.height, x1 = -1, y1 = -1;
  for (int y = 0; y < s.height; ++y)
    for (int x = 0; x < s.width; ++x) {
      const int o = p.organ[static_cast<size_t>(y) * s.width + x];
      if (o < 0) continue;
      const OrganKind k = plant.organs[static_cast<size_t>(o)].kind;
      if (k == OrganKind::Stem || k == OrganKind::Leaf) continue;
      x0 = std::min(x0, x);
      y0 = std::min(y0, y);
      x1 = std::max(x1, x);
      y1 = std::max(y1, y);
    }
  if (x1 >= 0) {
    const double margin = std::max(2.0, 0.03 * std::max(s.width, s.height));
    flower::PixelRect r;
    r.min = Vec2(std::max(0.0, x0 - margin), std::max(0.0, y0 - margin));
    r.max = Vec2(std::min(static_cast<double>(s.width), x1 + 1 + margin), std::min(static_cast<double>(s.height), y1 + 1 + margin));
    s.rectangle = r;
    // Where a leaf or the stem shows inside the box, the user marks it as background with a
    // dot on five of its pixels at least 3 pixels inside it, from nearest the box's centre
    // outward (GrabCut takes the box's inside for the flower otherwise).
    std::map<int, std::vector<std::pair<double, Vec2>>> inner;
    const Vec2 mid = 0.5 * (r.min + r.max);
    for (int y = static_cast<int>(r.min.y()) + 3; y < static_cast<int>(r.max.y()) - 3; ++y)
      for (int x = static_cast<int>(r.min.x()) + 3; x < static_cast<int>(r.max.x()) - 3; ++x) {
        const int o = p.organ[static_cast<size_t>(y) * s.width + x];
        if (o < 0) continue;
        const OrganKind k = plant.organs[static_cast<size_t>(o)].kind;
        if (k != OrganKind::Stem && k != OrganKind::Leaf) continue;
        bool interior = true;
        for (int dy = -3; dy <= 3 && interior; ++dy)
          for (int dx = -3; dx <= 3 && interior; ++dx) interior = p.organ[static_cast<size_t>(y + dy) * s.width + (x + dx)] == o;
        if (interior) inner[o].emplace_back((Vec2(x + 0.5, y + 0.5) - mid).norm(), Vec2(x + 0.5, y + 0.5));
      }
    for (auto& [organ, px] : inner) {
      if (px.size() < 30) continue;
      std::sort(px.begin(), px.end(), [](const auto& a, const auto& b) {
        return a.first != b.first ? a.first < b.first : (a.second.y() != b.second.y() ? a.second.y() < b.second.y() : a.second.x() < b.second.x());
      });
      // Dots, not one stroke: a line between two of them may cross a petal in front.
      for (double q : {0.0, 0.25, 0.5, 0.75, 1.0})
        s.background.push_back({px[static_cast<size_t>(std::lround(q * static_cast<double>(px.size() - 1)))].second});
    }
  }
  // Sec. 5, Fig. 9f: with petals in several layers the user groups them by scribbles, top layer
  // first. Each visible petal gets one stroke of five points on its visible pixels, from near
  // the centre outwards (the pixels at 20% to 80% of their distances from the centre).
  int top_layer = 0;
  for (const PetalTruth& t : p.petals) top_layer = std::max(top_layer, t.layer);
  if (top_layer > 0) {
    for (int layer = 0; layer <= top_layer; ++layer) {
      std::vector<flower::PhotoStroke> strokes;
      for (const PetalTruth& t : p.petals) {
        if (t.layer != layer || t.visible_pixels == 0) continue;
        std::vector<std::pair<double, Vec2>> px;
        for (int y = 0; y < s.height; ++y)
          for (int x = 0; x < s.width; ++x) {
            if (p.organ[static_cast<size_t>(y) * s.width + x] != t.organ) continue;
            const Vec2 c(x + 0.5, y + 0.5);
            px.emplace_back((c - s.centre).norm(), c);
          }
        std::sort(px.begin(), px.end(), [](const auto& a, const auto& b) {
          return a.first != b.first ? a.first < b.first : (a.second.y() != b.second.y() ? a.second.y() < b.second.y() : a.second.x() < b.second.x());
        });
        flower::PhotoStroke st;
        for (double q : {0.2, 0.35, 0.5, 0.65, 0.8}) st.push_back(px[static_cast<size_t>(std::lround(q * static_cast<double>(px.size() - 1)))].second);
        strokes.push_back(std::move(st));
      }
      if (!strokes.empty()) s.layers.push_back(std::move(strokes));
    }
  }
  // Sec. 4.1: the cone's ellipse leaves the axis's tilt two ways; a user who sees the flower
  // from behind says so.
  s.flip_tilt = axis.dot(p.camera.forward) > 0;
  return s;
}

}  // namespace

void receptacle_top(const flower::Plant& plant, Vec3& top, Vec3& axis) {
  axis = Vec3::UnitY();
  for (int i = 0; i < static_cast<int>(plant.organs.size()); ++i) {
    const auto& o = plant.organs[static_cast<size_t>(i)];
    if (o.kind != OrganKind::Receptacle || o.mesh.empty()) continue;
    const core::Mat4 m = plant.world_matrix(i);
    const Vec3 y = (m * Vec3::UnitY().homogeneous().eval()).head<3>() - (m * Vec3::Zero().homogeneous().eval()).head<3>();
    if (y.norm() > 1e-12) axis = y.normalized();
    const core::TriangleMesh w = plant.world_mesh(i);
    double best = -1e300;
    for (const Vec3& v : w.positions) {
      if (v.dot(axis) > best) {
        best = v.dot(axis);
        top = v;
      }
    }
    return;
  }
  double best = -1e300;
  top = Vec3::Zero();
  for (int i = 0; i < static_cast<int>(plant.organs.size()); ++i) {
    const auto k = plant.organs[static_cast<size_t>(i)].kind;
    if (k == OrganKind::Stem || k == OrganKind::Leaf) continue;
    for (const Vec3& v : plant.world_mesh(i).positions) {
      if (v.y() > best) {
        best = v.y();
        top = v;
      }
    }
  }
}

const core::OptionTable<PhotoOptions>& photo_option_table() {
  using O = PhotoOptions;
  static const core::OptionTable<O> table = {
      {"width", &O::width, 16, 8192, "pixels", "Image width"},
      {"height", &O::height, 16, 8192, "pixels", "Image height"},
      {"azimuth", &O::azimuth, -3600, 3600, "degrees", "Camera azimuth about the up axis"},
      {"elevation", &O::elevation, -90, 90, "degrees", "Camera elevation above the horizon; 90 is a top view"},
      {"orthographic", &O::orthographic, 0, 0, "", "Parallel projection, paper 001's assumption"},
      {"fov", &O::fov, 1, 120, "degrees", "Perspective field of view"},
      {"clutter", &O::clutter, 0, 0, "", "A cluttered background instead of a plain one"},
      {"antialias", &O::antialias, 1, 8, "", "Rays a pixel along each axis"},
      {"seed", &O::seed, 0, 0, "", "Sampling and clutter seed"},
  };
  return table;
}

Photo simulate_photo(const flower::Plant& plant, const PhotoOptions& o) {
  core::check_options(o, photo_option_table(), "photo.");
  render::RenderOptions r;
  r.width = o.width;
  r.height = o.height;
  r.azimuth = o.azimuth;
  r.elevation = o.elevation;
  r.projection = o.orthographic ? render::Projection::Orthographic : render::Projection::Perspective;
  r.fov = o.fov;
  r.frame_flowers = true;
  r.antialias = o.antialias;
  r.seed = o.seed;
  r.id_layers = kLayers;
  r.background = o.clutter ? core::Vec4(0, 0, 0, 0) : o.background;
  const core::Progress progress(o.progress);
  r.progress = progress.sub(0.0, 0.95).callback();
  render::RenderOutput out = render::render_plant_output(plant, r);

  Photo p;
  p.camera = out.camera;
  p.organ = std::move(out.organ);
  p.image = std::move(out.image);
  if (o.clutter) {
    // Composite the flower over the clutter by the render's coverage.
    const core::Image bg = clutter(o.width, o.height, o.seed);
    for (int y = 0; y < o.height; ++y)
      for (int x = 0; x < o.width; ++x) {
        uint8_t* f = p.image.pixel(x, y);
        const uint8_t* b = bg.pixel(x, y);
        const double a = f[3] / 255.0;
        for (int k = 0; k < 3; ++k) f[k] = static_cast<uint8_t>(std::lround(f[k] * a + b[k] * (1 - a)));
        f[3] = 255;
      }
  }
  Vec3& axis = p.axis;
  receptacle_top(plant, p.centre_point, axis);
  for (int i = 0; i < static_cast<int>(plant.organs.size()); ++i) p.organ_names.push_back(plant.organ_name(i));
  p.centre_pixel = p.camera.project(p.centre_point);

  // Petals: visible and silhouette pixels, and who hides whom.
  std::map<int, size_t> slot;
  for (int i = 0; i < static_cast<int>(plant.organs.size()); ++i) {
    if (!is_petal(plant.organs[static_cast<size_t>(i)].kind) || plant.organs[static_cast<size_t>(i)].mesh.empty()) continue;
    slot[i] = p.petals.size();
    PetalTruth t;
    t.organ = i;
    t.name = plant.organ_name(i);
    p.petals.push_back(t);
  }
  std::vector<std::map<int, int>> hidden_by(p.petals.size());
  const size_t pixels = p.organ.size();
  for (size_t n = 0; n < pixels; ++n) {
    const int* layers = &out.layers[n * kLayers];
    for (int l = 0; l < kLayers && layers[l] >= 0; ++l) {
      const auto it = slot.find(layers[l]);
      if (it == slot.end()) continue;
      PetalTruth& t = p.petals[it->second];
      ++t.silhouette_pixels;
      if (l == 0) ++t.visible_pixels;
      for (int f = 0; f < l; ++f) ++hidden_by[it->second][layers[f]];
    }
  }
  for (size_t n = 0; n < p.petals.size(); ++n) {
    PetalTruth& t = p.petals[n];
    t.visibility = t.silhouette_pixels ? static_cast<double>(t.visible_pixels) / t.silhouette_pixels : 0.0;
    std::vector<std::pair<int, int>> by(hidden_by[n].begin(), hidden_by[n].end());
    std::sort(by.begin(), by.end(), [](const auto& a, const auto& b) { return a.second != b.second ? a.second > b.second : a.first < b.first; });
    for (const auto& [organ, count] : by) t.occluded_by.push_back(organ);
  }
  assign_layers(p.petals, hidden_by, slot);
  p.session = make_session(p, plant, axis);
  progress.report(1.0);
  return p;
}

core::Image Photo::mask(size_t n) const {
  if (n >= petals.size()) throw InputError("photo mask " + std::to_string(n) + " of " + std::to_string(petals.size()) + " petals");
  core::Image m(image.width, image.height, core::Vec4(0, 0, 0, 1));
  for (int y = 0; y < image.height; ++y)
    for (int x = 0; x < image.width; ++x) {
      if (organ[static_cast<size_t>(y) * image.width + x] != petals[n].organ) continue;
      uint8_t* px = m.pixel(x, y);
      px[0] = px[1] = px[2] = 255;
    }
  return m;
}

std::string Photo::truth_json() const {
  auto v3 = [](const Vec3& v) { return nlohmann::json{v.x(), v.y(), v.z()}; };
  nlohmann::json j;
  j["format"] = "anthesis-photo-truth";
  j["width"] = image.width;
  j["height"] = image.height;
  j["camera"] = {{"projection", camera.projection == render::Projection::Orthographic ? "orthographic" : "perspective"},
                 {"eye", v3(camera.eye)}, {"forward", v3(camera.forward)}, {"right", v3(camera.right)}, {"up", v3(camera.up)},
                 {camera.projection == render::Projection::Orthographic ? "half_height" : "tan_half_fov", camera.half_height}};
  j["centre_pixel"] = {centre_pixel.x(), centre_pixel.y()};
  j["centre_point"] = v3(centre_point);
  j["axis"] = v3(axis);
  // The axis in the camera's frame (x right, y up, z toward the camera), as photo fits give it.
  j["axis_camera"] = v3(Vec3(axis.dot(camera.right), axis.dot(camera.up), -axis.dot(camera.forward)));
  auto names = [&](const std::vector<int>& organs) {
    nlohmann::json a = nlohmann::json::array();
    for (int o : organs) a.push_back(organ_names[static_cast<size_t>(o)]);
    return a;
  };
  j["petals"] = nlohmann::json::array();
  for (size_t n = 0; n < petals.size(); ++n) {
    const PetalTruth& t = petals[n];
    j["petals"].push_back({{"organ", t.organ}, {"name", t.name}, {"mask", "mask_" + std::to_string(n) + ".png"},
                           {"visible_pixels", t.visible_pixels}, {"silhouette_pixels", t.silhouette_pixels},
                           {"visibility", t.visibility}, {"occluded_by", names(t.occluded_by)}, {"layer", t.layer}});
  }
  return j.dump(1);
}

}  // namespace anthesis::synth
