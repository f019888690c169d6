#pragma once
/// The subcommands of the anthesis tool; main.cpp parses the command line into these options.
#include <cstdint>
#include <string>
#include <vector>

#include "flower/plant.h"
#include "render/render.h"

namespace anthesis::cli {

/// How a flower's parameters are chosen: a preset, then a JSON file, then --set assignments.
struct ParamArgs {
  std::string preset = "default";
  std::string params_file;
  std::vector<std::string> sets;
};

struct GenerateArgs {
  ParamArgs params;
  std::vector<std::string> outputs;  ///< one or more of .glb .gltf .obj .ply .stl .json
  uint64_t seed = 1;
  int lod = 1;                       ///< levels of detail (files name_lod1.glb ...)
};
int run_generate(const GenerateArgs& a);

struct BloomArgs {
  ParamArgs params;
  std::string output;
  uint64_t seed = 1;
  int frames = 0;  ///< 0: animation.frame_num
  int fps = 0;     ///< 0: animation.fps
  std::string frames_dir;  ///< also write one GLB a frame into this folder
};
int run_bloom(const BloomArgs& a);

struct ParamsArgs {
  bool json = false;
  bool markdown = false;
  ParamArgs params;       ///< with a preset or sets: print the resulting values as JSON
  bool values = false;
};
int run_params(const ParamsArgs& a);
int run_presets(bool json);

struct GardenArgs {
  int count = 60;
  uint64_t seed = 1;
  std::vector<std::string> presets;
  double size = 0.0;       ///< side of the ground patch, m; 0 chooses one from the count
  int variants = 6;        ///< distinct flowers a preset, shared by the instances
  std::string output;
};
int run_garden(const GardenArgs& a);

struct RenderArgs {
  std::string input;
  std::string output;
  render::RenderOptions options;
  std::string projection = "perspective";
  std::string background = "#f5f5f0";
};
int run_render(const RenderArgs& a);

struct EvalArgs {
  std::string truth;
  std::string other;
  int samples = 100000;
  uint64_t seed = 1;
  std::string report;       ///< organ-by-organ Markdown report
  std::string report_json;  ///< the same as JSON
};
int run_eval(const EvalArgs& a);

struct ValidateArgs {
  std::string input;
  bool solid = false;
  bool json = false;
  bool no_weld = false;
};
int run_validate(const ValidateArgs& a);

struct SolidArgs {
  std::string input;  ///< a model or plant file; empty: a flower from `params`
  ParamArgs params;
  uint64_t seed = 1;
  std::string output;
  double scale = 1.0;
  double min_thickness = 0.8;
  double inflation = 1.0;
  bool volumetric = false;
  double voxel = 0.0;
};
int run_solid(const SolidArgs& a);

struct DiagramArgs {
  std::string input;                ///< diagram JSON (inflorescence or floral); empty: --preset or --floral
  std::string preset;               ///< a named inflorescence (raceme, panicle, ...)
  bool floral = false;              ///< start from the default floral diagram
  std::vector<std::string> edits;   ///< edit operations, in order
  std::string components;           ///< sketch JSON or example name whose components are mapped
  std::vector<std::string> outputs; ///< .json (the diagram), a model (.glb ...), or .png
};
int run_diagram(const DiagramArgs& a);

struct SketchArgs {
  std::string input;                ///< sketch JSON; empty: --example
  std::string example;              ///< a built-in sketch
  std::vector<std::string> outputs; ///< models (.glb .gltf .obj .ply .stl .json) or .png
  std::string write_strokes;        ///< also write the sketch document (strokes) here
  bool no_lod = false;
};
int run_sketch(const SketchArgs& a);

struct VolumeInfoArgs {
  std::string input;
  bool json = false;
};
int run_volume_info(const VolumeInfoArgs& a);

struct VolumeConvertArgs {
  std::string input;
  std::string output;
  std::string type;    ///< uint8, uint16 or float; empty keeps the type
  std::string format;  ///< a format name for folder outputs (dicom); empty: by the output's extension
  bool no_compress = false;
};
int run_volume_convert(const VolumeConvertArgs& a);

struct VolumeSliceArgs {
  std::string input;
  std::string output;  ///< .png
  std::string axis = "z";
  int64_t index = -1;  ///< -1: the middle slice
  std::string plane_center, right, down;        ///< a plane through a point (mm)
  std::string ellipsoid_center, b1, b2, radii;  ///< the CT paper's ellipsoidal section
  double max_polar = 120;
  std::string size;    ///< W,H pixels of a plane or ellipsoid section
  double pitch = 0;    ///< mm a pixel of a plane section; 0: the finest voxel pitch
  std::string window;  ///< LO,HI grey window; empty: the volume's range
};
int run_volume_slice(const VolumeSliceArgs& a);

/// Where a command's plant comes from: a model file (its lengths in `unit`: m, cm, mm or in),
/// or a flower generated from the parameters and seed.
struct PlantSource {
  std::string input;
  std::string unit = "m";
  ParamArgs params;
  uint64_t seed = 1;  ///< of a generated flower, and of the command's own randomness
};

struct SynthCtArgs {
  PlantSource source;
  std::string output;       ///< folder
  double voxel = 0.2;
  double noise = 0.015;
  double psf = 0.5;
  bool contact = false;
  bool whole = false;       ///< scan stems and leaves too, not only the flower head
  std::string extension = "nrrd";  ///< volume file type: nrrd, nii.gz, mha, tif
};
int run_synth_ct(const SynthCtArgs& a);

struct SynthPhotoArgs {
  PlantSource source;
  std::string output;       ///< folder
  int width = 800;
  int height = 800;
  double azimuth = 0;
  double elevation = 80;
  bool perspective = false; ///< default: parallel projection (paper 001)
  double fov = 30;
  bool clutter = false;
};
int run_synth_photo(const SynthPhotoArgs& a);

struct SynthScanArgs {
  PlantSource source;
  std::string output;       ///< folder
  double spacing = 1.0;
  double noise = 0.1;
  int views = 8;
  double bend = 0.15;
};
int run_synth_scan(const SynthScanArgs& a);

// Shared by the commands.
/// The plant of a command: read from `input` (its lengths in `unit`: m, cm, mm or in), or
/// generated from the parameters.
flower::Plant plant_from(const std::string& input, const ParamArgs& params, uint64_t seed, const std::string& unit = "m");
inline flower::Plant plant_from(const PlantSource& s) { return plant_from(s.input, s.params, s.seed, s.unit); }
void check_output_folder(const std::string& path);
/// A model, plant JSON or sketch document (JSON with "components").
flower::Plant read_model(const std::string& path);
/// Any model format io::write_plant writes, or a PNG preview.
void write_model(const flower::Plant& plant, const std::string& path);

}  // namespace anthesis::cli
