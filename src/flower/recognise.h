#pragma once
/// Organs recognised by shape, for a model whose parts name no organ kinds (an artist's mesh
/// with nodes "Object_3", an OBJ of one group, a scan merged into one mesh).
#include <string>

#include "flower/plant.h"

namespace anthesis::flower {

struct Recognition {
  int parts = 0;       ///< connected parts classified
  int recognised = 0;  ///< of them, given a kind other than Other
  /// "6 petals, 1 stem, 2 leaves" (kinds in declaration order), or "" when none was found.
  std::string summary;
};

/// True when no organ of the plant names a kind (every one is OrganKind::Other).
bool needs_recognition(const Plant& plant);

/// The plant re-made of its connected parts, one organ a part (in plant coordinates, each a
/// root, its material kept), each classified by shape. A part's extents along its principal
/// axes (e1 >= e2 >= e3) sort it: a tube (e1 over 4 e2, a round section: e3 over half e2) is
/// a shaft, a sheet (e3 under 0.3 e2) a flat organ, anything else a body. Then by place: the
/// longest shaft reaching the plant's lowest tenth is the stem and its top the head (without
/// one, the top of the highest body, else the centre of the upper sheets); sheets that reach
/// the head (their nearest point within a third of their length) are petals (sepals when
/// green), other sheets leaves; shafts that reach it stamens, of two or more the most upright
/// and nearest the axis a pistil, shafts away from it branches of the stem; a body at the head
/// the receptacle. Other bodies stay Other. Lengths are relative, so any unit works.
Plant recognise_organs(const Plant& plant, Recognition* report = nullptr);

}  // namespace anthesis::flower
