#pragma once
/// A sketch document: the strokes of every component, the floral diagram and (optionally) the
/// inflorescence diagram, as a sketching UI saves them (JSON), and the plant they make.
#include <optional>
#include <string>
#include <vector>

#include "flower/plant.h"
#include "structure/floral_diagram.h"
#include "structure/inflorescence.h"
#include "structure/mapping.h"
#include "structure/sketch.h"

namespace anthesis::structure {

struct SketchDocument {
  std::string name = "sketched flower";
  std::vector<ComponentSketch> components;
  FloralDiagram floral;
  std::optional<InflorescenceDiagram> inflorescence;  ///< none: one flower on the drawn stem
  MappingOptions mapping;
};

/// JSON:
/// {"name", "view": {"matrix": [16 numbers, column-major], "units": 0.001},
///  "components": [{"kind": "petal", "name", "strokes": [[[x, y], ...], ...] or
///                  [{"points": [[x, y], ...], "view": {...}}, ...], "radius_bottom",
///                  "radius_top", "cup", "inflation", "color": [r, g, b(, a)]}, ...],
///  "floral_diagram": {...}, "inflorescence": {...}, "lod": true}
/// A stroke without its own view takes the component's, then the document's. Throws
/// FormatError for text that is not JSON and InputError naming the first bad field.
SketchDocument sketch_from_json(const std::string& text, const std::string& what = "sketch");
std::string sketch_to_json(const SketchDocument& doc);

/// Builds every component, then maps them onto the diagrams.
flower::Plant build_plant(const SketchDocument& doc);

/// Built-in documents, drawn as a hand would (deterministic tremor): "lily" (a solitary
/// six-tepal flower on its stem) and "lily-panicle" (the same components mapped onto a
/// 20-flower panicle), "bellflower-raceme" (a raceme of small bells).
SketchDocument example_sketch(const std::string& name = "lily");
std::vector<std::string> example_sketch_names();

}  // namespace anthesis::structure
