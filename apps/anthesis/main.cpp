// anthesis: the command-line tool. Parsing lives here (CLI11 is heavy to compile); the work
// is in commands.cpp and the libraries.
#include <CLI/CLI.hpp>
#include <iostream>

#include "commands.h"
#include "core/error.h"

namespace {
int fail(const std::string& msg) {
  std::cerr << "anthesis: error: " << msg << "\n";
  return 1;
}
}  // namespace

int main(int argc, char** argv) {
  using namespace anthesis;
  CLI::App app{"Anthesis: 3D flowers, made, reconstructed, written out.", "anthesis"};
  app.set_version_flag("--version", std::string("anthesis ") + ANTHESIS_VERSION);
  app.require_subcommand(1);

  auto add_params = [](CLI::App* c, cli::ParamArgs& p) {
    c->add_option("--preset", p.preset, "Start from a preset (anthesis presets lists them)");
    c->add_option("--params", p.params_file, "JSON file of parameters (flat or nested by component)")->check(CLI::ExistingFile);
    c->add_option("--set", p.sets, "Set one parameter, name=value (e.g. petal.width=0.3); repeatable");
  };
  cli::GenerateArgs gen;
  auto* g = app.add_subcommand("generate", "Make a flower from parameters and write it (.glb .gltf .obj .ply .stl .json)");
  add_params(g, gen.params);
  g->add_option("-o,--output", gen.outputs, "Output file; give several to write several formats")->required();
  g->add_option("--seed", gen.seed, "Random seed (same seed, same flower)");
  g->add_option("--lod", gen.lod, "Levels of detail to write (name_lod1.glb halves the triangles, ...)")->check(CLI::Range(1, 8));

  cli::BloomArgs bl;
  auto* b = app.add_subcommand("bloom", "Make a flower's blooming animation (glTF morph targets and node rotations)");
  add_params(b, bl.params);
  b->add_option("-o,--output", bl.output, "Output .glb or .gltf")->required();
  b->add_option("--seed", bl.seed, "Random seed");
  b->add_option("--frames", bl.frames, "Keyframes (default animation.frame_num)")->check(CLI::Range(2, 10000));
  b->add_option("--fps", bl.fps, "Frames a second (default animation.fps)")->check(CLI::Range(1, 1000));
  b->add_option("--frame-meshes", bl.frames_dir, "Also write one GLB a frame into this folder");

  cli::ParamsArgs pa;
  auto* pr = app.add_subcommand("params", "List every parameter with type, range, default and meaning");
  pr->add_flag("--json", pa.json, "As JSON");
  pr->add_flag("--markdown", pa.markdown, "As a Markdown table");
  pr->add_flag("--values", pa.values, "Print the values a preset and --set give, as parameter JSON");
  add_params(pr, pa.params);

  bool presets_json = false;
  auto* ps = app.add_subcommand("presets", "List the presets");
  ps->add_flag("--json", presets_json, "One JSON object a line");

  cli::GardenArgs ga;
  auto* gd = app.add_subcommand("garden", "Lay out many varied flowers in blossom clusters on a ground patch, as one GLB");
  gd->add_option("--count", ga.count, "Number of flowers")->check(CLI::Range(1, 1000000));
  gd->add_option("--seed", ga.seed, "Random seed");
  gd->add_option("--presets", ga.presets, "Presets to draw from (comma-separated)")->delimiter(',');
  gd->add_option("--size", ga.size, "Side of the ground patch in metres (default from the count)")->check(CLI::Range(0.0, 1e5));
  gd->add_option("--variants", ga.variants, "Distinct flowers a preset")->check(CLI::Range(1, 64));
  gd->add_option("-o,--output", ga.output, "Output .glb or .gltf")->required();

  cli::RenderArgs ren;
  auto* r = app.add_subcommand("render", "Ray-trace a PNG preview of a model");
  r->add_option("input", ren.input, "Model (.glb .gltf .obj .ply .stl .json)")->required();
  r->add_option("-o,--output", ren.output, "Output PNG")->required();
  r->add_option("--width", ren.options.width, "Image width in pixels")->check(CLI::Range(16, 8192));
  r->add_option("--height", ren.options.height, "Image height in pixels")->check(CLI::Range(16, 8192));
  r->add_option("--azimuth", ren.options.azimuth, "Camera azimuth about +Y, degrees");
  r->add_option("--elevation", ren.options.elevation, "Camera elevation, degrees")->check(CLI::Range(-90.0, 90.0));
  r->add_option("--projection", ren.projection, "perspective or orthographic")
      ->check(CLI::IsMember({"perspective", "orthographic"}));
  r->add_option("--fov", ren.options.fov, "Vertical field of view, degrees")->check(CLI::Range(1.0, 120.0));
  r->add_option("--background", ren.background, "#rrggbb, #rrggbbaa, or none for transparent");
  r->add_option("--antialias", ren.options.antialias, "Rays per pixel along each axis")->check(CLI::Range(1, 8));
  r->add_option("--ao-samples", ren.options.ao_samples, "Sky-light rays per sample")->check(CLI::Range(0, 256));
  r->add_option("--seed", ren.options.seed, "Sampling seed");
  r->add_flag("--frame-flowers", ren.options.frame_flowers, "Fit the view to the flowers, not the stems and leaves");

  cli::EvalArgs ev;
  auto* e = app.add_subcommand("eval", "Chamfer and Hausdorff distances between two models (JSON), organ by organ with --report");
  e->add_option("truth", ev.truth, "Reference model")->required();
  e->add_option("other", ev.other, "Model to measure")->required();
  e->add_option("--samples", ev.samples, "Points sampled on each surface")->check(CLI::Range(1, 100000000));
  e->add_option("--seed", ev.seed, "Sampling seed");
  e->add_option("--report", ev.report, "Also write an organ-by-organ Markdown report: matched organs, unit-cube Chamfer and "
                                       "Hausdorff, topology against each kind");
  e->add_option("--report-json", ev.report_json, "The organ-by-organ report as JSON");

  cli::ValidateArgs val;
  auto* v = app.add_subcommand("validate", "Topology report: closed, manifold, oriented, self-intersections");
  v->add_option("input", val.input, "Mesh or model file")->required();
  v->add_flag("--solid", val.solid, "Exit with status 2 unless the mesh is a printable solid");
  v->add_flag("--json", val.json, "Print the report as JSON");
  v->add_flag("--no-weld", val.no_weld, "Do not merge vertices at identical positions first");

  cli::SolidArgs so;
  auto* sd = app.add_subcommand("solid", "Merge a flower into one watertight solid for 3D printing (.stl, .3mf in mm, .ply)");
  sd->add_option("input", so.input, "Model or plant (.glb .gltf .obj .ply .stl .json); without it, a flower from --preset/--params");
  add_params(sd, so.params);
  sd->add_option("--seed", so.seed, "Random seed of a generated flower");
  sd->add_option("-o,--output", so.output, "Output .stl, .3mf or .ply")->required();
  sd->add_option("--scale", so.scale, "Print scale (1 = life size; output in millimetres)")->check(CLI::Range(1e-4, 1e4));
  sd->add_option("--min-thickness", so.min_thickness, "Thinnest wall at print scale, mm")->check(CLI::Range(0.0, 100.0));
  sd->add_option("--inflation", so.inflation, "Petal inflation ratio r (paper 002 Fig. 8)")->check(CLI::Range(0.01, 20.0));
  sd->add_flag("--volumetric", so.volumetric, "Use the level-set union instead of exact booleans");
  sd->add_option("--voxel", so.voxel, "Voxel size of the level-set union, mm (default: a third of the min thickness)")
      ->check(CLI::Range(0.0, 100.0));

  cli::DiagramArgs dg;
  auto* dgc = app.add_subcommand("diagram", "Build and edit an inflorescence or floral diagram (paper 002 gestures)");
  dgc->add_option("input", dg.input, "Diagram JSON (inflorescence, or floral with \"whorls\")")->check(CLI::ExistingFile);
  dgc->add_option("--preset", dg.preset, "A named inflorescence: raceme umbel dichasium drepanium spike corymb panicle "
                                         "compound-raceme compound-umbel cincinnus raceme-of-umbels drepanium-of-dichasia");
  dgc->add_flag("--floral", dg.floral, "Start from the default floral diagram");
  dgc->add_option("--edit", dg.edits,
                  "Edit, in order; repeatable. Inflorescence: [LEVEL:]NAME[@BRANCH]=VALUE (Hs Hb Hd Lb av ar Rb rL rR N), "
                  "move-bottom=DY, translate=X,Y,Z, drag-flower@B=X,Y,Z, engraft@B=PRESET|FILE. Floral: petal.size=V, "
                  "stamen[2].rotation=V, ring1.count=V, pistil.size=V, center=DX,DZ");
  dgc->add_option("--components", dg.components, "Sketch JSON or built-in sketch whose components are mapped onto the diagram");
  dgc->add_option("-o,--output", dg.outputs, "Output: .json (the diagram), a model (.glb .gltf .obj .ply .stl) or .png")->required();

  cli::SketchArgs sk;
  auto* skc = app.add_subcommand("sketch", "Build a flower from strokes and diagrams (a sketch JSON) and write it");
  skc->add_option("input", sk.input, "Sketch JSON: components' strokes, floral diagram, inflorescence")->check(CLI::ExistingFile);
  skc->add_option("--example", sk.example, "A built-in sketch: lily, lily-panicle, bellflower-raceme");
  skc->add_option("-o,--output", sk.outputs, "Output model (.glb .gltf .obj .ply .stl .json) or .png; repeatable")->required();
  skc->add_option("--write-strokes", sk.write_strokes, "Also write the sketch document (strokes and diagrams) as JSON");
  skc->add_flag("--no-lod", sk.no_lod, "Do not simplify components by the size of their destination");

  auto* vol = app.add_subcommand("volume", "Volume files (CT): info, convert between formats, slice to PNG");
  vol->require_subcommand(1);
  const std::string formats = "NRRD (.nrrd .nhdr), NIfTI (.nii .nii.gz), MetaImage (.mha .mhd), TIFF stack (.tif), "
                              "a folder of TIFF or DICOM slices, raw with a JSON sidecar (.raw/.json)";
  cli::VolumeInfoArgs vinfo;
  auto* vi = vol->add_subcommand("info", "Dimensions, spacing, origin, direction and value range of a volume");
  vi->add_option("input", vinfo.input, "Volume: " + formats)->required();
  vi->add_flag("--json", vinfo.json, "Print JSON");
  cli::VolumeConvertArgs vconv;
  auto* vc = vol->add_subcommand("convert", "Convert a volume to another format (by the output's extension) or type");
  vc->add_option("input", vconv.input, "Volume: " + formats)->required();
  vc->add_option("output", vconv.output, "Output volume; a folder name writes TIFF slices (or DICOM with --format dicom)")
      ->required();
  vc->add_option("--type", vconv.type, "Voxel type of the output: uint8, uint16, float (values clamped and rounded)");
  vc->add_option("--format", vconv.format, "Output format: nrrd nifti metaimage tiff tiff-slices dicom raw");
  vc->add_flag("--no-compress", vconv.no_compress, "Write uncompressed data");
  cli::VolumeSliceArgs vsl;
  auto* vs = vol->add_subcommand("slice", "Write a cross section as a grey PNG: axis slice, plane, or ellipsoidal section");
  vs->add_option("input", vsl.input, "Volume: " + formats)->required();
  vs->add_option("-o,--output", vsl.output, "Output .png")->required();
  vs->add_option("--axis", vsl.axis, "Axis slice across x, y or z (default z)");
  vs->add_option("--index", vsl.index, "Slice index (default: the middle)");
  vs->add_option("--plane", vsl.plane_center, "Plane section through X,Y,Z (mm)");
  vs->add_option("--right", vsl.right, "Plane: the image's right direction X,Y,Z (default 1,0,0)");
  vs->add_option("--down", vsl.down, "Plane: the image's down direction X,Y,Z (default 0,1,0)");
  vs->add_option("--pitch", vsl.pitch, "Plane: mm a pixel (default: the finest voxel pitch)")->check(CLI::Range(0.0, 1e4));
  vs->add_option("--ellipsoid", vsl.ellipsoid_center, "Ellipsoidal section (CT paper Fig. 4g) centred on X,Y,Z (mm)");
  vs->add_option("--b1", vsl.b1, "Ellipsoid: receptacle axis X,Y,Z (default 0,0,1)");
  vs->add_option("--b2", vsl.b2, "Ellipsoid: second axis X,Y,Z (default 1,0,0)");
  vs->add_option("--radii", vsl.radii, "Ellipsoid: semi-axes along b1,b2,b3, mm (default 10,10,10)");
  vs->add_option("--max-polar", vsl.max_polar, "Ellipsoid: rows run from the pole to this angle, degrees")
      ->check(CLI::Range(1.0, 180.0));
  vs->add_option("--size", vsl.size, "Plane or ellipsoid: W,H pixels");
  vs->add_option("--window", vsl.window, "Grey window LO,HI (default: the volume's range)");

  // A model file or a generated flower, for the commands that take either.
  auto add_source = [&](CLI::App* c, cli::PlantSource& src, const std::string& seed_help) {
    c->add_option("input", src.input, "Model or plant (.glb .gltf .obj .ply .stl .json); without it, a flower from --preset/--params");
    add_params(c, src.params);
    c->add_option("--unit", src.unit, "Length unit of the input model: m (default), cm, mm, in");
    c->add_option("--seed", src.seed, seed_help);
  };
  auto* syn = app.add_subcommand("synth", "Simulate an instrument on a flower, with ground truth (ct, photo, scan)");
  syn->require_subcommand(1);
  cli::SynthCtArgs sct;
  auto* sc = syn->add_subcommand("ct", "Simulated X-ray CT: volume, label volume, organ volumes, the CT method's session");
  add_source(sc, sct.source, "Random seed of a generated flower and of the noise");
  sc->add_option("-o,--output", sct.output, "Output folder")->required();
  sc->add_option("--voxel", sct.voxel, "Voxel pitch, mm (CT paper Table 1: 0.14-0.27)")->check(CLI::Range(0.01, 10.0));
  sc->add_option("--noise", sct.noise, "Detector noise, fraction of full scale")->check(CLI::Range(0.0, 1.0));
  sc->add_option("--psf", sct.psf, "Point-spread blur, voxels")->check(CLI::Range(0.0, 10.0));
  sc->add_flag("--contact", sct.contact, "Press neighbouring petals into contact (no air between them)");
  sc->add_flag("--whole", sct.whole, "Scan stems and leaves too, not only the flower head");
  sc->add_option("--volume-format", sct.extension, "Volume files: nrrd (default), nii.gz, nii, mha, tif");

  cli::SynthPhotoArgs sph;
  auto* sp = syn->add_subcommand("photo", "Simulated photo: image, a mask a petal, occlusion order, visibility, camera, centre pixel");
  add_source(sp, sph.source, "Random seed of a generated flower, the sampling and the clutter");
  sp->add_option("-o,--output", sph.output, "Output folder")->required();
  sp->add_option("--width", sph.width, "Pixels")->check(CLI::Range(16, 8192));
  sp->add_option("--height", sph.height, "Pixels")->check(CLI::Range(16, 8192));
  sp->add_option("--azimuth", sph.azimuth, "Degrees about the up axis");
  sp->add_option("--elevation", sph.elevation, "Degrees above the horizon; 90 is a top view")->check(CLI::Range(-90.0, 90.0));
  sp->add_flag("--perspective", sph.perspective, "Perspective instead of the parallel projection paper 001 assumes");
  sp->add_option("--fov", sph.fov, "Perspective field of view, degrees")->check(CLI::Range(1.0, 120.0));
  sp->add_flag("--clutter", sph.clutter, "A cluttered background instead of a plain one");

  cli::SynthScanArgs ssc;
  auto* ss = syn->add_subcommand("scan", "Simulated part scans (paper 003): reference scan, parts cut, bent, scanned one-sided, placed");
  add_source(ss, ssc.source, "Random seed of a generated flower, the noise and the placements");
  ss->add_option("-o,--output", ssc.output, "Output folder")->required();
  ss->add_option("--spacing", ssc.spacing, "Sample spacing on the surface, mm")->check(CLI::Range(0.01, 100.0));
  ss->add_option("--noise", ssc.noise, "Range noise, mm")->check(CLI::Range(0.0, 100.0));
  ss->add_option("--views", ssc.views, "Reference views on a ring (plus one from above)")->check(CLI::Range(1, 64));
  ss->add_option("--bend", ssc.bend, "Droop of a cut part's tip, fraction of its length")->check(CLI::Range(0.0, 2.0));

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& err) {
    return app.exit(err);
  }
  try {
    if (*g) return cli::run_generate(gen);
    if (*b) return cli::run_bloom(bl);
    if (*pr) return cli::run_params(pa);
    if (*ps) return cli::run_presets(presets_json);
    if (*gd) return cli::run_garden(ga);
    if (*r) return cli::run_render(ren);
    if (*e) return cli::run_eval(ev);
    if (*v) return cli::run_validate(val);
    if (*sd) return cli::run_solid(so);
    if (*dgc) return cli::run_diagram(dg);
    if (*skc) return cli::run_sketch(sk);
    if (*vi) return cli::run_volume_info(vinfo);
    if (*vc) return cli::run_volume_convert(vconv);
    if (*vs) return cli::run_volume_slice(vsl);
    if (*sc) return cli::run_synth_ct(sct);
    if (*sp) return cli::run_synth_photo(sph);
    if (*ss) return cli::run_synth_scan(ssc);
  } catch (const InputError& err) {
    return fail(err.what());
  } catch (const FormatError& err) {
    return fail(err.what());
  } catch (const IoError& err) {
    return fail(err.what());
  } catch (const std::exception& err) {
    return fail(std::string("internal: ") + err.what());
  }
  return 1;
}
