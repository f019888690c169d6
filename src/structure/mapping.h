#pragma once
/// Mapping after paper 002 (Section "Mapping", Fig. 7): geometric components are translated,
/// rotated and scaled onto the destinations of the structure diagrams (a stem onto an axis, a
/// petal onto a petal site, a whole flower onto a flower sphere), only where their kind
/// belongs, and each mapped component is simplified by the size of its destination (levels of
/// detail). The result is a flower::Plant like any other.
#include <vector>

#include "core/transform.h"
#include "flower/plant.h"
#include "structure/floral_diagram.h"
#include "structure/inflorescence.h"
#include "structure/sketch.h"

namespace anthesis::structure {

/// Can a component of kind `component` go onto a destination of kind `destination`? Petal and
/// sepal components go on petal and sepal sites, stamens on stamen sites, pistils on the pistil,
/// stems on axes (OrganKind::Stem); a receptacle goes under the floral diagram's centre.
bool can_map(flower::OrganKind component, flower::OrganKind destination);

/// The transform that puts `c` on a floral-diagram site (scale: site size over component
/// length). Throws InputError when the component's kind does not belong there.
core::Transform map_onto_site(const Component& c, const FloralSite& site);
/// The transform that puts a stem component on a diagram axis (its chord onto the axis).
core::Transform map_onto_axis(const Component& c, const DiagramAxis& axis);

struct MappingOptions {
  /// Simplify each mapped component to (mapped size / drawn size)^2 of its triangles: a
  /// component keeps the triangle density it was drawn with.
  bool lod = true;
  double lod_min_ratio = 0.2; ///< smallest triangle ratio a mapped component keeps, (0, 1]
  double sink = 0.12;         ///< organ bases sink into the receptacle by this much of its height
};

/// The components the mapping draws from: the first of each kind is the default; a whorl of
/// the floral diagram takes the first component of its own kind (petal and sepal stand in for
/// each other when one is missing).
struct ComponentSet {
  std::vector<Component> components;
  /// The component of `kind`, or nullptr.
  const Component* find(flower::OrganKind kind) const;
};

/// One flower from the floral diagram in its own frame (receptacle base at the origin, +Y the
/// flower axis): receptacle (root), then every whorl's elements and the pistil as its children.
/// Without a receptacle component, a small disc-like one is made. Throws InputError when a
/// whorl has no component of its kind.
flower::Plant map_flower(const ComponentSet& set, const FloralDiagram& floral, const MappingOptions& opt = {});

/// A whole plant: with an inflorescence, the stem component on every axis and the flower of
/// the floral diagram on every flower sphere (scaled so its radius is the sphere's); without
/// one, the stem as drawn with the flower at its tip at its drawn size. The plant's
/// inflorescence lists each flower's receptacle.
flower::Plant map_plant(const ComponentSet& set, const FloralDiagram& floral, const InflorescenceDiagram* inflorescence,
                        const MappingOptions& opt = {});

/// The diagram itself as a model: a thin tube for each axis and a sphere for each flower.
flower::Plant diagram_model(const InflorescenceLayout& layout);

}  // namespace anthesis::structure
