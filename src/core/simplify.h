#pragma once
/// Mesh simplification for levels of detail (meshoptimizer's edge collapse with quadrics).
#include <vector>

#include "core/mesh.h"

namespace anthesis::core {

struct SimplifyOptions {
  double ratio = 0.5;        ///< target triangle count over the input's, (0, 1]
  double max_error = 0.02;   ///< largest allowed deviation, over the mesh's bounding-box diagonal
  bool lock_border = true;   ///< keep open boundaries (petal outlines) in place
};

struct SimplifyResult {
  TriangleMesh mesh;         ///< only the vertices still used; attributes kept
  double error = 0.0;        ///< deviation reached, over the bounding-box diagonal
  std::vector<int> kept;     ///< for each output vertex, its index in the input
};

/// Simplifies `mesh`; a mesh already at or below the target is returned as it is.
SimplifyResult simplify(const TriangleMesh& mesh, const SimplifyOptions& opt = {});

}  // namespace anthesis::core
