#pragma once
/// Diagram edits as one-line operations, as the CLI and the studio send them; each is one of
/// the paper's gestures (Fig. 3b, Fig. 5b) and keeps every constraint.
#include <functional>
#include <string>
#include <string_view>
#include <vector>

#include "structure/floral_diagram.h"
#include "structure/inflorescence.h"

namespace anthesis::structure {

/// Resolves the value of an engraft edit (a named inflorescence by default).
using DiagramResolver = std::function<InflorescenceDiagram(const std::string&)>;

/// Inflorescence edits: "[LEVEL:]NAME[@BRANCH]=VALUE".
///   Hs=0.4            gesture H on the whole inflorescence (also Hb C, Hd G, Lb D, Rb E,
///                     ar I, av, rL, rR, N)
///   b2:Lb=0.03        the sub-level engrafted on branch 2 (and below it)
///   Lb@3=0.08         one component: branch 3 of the main level
///   move-bottom=0.01  gesture A; translate=x,y,z gesture B
///   drag-flower@3=x,y,z      gesture F on branch 3 (drag-flower-all@3: the whole level)
///   engraft@3=umbel   engraft a diagram (resolved by `resolve`) onto branch 3
/// Throws InputError naming the edit and what is wrong.
InflorescenceDiagram apply_edit(const InflorescenceDiagram& d, std::string_view edit,
                                const DiagramResolver& resolve = named_inflorescence);

/// Floral edits: "RING.PARAM=VALUE", RING a kind (petal, sepal, stamen; "petal#1" its second
/// ring) or "ringK", with "[i]" for one element: "petal.size=0.03" (gesture B),
/// "stamen[2].rotation=40" (G), "ring0.down_angle=-30" (I), "petal.count=5",
/// "pistil.size=0.01" (E), "center=dx,dz" (D).
FloralDiagram apply_edit(const FloralDiagram& d, std::string_view edit);

/// Several edits as one change: each is applied when the diagram allows it, so their order does
/// not matter ("N=8" with "Hs=0.6" works whichever comes first: the branches fit once the stem
/// is taller). An edit no order allows throws its own error, saying it was tried after the rest.
InflorescenceDiagram apply_edits(const InflorescenceDiagram& d, const std::vector<std::string>& edits,
                                 const DiagramResolver& resolve = named_inflorescence);
FloralDiagram apply_edits(const FloralDiagram& d, const std::vector<std::string>& edits);

}  // namespace anthesis::structure
