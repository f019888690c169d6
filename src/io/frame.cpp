#include "io/frame.h"

#include <numbers>

#include "core/check.h"
#include "core/error.h"
#include "core/file_io.h"

namespace anthesis::io {

namespace {
/// +Y up to +Z up: a quarter turn about +X.
core::Quat y_to_z() { return core::Quat(Eigen::AngleAxisd(std::numbers::pi / 2.0, core::Vec3::UnitX())); }
bool is_print_format(const std::string& ext) { return ext == "stl" || ext == "3mf"; }
}  // namespace

double metres_per_unit(const std::string& unit, const std::string& what) {
  const std::string u = core::lower_case(unit);
  if (u == "m" || u == "meter" || u == "metre") return 1.0;
  if (u == "cm" || u == "centimeter" || u == "centimetre") return 0.01;
  if (u == "mm" || u == "millimeter" || u == "millimetre") return 0.001;
  if (u == "in" || u == "inch") return 0.0254;
  if (u == "micron" || u == "um") return 1e-6;
  if (u == "ft" || u == "foot") return 0.3048;
  throw InputError(what + " = '" + unit + "' is not one of m, cm, mm, in");
}

Up parse_up(const std::string& up, const std::string& what) {
  const std::string u = core::lower_case(up);
  if (u == "y" || u == "+y") return Up::Y;
  if (u == "z" || u == "+z") return Up::Z;
  throw InputError(what + " = '" + up + "' is not y or z");
}

std::string default_unit(const std::string& extension) { return is_print_format(core::lower_case(extension)) ? "mm" : "m"; }

Up default_up(const std::string& extension) { return is_print_format(core::lower_case(extension)) ? Up::Z : Up::Y; }

ResolvedFrame frame_of(const std::string& path, const FileFrame& frame) {
  const std::string ext = core::file_extension(path);
  ResolvedFrame r;
  r.unit_given = !frame.unit.empty();
  r.metres_per_unit = metres_per_unit(r.unit_given ? frame.unit : default_unit(ext));
  r.up = frame.up.empty() ? default_up(ext) : parse_up(frame.up);
  return r;
}

core::TriangleMesh to_file_frame(const core::TriangleMesh& mesh, const ResolvedFrame& f, bool on_bed) {
  core::TriangleMesh m = mesh;
  const double k = 1.0 / f.metres_per_unit;
  // The quarter turn as the exact swap it is, so a solid's corners on the float grid stay on it.
  auto turn = [&](const core::Vec3& p) { return f.up == Up::Z ? core::Vec3(p.x(), -p.z(), p.y()) : p; };
  for (core::Vec3& p : m.positions) p = turn(k == 1.0 ? p : core::Vec3(p * k));
  for (core::Vec3& n : m.normals) n = turn(n);
  if (on_bed && !m.positions.empty()) {
    const int axis = f.up == Up::Z ? 2 : 1;
    const double low = m.bounds().min[axis];
    for (core::Vec3& p : m.positions) p[axis] -= low;
  }
  return m;
}

core::TriangleMesh mm_to_print_frame(const core::TriangleMesh& mesh_mm, Up up) {
  ResolvedFrame f;
  f.metres_per_unit = 1.0;  // already millimetres
  f.up = up;
  return to_file_frame(mesh_mm, f, true);
}

void to_file_frame(flower::Plant& plant, const ResolvedFrame& f) {
  if (f.up == Up::Z) plant.rotate(y_to_z());
  if (f.metres_per_unit != 1.0) plant.scale_uniformly(1.0 / f.metres_per_unit);
}

void from_file_frame(flower::Plant& plant, const ResolvedFrame& f) {
  if (f.up == Up::Z) plant.rotate(y_to_z().conjugate());
  if (f.metres_per_unit != 1.0) plant.scale_uniformly(f.metres_per_unit);
}

}  // namespace anthesis::io
