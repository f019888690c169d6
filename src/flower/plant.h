#pragma once
/// The botanical model every pipeline ends in: a tree of organs, grouped into flowers.
#include <cstdint>
#include <string>
#include <vector>

#include "flower/organ.h"

namespace anthesis::flower {

/// One flower of an inflorescence: the organ at its base (usually its receptacle) and name.
struct FlowerUnit {
  std::string name;
  int root = -1;  ///< organ index
};

/// How the flowers sit on the stems: "solitary", "raceme", "umbel", ... (paper 002).
struct Inflorescence {
  std::string type = "solitary";
  std::vector<FlowerUnit> flowers;
};

struct Plant;

/// Keyframes of one property of one organ, interpolated linearly (rotations by slerp), as a
/// glTF animation channel.
struct AnimationChannel {
  enum class Path { Translation, Rotation, Scale, Weights };
  int organ = 0;
  Path path = Path::Rotation;
  /// Per key: 3 numbers (translation, scale), 4 (rotation x, y, z, w) or one a morph target.
  std::vector<double> values;
};

struct Animation {
  std::string name;
  std::vector<double> times;  ///< seconds, increasing, shared by every channel
  std::vector<AnimationChannel> channels;
  /// Numbers a key of the channel (3, 4, or the organ's morph target count).
  int width(const AnimationChannel& c, const Plant& plant) const;
};

struct Plant {
  std::string name = "plant";
  std::vector<Organ> organs;  ///< a parent always comes before its children
  Inflorescence inflorescence;
  std::vector<Animation> animations;

  /// Appends an organ and returns its index; throws InputError if its parent is not earlier.
  int add(Organ organ);
  /// "petal.3": kind and the organ's rank among organs of its kind.
  std::string organ_name(int index) const;
  /// Index of each organ among those of its kind.
  std::vector<int> kind_indices() const;
  int count(OrganKind kind) const;
  /// Triangles of every organ's mesh.
  int64_t triangle_count() const;
  /// Scales the whole plant uniformly about the origin (through its root organs' transforms),
  /// e.g. by 0.01 for a model made in centimetres. Root translation and scale keyframes scale
  /// with it.
  void scale_uniformly(double factor);
  /// Turns the whole plant about the origin (through its root organs' transforms and their
  /// translation and rotation keyframes), e.g. from a file's +Z up to +Y up.
  void rotate(const core::Quat& q);
  /// Organ frame -> plant frame, as a 4x4 matrix.
  core::Mat4 world_matrix(int index) const;
  /// The organ's mesh in plant coordinates.
  core::TriangleMesh world_mesh(int index) const;
  /// Every organ's mesh in plant coordinates, by index (empty for organs without triangles).
  std::vector<core::TriangleMesh> world_meshes() const;
  /// All organs in plant coordinates as one mesh (vertex colours from the base colours when
  /// `with_colors`).
  core::TriangleMesh merged_mesh(bool with_colors = false) const;
  core::Bounds bounds() const;
  /// Throws InputError naming the first organ with a bad parent, transform, mesh, morph target
  /// or animation channel.
  void check() const;
};

/// The length unit a model read in a unit of `read_metres_per_unit` metres was more likely
/// written in, judged by its largest extent: plants people model stand between a centimetre
/// and a few metres, so one over 5 m or under 2 mm gives another of m, cm and mm, of those that
/// fit that range the one nearest 30 cm; "" when it looks right as read (or like nothing).
std::string likely_unit(const Plant& plant, double read_metres_per_unit = 1.0);

}  // namespace anthesis::flower
