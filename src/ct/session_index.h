#pragma once
/// What every CT fit shares about a session and its output: the session's clicks (mm, the CT
/// frame) in index space, each organ's name, and index-space meshes turned into plant organs
/// (metres, +Y up).
#include <string>
#include <vector>

#include "core/mesh.h"
#include "ct/preprocess.h"
#include "flower/plant.h"
#include "flower/session.h"

namespace anthesis::ct {

/// A session's points (mm) in index space. Throws InputError naming `session.<field>[i]` for a
/// point that is not finite or lies outside the volume.
std::vector<Vec3> session_points_to_index(const Preprocessed& pre, const std::vector<Vec3>& mm, const std::string& field);

/// The name an organ of a session goes by: its label, or its kind and index ("stamen.2").
std::string shaft_name(const flower::CtShaft& s, bool pistil, size_t index);
std::string sheet_name(const flower::CtSheet& s, size_t index);

/// CT shows no colour: each kind gets the false colour a segmentation viewer would give it.
flower::Material ct_material(flower::OrganKind kind);

/// An index-space mesh as a plant organ: CT millimetres, then the plant's metres, +Y up, with
/// normals, the kind's false colour and the attributes source = "ct" and label = `name`.
flower::Organ ct_organ(const volume::Grid& grid, const core::TriangleMesh& index_mesh, flower::OrganKind kind, const std::string& name);

}  // namespace anthesis::ct
