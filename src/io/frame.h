#pragma once
/// How a file's coordinates map to Anthesis's. Inside, a plant is metres with +Y up (glTF's
/// convention). The printing formats follow the printers': STL is millimetres, 3MF declares its
/// unit, and both are +Z up with the plant's lowest point on the bed (z = 0).
#include <string>

#include "core/mesh.h"
#include "flower/plant.h"

namespace anthesis::io {

enum class Up { Y, Z };

/// A file's length unit and up axis, as a user overrides them (`--unit`, `--up`); empty
/// fields take the format's own (frame_of).
struct FileFrame {
  std::string unit;  ///< "" or m, cm, mm, in
  std::string up;    ///< "" or y, z
};

/// Metres per `unit` (m, cm, mm, in; also 3MF's meter, centimeter, millimeter, micron, inch,
/// foot). Throws InputError naming `what` for any other.
double metres_per_unit(const std::string& unit, const std::string& what = "--unit");
/// "y" or "z" as Up; throws InputError naming `what` otherwise.
Up parse_up(const std::string& up, const std::string& what = "--up");

/// The unit a file of this extension holds when nobody says: "mm" for STL and 3MF (a 3MF's
/// own declared unit wins on reading), "m" for the rest.
std::string default_unit(const std::string& extension);
/// +Z for STL and 3MF, +Y for the rest.
Up default_up(const std::string& extension);

/// The resolved frame of a file at `path`: the user's fields, else the format's.
struct ResolvedFrame {
  double metres_per_unit = 1.0;
  Up up = Up::Y;
  bool unit_given = false;  ///< the user said the unit (no guessing from the size)
};
ResolvedFrame frame_of(const std::string& path, const FileFrame& frame);

/// Anthesis's frame (metres, +Y up) to a file's: scaled to the file's unit, turned so +Y
/// becomes +Z when `up` is Z (x, y, z) -> (x, -z, y), a right-handed turn, not a mirror.
/// With `on_bed`, moved along the up axis so the lowest point is at 0.
core::TriangleMesh to_file_frame(const core::TriangleMesh& mesh, const ResolvedFrame& f, bool on_bed);
/// A mesh already in millimetres, Y up (a solid) to a printing file's frame.
core::TriangleMesh mm_to_print_frame(const core::TriangleMesh& mesh_mm, Up up);
/// A plant in Anthesis's frame turned and scaled into the file frame `f` (the inverse of
/// from_file_frame), through its roots' transforms.
void to_file_frame(flower::Plant& plant, const ResolvedFrame& f);
/// A plant read from a file in frame `f` brought to Anthesis's: turned back to +Y up and scaled
/// to metres (through its roots' transforms).
void from_file_frame(flower::Plant& plant, const ResolvedFrame& f);

}  // namespace anthesis::io
