#pragma once
// Private to src/solid: the joins a person would add to keep a print in one piece (struts
// between organs that do not touch, balls where parts meet in a point) and which flower each
// organ belongs to.
#include <optional>
#include <vector>

#include "core/mesh.h"
#include "flower/plant.h"

namespace anthesis::solid::detail {

/// A capped cylinder of radius r from a (on the organ) to b (on its parent).
core::TriangleMesh strut(const core::Vec3& a, const core::Vec3& b, double r);
/// Struts that join every component of `m` but the largest to the nearest point of the largest.
std::vector<core::TriangleMesh> join_components(const core::TriangleMesh& m, double r);
/// A small ball about a contact point, turned and shifted by a hair seeded by `salt`.
core::TriangleMesh contact_ball(const core::Vec3& c, double r, size_t salt);
/// Positions that vertices of two different parts share: where the parts would only touch.
std::vector<core::Vec3> shared_positions(const std::vector<core::TriangleMesh>& parts);
/// Positions held by more than one vertex of the mesh.
std::vector<core::Vec3> coincident_vertices(const core::TriangleMesh& m);

/// For each organ of `joined` (its closed pieces together, mm) that does not touch its
/// parent's, a strut from the organ's origin's nearest point to the parent; nothing where it
/// touches. Organs are tested in parallel.
std::vector<std::optional<core::TriangleMesh>> organ_struts(const flower::Plant& plant, const std::vector<core::TriangleMesh>& joined,
                                                            const core::Mat4& to_mm, double wall);

/// The flower each organ belongs to (a group id from 0; -1 for none): the inflorescence's
/// named flowers, and a flower of its own for each receptacle in none.
std::vector<int> flower_groups(const flower::Plant& plant);

}  // namespace anthesis::solid::detail
