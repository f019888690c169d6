// anthesis diagram and anthesis sketch: structure diagrams and stroke-built flowers.
#include <cstdio>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>

#include "cli.h"
#include "core/error.h"
#include "core/file_io.h"
#include "core/image.h"
#include "structure/diagram_image.h"
#include "structure/document.h"
#include "structure/edits.h"

namespace anthesis::cli {

namespace {

render::RenderOptions png_view() {
  render::RenderOptions o;
  o.width = o.height = 640;
  return o;
}

structure::InflorescenceDiagram resolve_diagram(const std::string& value) {
  if (core::file_extension(value) == "json") return structure::inflorescence_from_json(core::read_text_file(value), value);
  return structure::named_inflorescence(value);
}

structure::SketchDocument load_components(const std::string& source) {
  if (core::file_extension(source) == "json") return structure::sketch_from_json(core::read_text_file(source), source);
  return structure::example_sketch(source);
}


struct DiagramArgs {
  std::string input;                ///< diagram JSON (inflorescence or floral); empty: --preset or --floral
  std::string preset;               ///< a named inflorescence (raceme, panicle, ...)
  bool floral = false;              ///< start from the default floral diagram
  std::vector<std::string> edits;   ///< edit operations, in order
  std::string components;           ///< sketch JSON or example name whose components are mapped
  std::vector<std::string> outputs; ///< .json (the diagram), a model (.glb ...), or .png
  render::RenderOptions view = png_view();  ///< of .png outputs of a model
  bool render_3d = false;           ///< a floral diagram's PNG as the 3D flower instead of the plan
};

struct SketchArgs {
  std::string input;                ///< sketch JSON; empty: --example
  std::string example;              ///< a built-in sketch
  std::vector<std::string> outputs; ///< models (.glb .gltf .obj .ply .stl .json) or .png
  std::string write_strokes;        ///< also write the sketch document (strokes) here
  bool no_lod = false;
  render::RenderOptions view = png_view();
};

int run_diagram(const DiagramArgs& a) {
  if (a.outputs.empty()) throw InputError("diagram: give at least one output (-o)");
  for (const std::string& out : a.outputs) check_output_folder(out);
  bool floral = a.floral;
  structure::InflorescenceDiagram inf;
  structure::FloralDiagram fl;
  if (!a.input.empty()) {
    if (!a.preset.empty()) throw InputError("diagram: give an input file or --preset, not both");
    const std::string text = core::read_text_file(a.input);
    const auto j = nlohmann::json::parse(text, nullptr, false);
    if (j.is_discarded()) throw FormatError(a.input + ": not valid JSON");
    floral = j.is_object() && (j.contains("whorls") || j.contains("pistil"));
    if (floral)
      fl = structure::floral_from_json(text, a.input);
    else
      inf = structure::inflorescence_from_json(text, a.input);
  } else if (!a.preset.empty()) {
    if (floral) throw InputError("diagram: --preset names an inflorescence; --floral starts a floral diagram");
    inf = structure::named_inflorescence(a.preset);
  } else if (!floral) {
    inf = structure::named_inflorescence("raceme");
  }
  // The edits are one change: applied in whatever order the diagram allows.
  if (floral)
    fl = structure::apply_edits(fl, a.edits);
  else
    inf = structure::apply_edits(inf, a.edits, resolve_diagram);

  std::optional<structure::SketchDocument> comps;
  if (!a.components.empty()) comps = load_components(a.components);
  for (const std::string& out : a.outputs) {
    if (core::file_extension(out) == "json") {
      core::write_file_atomic(out, floral ? structure::floral_to_json(fl) : structure::inflorescence_to_json(inf));
      std::cerr << "wrote " << out << "\n";
      continue;
    }
    if (floral && core::file_extension(out) == "png" && !a.render_3d) {  // the botanist's plan of the flower
      core::write_png(structure::draw_floral_diagram(fl, a.view.width), out);
      std::cerr << "wrote " << out << " (the floral diagram, " << a.view.width << " x " << a.view.width << ")\n";
      continue;
    }
    flower::Plant model;
    if (floral) {
      structure::SketchDocument doc = comps ? *comps : structure::example_sketch("lily");
      doc.floral = fl;
      doc.inflorescence.reset();
      structure::ComponentSet set;
      for (const auto& s : doc.components) set.components.push_back(structure::build_component(s));
      model = structure::map_flower(set, fl, doc.mapping);
      model.name = "floral diagram";
    } else if (comps) {
      structure::SketchDocument doc = *comps;
      doc.inflorescence = inf;
      model = structure::build_plant(doc);
    } else {
      model = structure::diagram_model(structure::layout(inf));
    }
    write_model(model, out, &a.view);
    std::cerr << "wrote " << out << " (" << model.organs.size() << " organs)\n";
  }
  if (floral) {
    const auto sites = structure::layout(fl);
    std::printf("floral diagram: %zu rings, %zu elements and a pistil\n", fl.whorls.size(), sites.size() - 1);
  } else {
    const structure::InflorescenceLayout l = structure::layout(inf);
    std::printf("%s inflorescence%s: %zu axes, %zu flowers\n", std::string(structure::inflorescence_type_name(inf.type)).c_str(),
                inf.grafts.empty() ? "" : " (compound)", l.axes.size(), l.flowers.size());
  }
  return 0;
}

int run_sketch(const SketchArgs& a) {
  if (a.outputs.empty()) throw InputError("sketch: give at least one output (-o)");
  for (const std::string& out : a.outputs) check_output_folder(out);
  if (!a.input.empty() && !a.example.empty()) throw InputError("sketch: give a strokes file or --example, not both");
  structure::SketchDocument doc = a.input.empty() ? structure::example_sketch(a.example.empty() ? "lily" : a.example)
                                                  : structure::sketch_from_json(core::read_text_file(a.input), a.input);
  if (a.no_lod) doc.mapping.lod = false;
  if (!a.write_strokes.empty()) {
    check_output_folder(a.write_strokes);
    core::write_file_atomic(a.write_strokes, structure::sketch_to_json(doc));
    std::cerr << "wrote " << a.write_strokes << "\n";
  }
  const flower::Plant plant = structure::build_plant(doc);
  for (const auto& o : plant.organs)  // a flower may lack organs: the diagram's rings without one are left out, and said
    if (const auto it = o.attributes.find("rings_left_out"); it != o.attributes.end()) {
      std::fprintf(stderr, "anthesis: note: no %s component was drawn: the floral diagram's places for them are left empty\n",
                   std::get<std::string>(it->second).c_str());
      break;
    }
  const int64_t triangles = plant.triangle_count();
  for (const std::string& out : a.outputs) {
    write_model(plant, out, &a.view);
    std::cerr << "wrote " << out << " (" << plant.organs.size() << " organs, " << plant.inflorescence.flowers.size() << " flowers, "
              << triangles << " triangles)\n";
  }
  return 0;
}

}  // namespace

void add_structure_commands(CLI::App& app, Commands& out) {
  auto dg = std::make_shared<DiagramArgs>();
  auto* dgc = app.add_subcommand("diagram", "Build and edit an inflorescence or floral diagram (paper 002 gestures)");
  dgc->add_option("input", dg->input, "Diagram JSON (inflorescence, or floral with \"whorls\")")->check(CLI::ExistingFile);
  dgc->add_option("--preset", dg->preset, "A named inflorescence: raceme umbel dichasium drepanium spike corymb panicle "
                                         "compound-raceme compound-umbel cincinnus raceme-of-umbels drepanium-of-dichasia");
  dgc->add_flag("--floral", dg->floral, "Start from the default floral diagram");
  dgc->add_option("--edit", dg->edits,
                  "Edit, in order; repeatable. Inflorescence: [LEVEL:]NAME[@BRANCH]=VALUE (Hs Hb Hd Lb av ar Rb rL rR N), "
                  "move-bottom=DY, translate=X,Y,Z, drag-flower@B=X,Y,Z, engraft@B=PRESET|FILE. Floral: petal.size=V, "
                  "stamen[2].rotation=V, ring1.count=V, pistil.size=V, center=DX,DZ");
  dgc->add_option("--components", dg->components, "Sketch JSON or built-in sketch whose components are mapped onto the diagram");
  dgc->add_option("-o,--output", dg->outputs, "Output: .json (the diagram), a model (.glb .gltf .obj .ply .stl) or .png (a floral "
                                              "diagram's: its plan, as botanists draw it)")->required();
  add_fields(dgc, dg->view, render::render_option_table(), {"width", "height", "azimuth", "elevation", "frame_flowers", "zoom"});
  dgc->add_flag("--render-3d", dg->render_3d, "Draw a floral diagram's PNG as the 3D flower instead of its plan");

  out.push_back({dgc, [dg] { return run_diagram(*dg); }});

  auto sk = std::make_shared<SketchArgs>();
  auto* skc = app.add_subcommand("sketch", "Build a flower from strokes and diagrams (a sketch JSON) and write it");
  skc->add_option("input", sk->input, "Sketch JSON: components' strokes, floral diagram, inflorescence")->check(CLI::ExistingFile);
  skc->add_option("--example", sk->example, "A built-in sketch: lily, lily-panicle, bellflower-raceme");
  skc->add_option("-o,--output", sk->outputs, "Output model (.glb .gltf .obj .ply .stl .json) or .png; repeatable")->required();
  add_fields(skc, sk->view, render::render_option_table(), {"width", "height", "azimuth", "elevation", "frame_flowers", "zoom"});
  skc->add_option("--write-strokes", sk->write_strokes, "Also write the sketch document (strokes and diagrams) as JSON");
  skc->add_flag("--no-lod", sk->no_lod, "Do not simplify components by the size of their destination");
  out.push_back({skc, [sk] { return run_sketch(*sk); }});
}

}  // namespace anthesis::cli
