#include "client/cli.h"

#include <cstdio>
#include <string>

#include "CLI/CLI.hpp"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "absl/strings/str_join.h"
#include "client/commands/run.h"
#include "sim/models/model_params.h"
#include "sim/sweep/presets.h"
#include "util/format.h"

namespace tapsim::client {
namespace {

constexpr char kDescription[] =
    "tapsim: tapping experiments on model granular beds (Pugnaloni et al., PRE 78, 051305, 2008).\n"
    "A bed is tapped again and again; its steady-state packing fraction phi is measured against\n"
    "the tap intensity epsilon = sqrt(A - 1). Lengths are in particle diameters d.";

std::string ParamHelp() {
  std::string help = "model parameter NAME=VALUE, repeatable. Model C:";
  for (const auto& d : sim::ModelParamDefs(sim::ModelKind::kC)) {
    absl::StrAppend(&help, "\n      ", d.name, " = ", ShortestDouble(d.default_value),
                    d.unit.empty() ? "" : absl::StrCat(" ", d.unit), " (", ShortestDouble(d.min),
                    " to ", ShortestDouble(d.max), "): ", d.help);
  }
  return help;
}

void AddSpecOptions(CLI::App& app, SpecFlags& f) {
  const std::string g = "Sweep spec (a preset first, then any option overrides it)";
  app.add_option("--preset", f.preset,
                 "a set-up of the paper's Table I: " + absl::StrJoin(sim::PresetNames(), ", "))
      ->type_name("NAME")
      ->group(g);
  app.add_option("--model", f.model, "tapping model: A, B, C or D (default C)")
      ->type_name("A|B|C|D")
      ->group(g);
  app.add_option("--dim", f.dim, "2 (disks, default) or 3 (spheres)")->type_name("2|3")->group(g);
  app.add_option("--particles,-N", f.particles,
                 absl::StrCat("number of particles, 1 to ", sim::kMaxParticles, " (default 300)"))
      ->type_name("N")
      ->group(g);
  app.add_option("--width", f.width, "container width W in d, at least 1 (default 12.39)")
      ->type_name("W")
      ->group(g);
  app.add_option("--depth", f.depth, "3D: container depth D in d, at least 1 (default: the width)")
      ->type_name("D")
      ->group(g);
  app.add_option("--boundary", f.boundary,
                 "walls (2D default) or periodic; 3D beds are periodic in x and y")
      ->type_name("KIND")
      ->group(g);
  app.add_option("--eps", f.eps,
                 "tap intensities epsilon = sqrt(A - 1), > 0: LIST = 0.1,0.5,2 or START:STOP:STEP\n"
                 "(default 0.1,0.5,1,2,3)")
      ->type_name("LIST")
      ->group(g);
  app.add_option("--expansion", f.expansion, "tap intensities as the expansion factor A > 1: LIST")
      ->type_name("LIST")
      ->group(g);
  app.add_option("--gamma", f.gamma, "tap intensities Gamma = z0 omega^2 / g, for model D: LIST")
      ->type_name("LIST")
      ->group(g);
  app.add_option("--equilibrate", f.equilibrate,
                 "taps at each point before averaging, >= 0 (default 20)")
      ->type_name("N")
      ->group(g);
  app.add_option("--average", f.average, "taps in the averaging window, >= 1 (default 100)")
      ->type_name("N")
      ->group(g);
  app.add_option("--every", f.every,
                 "measure every K-th tap of the window, 1 to average (default 1)")
      ->type_name("K")
      ->group(g);
  app.add_option("--seed", f.seed, "random seed, an integer >= 0 (default 1)")
      ->type_name("S")
      ->group(g);
  app.add_option("--protocol", f.protocol,
                 "independent: every point from a fresh deposit, points in parallel (default);\n"
                 "annealing: one bed walks the intensity list in order")
      ->type_name("NAME")
      ->group(g);
  app.add_option("--spec", f.spec_file,
                 "a whole spec as protobuf JSON (tapsim.v1.SweepSpec), instead of a preset;\n"
                 "the other spec options override its fields")
      ->type_name("FILE.json")
      ->group(g);
  app.add_option("--param", f.params, ParamHelp())->type_name("NAME=VALUE")->group(g);
}

CLI::App* AddRun(CLI::App& app, RunOptions& o) {
  CLI::App* run = app.add_subcommand(
      "run",
      "run a sweep here, on this machine's cores, and print its results.\n"
      "Example: tapsim run --preset paper-C2 --particles 300 --eps 0.1:3:0.3 --plot phi.png");
  AddSpecOptions(*run, o.spec);
  const std::string g = "Output";
  run->add_option("--workers", o.workers,
                  "threads running intensity points at once (default: one per core)")
      ->type_name("N")
      ->group(g);
  run->add_flag("--samples", o.samples, "one row per measured tap instead of one per point")
      ->group(g);
  run->add_option("--format", o.format, "table (default), csv or json")
      ->type_name("FORMAT")
      ->group(g);
  run->add_option("--out", o.out,
                  "write the results (in --format) to FILE; the table still goes to stdout")
      ->type_name("FILE")
      ->group(g);
  run->add_option("--plot", o.plot,
                  "draw phi against epsilon with error bars into FILE.png or FILE.svg")
      ->type_name("FILE")
      ->group(g);
  run->add_flag("--quiet,-q", o.quiet, "no progress or messages on stderr")->group(g);
  return run;
}

}  // namespace

int Main(int argc, char** argv) {
  CLI::App app(kDescription, "tapsim");
  app.require_subcommand(1);
  app.set_help_all_flag("--help-all", "help for every command");
  RunOptions run_options;
  CLI::App* run = AddRun(app, run_options);
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    // CLI11's own codes are not ours: every parse error is bad input (2).
    std::string what = e.what();
    absl::FPrintF(stderr,
                  "tapsim: %s\nRun 'tapsim --help' or 'tapsim COMMAND --help' for the options.\n",
                  what.empty() ? "bad command line" : what);
    return kExitBadInput;
  }
  if (run->parsed()) return RunCommand(run_options);
  return kExitBadInput;
}

}  // namespace tapsim::client
