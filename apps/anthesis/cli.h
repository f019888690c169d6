#pragma once
/// The command-line tool's parts: each command group (one file) registers its subcommands and
/// what each runs; main.cpp parses and runs the one given. CLI11 is heavy to compile, so only
/// the command files include this header.
#include <CLI/CLI.hpp>

#include <functional>
#include <string>
#include <string_view>
#include <vector>

#include "common.h"
#include "core/options.h"

namespace anthesis::cli {

/// A subcommand and the work it runs once the command line is parsed.
struct Command {
  CLI::App* app = nullptr;
  std::function<int()> run;
};
using Commands = std::vector<Command>;

void add_procedural_commands(CLI::App& app, Commands& out);  ///< generate, bloom, params, presets, garden
void add_model_commands(CLI::App& app, Commands& out);       ///< render, validate, solid
void add_measure_commands(CLI::App& app, Commands& out);     ///< eval, traits
void add_structure_commands(CLI::App& app, Commands& out);   ///< diagram, sketch
void add_volume_commands(CLI::App& app, Commands& out);      ///< volume info, convert, slice
void add_synth_commands(CLI::App& app, Commands& out);       ///< synth ct, photo, scan
void add_ct_commands(CLI::App& app, Commands& out);          ///< ct fit
void add_photo_commands(CLI::App& app, Commands& out);       ///< photo analyse
void add_studio_command(CLI::App& app, Commands& out);       ///< studio (runs anthesis-studio)

/// "min_thickness" -> "--min-thickness".
std::string flag_name(std::string_view field);

/// Binds the named fields of a library's options struct straight to --flags, with the range,
/// unit and help of the library's own table: a range is written once, in the library. A name
/// "field:flag" gives the field a flag of another name ("psf_sigma:psf" is --psf).
template <class Options>
void add_fields(CLI::App* c, Options& o, const core::OptionTable<Options>& table, std::initializer_list<const char*> names) {
  for (const std::string entry : names) {
    const size_t colon = entry.find(':');
    const std::string name = entry.substr(0, colon), flag = flag_name(colon == std::string::npos ? name : entry.substr(colon + 1));
    const core::OptionField<Options>* f = core::find_option(table, name);
    if (!f) throw std::logic_error("no option field " + name);
    std::string help = f->help;
    if (*f->unit) help += std::string(", ") + f->unit;
    std::visit(
        [&](auto member) {
          using T = std::decay_t<decltype(o.*member)>;
          if constexpr (std::is_same_v<T, bool>) {
            c->add_flag(flag, o.*member, help);
          } else if constexpr (std::is_same_v<T, uint64_t>) {
            c->add_option(flag, o.*member, help);
          } else {
            c->add_option(flag, o.*member, help)->check(CLI::Range(static_cast<T>(f->lo), static_cast<T>(f->hi)));
          }
        },
        f->member);
  }
}

/// --preset, --params and --set.
void add_params(CLI::App* c, ParamArgs& p);
/// --unit and --up (or `up_flag`, where --up names the output's) of a model file (`what` names it
/// in the help).
void add_frame(CLI::App* c, io::FileFrame& frame, const std::string& what, const std::string& up_flag = "--up");
/// A model file or a generated flower: input, --preset/--params/--set, --unit, --up, --seed.
void add_source(CLI::App* c, PlantSource& src, const std::string& seed_help);

}  // namespace anthesis::cli
