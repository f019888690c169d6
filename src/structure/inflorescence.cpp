#include "structure/inflorescence.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <functional>

#include "core/check.h"
#include "core/error.h"
#include "core/polyline.h"

namespace anthesis::structure {

using core::deg_to_rad;
using core::Mat4;
using core::Mat3;

namespace {

constexpr int kMaxFlowers = 100000;

std::string fmt(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.6g", v);
  return buf;
}

/// One branch of a diagram level, in that level's own frame.
struct Branch {
  int parent = -1;   ///< -1 the stem, else a branch of this level
  Vec3 root, dir, side;
  double length = 0, size = 0;
  int generation = 0;
};

struct Frame3 {
  Vec3 t, s;  ///< tangent and side (unit, perpendicular)
};

const BranchEdit* find_edit(const InflorescenceDiagram& d, int branch) {
  for (const auto& [i, e] : d.edits)
    if (i == branch) return &e;
  return nullptr;
}

/// Direction at down angle av and azimuth phi about a parent axis, and the child's side:
/// perpendicular to it in the plane of the parent tangent and the radial direction.
Frame3 branch_frame(const Frame3& parent, double av_deg, double phi_deg) {
  const Vec3 b = parent.t.cross(parent.s);
  const double phi = deg_to_rad(phi_deg), av = deg_to_rad(av_deg);
  const Vec3 radial = std::cos(phi) * parent.s + std::sin(phi) * b;
  Frame3 f;
  f.t = (std::cos(av) * parent.t + std::sin(av) * radial).normalized();
  f.s = (std::cos(av) * radial - std::sin(av) * parent.t).normalized();
  return f;
}

/// The stem's tip, where umbels and cymes branch.
Vec3 stem_tip(const InflorescenceParams& p) { return p.root + p.stem_height * Vec3::UnitY(); }

int raw_branch_count(InflorescenceType type, int n) {
  if (type == InflorescenceType::Dichasium) return n >= 30 ? kMaxFlowers * 2 : (1 << (n + 1)) - 2;
  return n;
}

std::vector<Branch> branches_of(const InflorescenceDiagram& d) {
  const InflorescenceParams& p = d.params;
  const Frame3 stem{Vec3::UnitY(), Vec3::UnitX()};
  std::vector<Branch> out;
  const int count = branch_count(d);
  out.reserve(static_cast<size_t>(count));
  auto make = [&](int index, int parent, const Vec3& root, const Frame3& pf, double phi, int gen, double len_gen) {
    const BranchEdit* e = find_edit(d, index);
    const double av = e && e->down_angle ? *e->down_angle : p.down_angle;
    const double az = e && e->rotation_angle ? *e->rotation_angle : phi;
    const Frame3 f = branch_frame(pf, av, az);
    Branch b;
    b.parent = parent;
    b.root = root;
    b.dir = f.t;
    b.side = f.s;
    b.length = e && e->branch_length ? *e->branch_length : p.branch_length * std::pow(p.length_ratio, len_gen);
    b.size = e && e->flower_size ? *e->flower_size : p.flower_size * std::pow(p.size_ratio, gen);
    b.generation = gen;
    out.push_back(b);
  };
  switch (d.type) {
    case InflorescenceType::Raceme:
      for (int i = 0; i < count; ++i)
        make(i, -1, p.root + (p.base_length + i * p.internode) * Vec3::UnitY(), stem, i * p.rotation_angle, i, i);
      break;
    case InflorescenceType::Umbel:
      for (int i = 0; i < count; ++i) make(i, -1, stem_tip(p), stem, i * p.rotation_angle, i, i);
      break;
    case InflorescenceType::Drepanium:
      for (int i = 0; i < count; ++i) {
        const Frame3 pf = i == 0 ? stem : Frame3{out[i - 1].dir, out[i - 1].side};
        const Vec3 root = i == 0 ? stem_tip(p) : out[i - 1].root + out[i - 1].length * out[i - 1].dir;
        make(i, i - 1, root, pf, p.rotation_angle, i + 1, i);
      }
      break;
    case InflorescenceType::Dichasium: {
      // Level k (1..N) holds 2^k branches; branch j of level k has parent (j - 2) / 2 in the
      // running numbering, like a binary heap whose root is the stem.
      for (int i = 0; i < count; ++i) {
        const int parent = i < 2 ? -1 : (i - 2) / 2;
        const int level = static_cast<int>(std::floor(std::log2(i + 2.0)));
        const Frame3 pf = parent < 0 ? stem : Frame3{out[parent].dir, out[parent].side};
        const Vec3 root = parent < 0 ? stem_tip(p) : out[parent].root + out[parent].length * out[parent].dir;
        make(i, parent, root, pf, p.rotation_angle + (i % 2) * 180.0, level, level - 1);
      }
      break;
    }
  }
  return out;
}

int count_flowers(const InflorescenceDiagram& d) {
  const int n = raw_branch_count(d.type, d.params.degree);
  if (n > kMaxFlowers) return kMaxFlowers + 1;
  long total = n + ((is_cyme(d.type) || d.terminal_flower) ? 1 : 0);
  for (const Graft& g : d.grafts) total += count_flowers(g.diagram) - 1;
  return static_cast<int>(std::min<long>(total, kMaxFlowers + 1));
}

void check_level(const InflorescenceDiagram& d, const std::string& path) {
  const InflorescenceParams& p = d.params;
  auto name = [&](const char* n) { return path + n; };
  for (int k = 0; k < 3; ++k)
    if (!std::isfinite(p.root[k])) throw InputError(name("P0") + " is not finite");
  core::require_range(name("Hs (stem height)"), p.stem_height, 1e-6, 100.0);
  if (!(p.base_length > 0)) throw InputError(name("Hb (base length)") + " = " + fmt(p.base_length) + " must be > 0");
  if (!(p.internode > 0)) throw InputError(name("Hd (internode length)") + " = " + fmt(p.internode) + " must be > 0");
  core::require_range(name("N (degree)"), p.degree, 1, is_cyme(d.type) ? 12 : 1000);
  // Only a raceme's branches root along the stem; umbels and cymes branch at its tip, where
  // Hb and Hd place nothing (they are kept, and kept positive, for a change of type).
  const double last = p.base_length + (p.degree - 1) * p.internode;
  if (d.type == InflorescenceType::Raceme && last > p.stem_height * (1 + 1e-12))
    throw InputError(path + "the last branch root, Hb + (N-1) Hd = " + fmt(last) + ", must be within the stem height Hs = " +
                     fmt(p.stem_height));
  core::require_range(name("Lb (branch length)"), p.branch_length, 0.0, 100.0);
  core::require_range(name("av (down angle)"), p.down_angle, 0.0, 180.0);
  core::require_range(name("ar (rotation angle)"), p.rotation_angle, -360.0, 360.0);
  core::require_range(name("Rb (flower size)"), p.flower_size, 1e-6, 10.0);
  core::require_range(name("rL (branch length ratio)"), p.length_ratio, 1e-3, 4.0);
  core::require_range(name("rR (flower size ratio)"), p.size_ratio, 1e-3, 4.0);
  const int n = branch_count(d);
  for (const auto& [i, e] : d.edits) {
    const std::string b = path + "b" + std::to_string(i);
    if (i < 0 || i >= n) throw InputError(b + ": an edit of branch " + std::to_string(i) + ", but the diagram has " + std::to_string(n) + " branches");
    if (e.branch_length) core::require_range(b + ".Lb", *e.branch_length, 0.0, 100.0);
    if (e.down_angle) core::require_range(b + ".av", *e.down_angle, 0.0, 180.0);
    if (e.rotation_angle) core::require_range(b + ".ar", *e.rotation_angle, -360.0, 360.0);
    if (e.flower_size) core::require_range(b + ".Rb", *e.flower_size, 1e-6, 10.0);
  }
  std::vector<int> edited;
  for (const auto& [i, e] : d.edits) {
    if (std::find(edited.begin(), edited.end(), i) != edited.end())
      throw InputError(path + "b" + std::to_string(i) + ": two edits of one branch (merge them)");
    edited.push_back(i);
  }
  const std::vector<Branch> lengths = d.grafts.empty() ? std::vector<Branch>{} : branches_of(d);
  std::vector<int> seen;
  for (const Graft& g : d.grafts) {
    const std::string b = path + "b" + std::to_string(g.branch);
    if (g.branch < 0 || g.branch >= n)
      throw InputError(b + ": a graft on branch " + std::to_string(g.branch) + ", but the diagram has " + std::to_string(n) + " branches");
    if (std::find(seen.begin(), seen.end(), g.branch) != seen.end()) throw InputError(b + ": two diagrams engrafted on one branch");
    if (!(lengths[static_cast<size_t>(g.branch)].length > 0))
      throw InputError(b + ": a diagram is engrafted on a branch of length 0 (a sessile flower)");
    seen.push_back(g.branch);
    check_level(g.diagram, b + "/");
  }
  if (!path.empty()) return;
  const int flowers = count_flowers(d);
  if (flowers > kMaxFlowers)
    throw InputError("the inflorescence has more than " + std::to_string(kMaxFlowers) + " flowers");
}

/// Rotation taking (Y, X) onto (dir, side).
Mat3 frame_rotation(const Vec3& dir, const Vec3& side) {
  Mat3 from, to;
  from.col(0) = Vec3::UnitX();
  from.col(1) = Vec3::UnitY();
  from.col(2) = Vec3::UnitZ();
  to.col(0) = side;
  to.col(1) = dir;
  to.col(2) = side.cross(dir);
  return to * from.transpose();
}

Mat4 similarity(const Branch& b, const InflorescenceDiagram& child) {
  const double s = b.length / child.params.stem_height;
  const Mat3 r = frame_rotation(b.dir, b.side);
  Mat4 m = Mat4::Identity();
  m.block<3, 3>(0, 0) = s * r;
  m.block<3, 1>(0, 3) = b.root - s * r * child.params.root;
  return m;
}

void lay_out(const InflorescenceDiagram& d, const Mat4& m, const std::string& prefix, const std::string& stem_id,
             int parent_axis, int depth, InflorescenceLayout& out) {
  const Mat3 lin = m.block<3, 3>(0, 0);
  const double scale = std::cbrt(std::abs(lin.determinant()));
  auto P = [&](const Vec3& p) -> Vec3 { return lin * p + m.block<3, 1>(0, 3); };
  auto D = [&](const Vec3& v) -> Vec3 { return (lin * v).normalized(); };
  const InflorescenceParams& p = d.params;

  const int stem = static_cast<int>(out.axes.size());
  out.axes.push_back({stem_id, parent_axis, P(p.root), P(stem_tip(p)), D(Vec3::UnitX()), depth, true});
  const std::vector<Branch> branches = branches_of(d);
  std::vector<int> axis_of(branches.size(), -1);
  auto add_flower = [&](int axis, const Vec3& base, const Vec3& dir, const Vec3& side, double size) {
    out.flowers.push_back({out.axes[axis].id, axis, P(base), D(dir), D(side), size * scale});
  };
  if (is_cyme(d.type) || d.terminal_flower) {
    const double size = d.type == InflorescenceType::Raceme ? p.flower_size * std::pow(p.size_ratio, p.degree) : p.flower_size;
    add_flower(stem, stem_tip(p), Vec3::UnitY(), Vec3::UnitX(), size);
  }
  for (size_t i = 0; i < branches.size(); ++i) {
    const Branch& b = branches[i];
    const int parent = b.parent < 0 ? stem : axis_of[static_cast<size_t>(b.parent)];
    const std::string id = prefix + "b" + std::to_string(i);
    const Graft* graft = nullptr;
    for (const Graft& g : d.grafts)
      if (g.branch == static_cast<int>(i)) graft = &g;
    axis_of[i] = static_cast<int>(out.axes.size());
    if (graft && b.length > 0) {
      lay_out(graft->diagram, m * similarity(b, graft->diagram), id + "/", id, parent, depth + 1, out);
      continue;
    }
    out.axes.push_back({id, parent, P(b.root), P(b.root + b.length * b.dir), D(b.side), depth, false});
    add_flower(axis_of[i], b.root + b.length * b.dir, b.dir, b.side, b.size);
  }
}

/// The branches a level path ("b3/b1/") walks through; throws InputError on a bad step.
std::vector<int> level_steps(const std::string& level) {
  std::vector<int> out;
  size_t pos = 0;
  while (pos < level.size()) {
    const size_t slash = level.find('/', pos);
    const std::string step = level.substr(pos, slash == std::string::npos ? std::string::npos : slash - pos);
    pos = slash == std::string::npos ? level.size() : slash + 1;
    if (step.empty()) continue;
    int branch = -1;
    if (step.size() >= 2 && step[0] == 'b') {
      try {
        size_t used = 0;
        branch = std::stoi(step.substr(1), &used);
        if (used != step.size() - 1) branch = -1;
      } catch (const std::exception&) {
        branch = -1;
      }
    }
    if (branch < 0) throw InputError("level '" + level + "': '" + step + "' is not a branch (b0, b1, ...)");
    out.push_back(branch);
  }
  return out;
}

/// The graft on `branch` of `d`; throws naming the level when there is none.
const Graft& graft_on(const InflorescenceDiagram& d, int branch, const std::string& level) {
  for (const Graft& g : d.grafts)
    if (g.branch == branch) return g;
  throw InputError("level '" + level + "': no diagram is engrafted on branch b" + std::to_string(branch));
}

/// The diagram at `level`; throws when there is none.
InflorescenceDiagram& level_ref(InflorescenceDiagram& d, const std::string& level) {
  InflorescenceDiagram* cur = &d;
  for (int branch : level_steps(level)) cur = &const_cast<Graft&>(graft_on(*cur, branch, level)).diagram;
  return *cur;
}

void for_each_level(InflorescenceDiagram& d, const std::function<void(InflorescenceDiagram&)>& f) {
  f(d);
  for (Graft& g : d.grafts) for_each_level(g.diagram, f);
}

BranchEdit& edit_of(InflorescenceDiagram& d, int branch) {
  for (auto& [i, e] : d.edits)
    if (i == branch) return e;
  d.edits.emplace_back(branch, BranchEdit{});
  return d.edits.back().second;
}

enum class P { Hs, Hb, Hd, Lb, Av, Ar, Rb, RL, RR, N };

P param_from_name(std::string_view name) {
  static const std::vector<std::pair<std::vector<std::string>, P>> names = {
      {{"Hs", "stem_height"}, P::Hs},       {{"Hb", "base_length"}, P::Hb},
      {{"Hd", "internode"}, P::Hd},         {{"Lb", "branch_length"}, P::Lb},
      {{"av", "down_angle"}, P::Av},        {{"ar", "rotation_angle"}, P::Ar},
      {{"Rb", "flower_size"}, P::Rb},       {{"rL", "length_ratio"}, P::RL},
      {{"rR", "size_ratio"}, P::RR},        {{"N", "degree"}, P::N}};
  std::vector<std::string> all;
  for (const auto& [ns, p] : names)
    for (const std::string& n : ns) {
      if (n == name) return p;
      all.push_back(n);
    }
  std::string msg = "unknown inflorescence parameter '" + std::string(name) + "'" + core::did_you_mean(name, all) + "; known:";
  for (const std::string& n : all) msg += " " + n;
  if (name == "P0") msg = "P0 is moved by the gestures move-bottom (A) and translate (B), not set";
  throw InputError(msg);
}

void set_param(InflorescenceDiagram& d, P p, double v) {
  InflorescenceParams& q = d.params;
  switch (p) {
    case P::Hs: q.stem_height = v; break;
    case P::Hb: q.base_length = v; break;
    case P::Hd: q.internode = v; break;
    case P::Lb: q.branch_length = v; break;
    case P::Av: q.down_angle = v; break;
    case P::Ar: q.rotation_angle = v; break;
    case P::Rb: q.flower_size = v; break;
    case P::RL: q.length_ratio = v; break;
    case P::RR: q.size_ratio = v; break;
    case P::N:
      if (v != std::round(v) || !(std::abs(v) < 1e6)) throw InputError("N (degree) = " + fmt(v) + " must be a whole number");
      q.degree = static_cast<int>(v);
      break;
  }
}

/// The similarity from the frame of the diagram at `level` to the main diagram's frame.
Mat4 level_transform(const InflorescenceDiagram& d, const std::string& level) {
  Mat4 m = Mat4::Identity();
  const InflorescenceDiagram* cur = &d;
  for (int branch : level_steps(level)) {
    const Graft& g = graft_on(*cur, branch, level);
    m = m * similarity(branches_of(*cur)[static_cast<size_t>(branch)], g.diagram);
    cur = &g.diagram;
  }
  return m;
}

std::string normalise_level(std::string level) {
  if (!level.empty() && level.back() != '/') level += '/';
  return level;
}

}  // namespace

std::string_view inflorescence_type_name(InflorescenceType type) {
  switch (type) {
    case InflorescenceType::Raceme: return "raceme";
    case InflorescenceType::Umbel: return "umbel";
    case InflorescenceType::Dichasium: return "dichasium";
    case InflorescenceType::Drepanium: return "drepanium";
  }
  return "raceme";
}

std::optional<InflorescenceType> inflorescence_type_from_name(std::string_view name) {
  for (InflorescenceType t : {InflorescenceType::Raceme, InflorescenceType::Umbel, InflorescenceType::Dichasium,
                              InflorescenceType::Drepanium})
    if (inflorescence_type_name(t) == name) return t;
  return std::nullopt;
}

bool is_cyme(InflorescenceType type) {
  return type == InflorescenceType::Dichasium || type == InflorescenceType::Drepanium;
}

int branch_count(const InflorescenceDiagram& d) {
  return std::min(raw_branch_count(d.type, std::max(d.params.degree, 0)), kMaxFlowers * 2);
}

void check(const InflorescenceDiagram& d) { check_level(d, ""); }

Vec3 DiagramAxis::direction() const {
  const Vec3 v = end - start;
  const double n = v.norm();
  return n > 0 ? Vec3(v / n) : Vec3(side.cross(Vec3::UnitZ()).normalized());
}

int InflorescenceLayout::find_axis(std::string_view id) const {
  for (size_t i = 0; i < axes.size(); ++i)
    if (axes[i].id == id) return static_cast<int>(i);
  return -1;
}

InflorescenceLayout layout(const InflorescenceDiagram& d) {
  check(d);
  InflorescenceLayout out;
  lay_out(d, Mat4::Identity(), "", "stem", -1, 0, out);
  return out;
}

Mat4 graft_transform(const InflorescenceDiagram& parent, int branch, const InflorescenceDiagram& child) {
  check(parent);
  check(child);
  const std::vector<Branch> bs = branches_of(parent);
  if (branch < 0 || branch >= static_cast<int>(bs.size()))
    throw InputError("graft on branch " + std::to_string(branch) + ", but the diagram has " + std::to_string(bs.size()) + " branches");
  if (!(bs[static_cast<size_t>(branch)].length > 0))
    throw InputError("branch " + std::to_string(branch) + " has length 0 (a sessile flower): nothing to engraft onto");
  return similarity(bs[static_cast<size_t>(branch)], child);
}

InflorescenceDiagram engraft(const InflorescenceDiagram& d, const std::string& level, int branch,
                             const InflorescenceDiagram& child) {
  InflorescenceDiagram out = d;
  InflorescenceDiagram& target = level_ref(out, normalise_level(level));
  graft_transform(target, branch, child);  // checks the branch and both diagrams
  for (const Graft& g : target.grafts)
    if (g.branch == branch) throw InputError("branch " + std::to_string(branch) + " already carries an engrafted diagram");
  target.grafts.push_back({branch, child});
  check(out);
  return out;
}

const InflorescenceDiagram& diagram_at(const InflorescenceDiagram& d, const std::string& level) {
  return level_ref(const_cast<InflorescenceDiagram&>(d), normalise_level(level));
}

InflorescenceDiagram set_parameter(const InflorescenceDiagram& d, const EditTarget& where, std::string_view name,
                                   double value) {
  const P p = param_from_name(name);
  if (!std::isfinite(value)) throw InputError(std::string(name) + " = " + fmt(value) + " is not finite");
  InflorescenceDiagram out = d;
  InflorescenceDiagram& level = level_ref(out, normalise_level(where.level));
  if (where.branch >= 0) {
    if (where.branch >= branch_count(level))
      throw InputError("branch " + std::to_string(where.branch) + " does not exist: the diagram has " +
                       std::to_string(branch_count(level)) + " branches");
    BranchEdit& e = edit_of(level, where.branch);
    switch (p) {
      case P::Lb: e.branch_length = value; break;
      case P::Av: e.down_angle = value; break;
      case P::Ar: e.rotation_angle = value; break;
      case P::Rb: e.flower_size = value; break;
      default: throw InputError(std::string(name) + " belongs to a whole diagram, not to one branch (a branch has Lb, av, ar, Rb)");
    }
  } else {
    for_each_level(level, [&](InflorescenceDiagram& x) { set_param(x, p, value); });
  }
  check(out);
  return out;
}

InflorescenceDiagram move_stem_bottom(const InflorescenceDiagram& d, double dy) {
  if (!std::isfinite(dy)) throw InputError("move-bottom = " + fmt(dy) + " is not finite");
  InflorescenceDiagram out = d;
  out.params.root.y() += dy;
  out.params.base_length -= dy;
  out.params.stem_height -= dy;  // the stem's top, and so every branch, stays
  check(out);
  return out;
}

InflorescenceDiagram translate(const InflorescenceDiagram& d, const Vec3& offset) {
  if (!offset.allFinite()) throw InputError("translate: the offset is not finite");
  InflorescenceDiagram out = d;
  out.params.root += offset;
  check(out);
  return out;
}

InflorescenceDiagram drag_flower(const InflorescenceDiagram& d, const std::string& level_path, int branch, const Vec3& point,
                                 bool whole_level) {
  if (!point.allFinite()) throw InputError("drag-flower: the point is not finite");
  check(d);
  const std::string lv = normalise_level(level_path);
  InflorescenceDiagram out = d;
  InflorescenceDiagram& level = level_ref(out, lv);
  const std::vector<Branch> bs = branches_of(level);
  if (branch < 0 || branch >= static_cast<int>(bs.size()))
    throw InputError("drag-flower: branch " + std::to_string(branch) + " does not exist (the diagram has " +
                     std::to_string(bs.size()) + " branches)");
  const Branch& b = bs[static_cast<size_t>(branch)];
  const Mat4 m = level_transform(d, lv);
  const Mat4 inv = m.inverse();
  const Vec3 local = inv.block<3, 3>(0, 0) * point + inv.block<3, 1>(0, 3);
  const Vec3 parent_t = b.parent < 0 ? Vec3::UnitY() : bs[static_cast<size_t>(b.parent)].dir;
  const Vec3 parent_s = b.parent < 0 ? Vec3::UnitX() : bs[static_cast<size_t>(b.parent)].side;
  const Vec3 v = local - b.root;
  const double length = v.norm();
  const double angle = length > 0 ? core::rad_to_deg(std::acos(std::clamp(v.normalized().dot(parent_t), -1.0, 1.0))) : 0.0;
  // The azimuth about the parent axis too, so that the flower lands on the point.
  const Vec3 radial = v - v.dot(parent_t) * parent_t;
  const bool has_azimuth = radial.norm() > 1e-12 * std::max(length, 1e-300);
  const double azimuth = has_azimuth ? core::rad_to_deg(std::atan2(radial.dot(parent_t.cross(parent_s)), radial.dot(parent_s))) : 0.0;
  if (!whole_level) {
    BranchEdit& e = edit_of(level, branch);
    e.branch_length = length;
    e.down_angle = angle;
    if (has_azimuth) e.rotation_angle = azimuth;
  } else {
    level.params.branch_length = length / std::pow(level.params.length_ratio, b.generation - (is_cyme(level.type) ? 1 : 0));
    level.params.down_angle = angle;
  }
  check(out);
  return out;
}

}  // namespace anthesis::structure
