#include "client/cli.h"

#include <cstdio>
#include <string>
#include <vector>

#include "CLI/CLI.hpp"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "absl/strings/str_join.h"
#include "client/commands/arches.h"
#include "client/commands/cancel.h"
#include "client/commands/list.h"
#include "client/commands/packing.h"
#include "client/commands/plot.h"
#include "client/commands/reproduce.h"
#include "client/commands/results.h"
#include "client/commands/retry.h"
#include "client/commands/run.h"
#include "client/commands/status.h"
#include "client/commands/submit.h"
#include "client/commands/watch.h"
#include "client/rpc.h"
#include "sim/models/model_params.h"
#include "sim/sweep/presets.h"
#include "sim/sweep/statistics.h"
#include "util/format.h"
#include "wire/credentials.h"

namespace tapsim::client {
namespace {

constexpr char kDescription[] =
    "tapsim: tapping experiments on model granular beds (Pugnaloni et al., PRE 78, 051305, 2008).\n"
    "A bed is tapped again and again; its steady-state packing fraction phi is measured against\n"
    "the tap intensity epsilon = sqrt(A - 1). Lengths are in particle diameters d.";

std::string ParamHelp() {
  std::string help = "model parameter NAME=VALUE, repeatable; every model available here:";
  for (sim::ModelKind m : {sim::ModelKind::kA, sim::ModelKind::kB, sim::ModelKind::kC,
                           sim::ModelKind::kD}) {
    if (!sim::ModelAvailable(m)) continue;
    absl::StrAppend(&help, "\n    Model ", sim::ModelName(m), ":");
    for (const auto& d : sim::ModelParamDefs(m)) {
      absl::StrAppend(&help, "\n      ", d.name, " = ", ShortestDouble(d.default_value),
                      d.unit.empty() ? "" : absl::StrCat(" ", d.unit), " (", ShortestDouble(d.min),
                      " to ", ShortestDouble(d.max), "): ", d.help);
    }
  }
  return help;
}

// "paper-A 10, paper-B 10, others 1": the presets' own --every.
std::string PresetEveryHelp() {
  std::vector<std::string> parts;
  for (const std::string& name : sim::PresetNames()) {
    const auto spec = sim::Preset(name);
    if (spec.ok() && spec->every != 1) parts.push_back(absl::StrCat(name, " ", spec->every));
  }
  parts.push_back("the other presets 1");
  return absl::StrCat("--preset ", absl::StrJoin(parts, ", "));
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
                 "(default 0.1,0.5,1,2,3). Model D is tapped by Gamma: an epsilon (or A) is\n"
                 "turned into Gamma = epsilon / sqrt(0.0159), the paper's fit A = 0.0159 Gamma^2 + 1,\n"
                 "and its epsilon is then measured")
      ->type_name("LIST")
      ->group(g);
  app.add_option("--expansion", f.expansion, "tap intensities as the expansion factor A > 1: LIST")
      ->type_name("LIST")
      ->group(g);
  app.add_option("--gamma", f.gamma,
                 "tap intensities Gamma = z0 omega^2 / g, for model D: LIST (epsilon measured)")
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
                 "measure every K-th tap of the window, 1 to average (default 1; " +
                     PresetEveryHelp() +
                     ");\nan --average that leaves a preset's K fewer than " +
                     std::to_string(sim::kMinSamplesForError) + " measured taps is refused")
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
  app.add_option("--label", f.label,
                 "free text for people, kept with the run (not in the spec hash)")
      ->type_name("TEXT")
      ->group(g);
  app.add_option("--tag", f.tags, "a tag to find the run by (tapsim list --tag), repeatable")
      ->type_name("NAME")
      ->group(g);
}

// An example under the help text (CLI11 ends the help with it, without a newline).
void Footer(CLI::App& cmd, const std::string& text) { cmd.footer(text + "\n"); }

// --server and --timeout, on every command that talks to a server.
void AddServerOptions(CLI::App& cmd, CallOptions& call) {
  const std::string g = "Server";
  call.server = DefaultServer();
  cmd.add_option("--server", call.server,
                 "the tapsim server (default $TAPSIM_SERVER, then 127.0.0.1:7070)")
      ->type_name("HOST:PORT")
      ->group(g);
  cmd.add_option("--timeout", call.timeout_seconds,
                 "deadline of each call to the server, in seconds (default 30)")
      ->type_name("SECONDS")
      ->group(g);
  cmd.add_option("--token-file", call.token_file,
                 "a file whose first line is your access token (`tapsim-server token create` "
                 "makes one); default: the token in $TAPSIM_TOKEN")
      ->type_name("FILE")
      ->group(g);
  cmd.add_option("--tls-ca", call.tls_ca,
                 "PEM certificate(s) of the CA that signed the server's TLS certificate: "
                 "connect over TLS (default $TAPSIM_TLS_CA; none: plaintext)")
      ->type_name("FILE")
      ->group(g);
  cmd.parse_complete_callback([&call] {
    absl::StatusOr<wire::ClientCredentials> creds =
        wire::LoadClientCredentials(call.token_file, call.tls_ca);
    if (!creds.ok()) throw CLI::ValidationError(std::string(creds.status().message()));
    call.creds = *std::move(creds);
  });
}

void AddFormat(CLI::App& cmd, std::string& format, const std::string& json_is) {
  cmd.add_option("--format", format, "table (default), csv or json (" + json_is + ")")
      ->type_name("FORMAT")
      ->group("Output");
}

void AddRunArgument(CLI::App& cmd, std::string& run) {
  cmd.add_option("RUN", run, "the run: runs/N or N (as submit and list print it)")->required();
}

void AddSubmit(CLI::App& app, SubmitOptions& o) {
  CLI::App* cmd = app.add_subcommand(
      "submit",
      "queue a sweep on a tapsim server; prints a line about the run, then its id (runs/N) as\n"
      "the last line. An identical spec (same hash, same seed) returns the existing run.");
  Footer(
      *cmd,
      "Example: tapsim submit --preset paper-C2 --particles 300 --label 'C2 small' --tag survey\n"
      "         run=$(tapsim submit --preset paper-C3 | tail -n 1); tapsim watch \"$run\"");
  AddSpecOptions(*cmd, o.spec);
  cmd->add_flag("--force", o.force, "make a new run even if an identical spec already has one");
  cmd->add_option("--request-id", o.request_id,
                  "an id of your choice (a UUID): a retried submit with it never makes two runs")
      ->type_name("ID");
  AddFormat(*cmd, o.format, "the Run in protobuf's JSON mapping");
  AddServerOptions(*cmd, o.call);
}

void AddStatus(CLI::App& app, StatusOptions& o) {
  CLI::App* cmd = app.add_subcommand(
      "status",
      "show one run: state, spec, label, owner, times, progress, error, and each task (points,\n"
      "state, attempt number, taps, rate, worker, heartbeat age, and its last error if an\n"
      "attempt failed: a worker's error, or an expired lease)");
  Footer(*cmd, "Example: tapsim status 12\n         tapsim status runs/12 --format json");
  AddRunArgument(*cmd, o.run);
  AddFormat(*cmd, o.format,
            "the Run with a \"tasks\" array appended, each task's attempt and error among its "
            "fields; csv: its row as in tapsim list, then the columns task_attempts (1;3;1) and "
            "task_errors");
  AddServerOptions(*cmd, o.call);
}

void AddList(CLI::App& app, ListOptions& o) {
  CLI::App* cmd = app.add_subcommand(
      "list", "list runs, newest first: run, model, state, progress, label, created, owner");
  Footer(*cmd,
         "Example: tapsim list --model C --state RUNNING --tag survey --owner alice@lab\n"
         "         tapsim list --created-after 2026-01-01 --limit 500 --format csv > runs.csv");
  const std::string g = "Filters (all must hold)";
  cmd->add_option("--model", o.filter.model, "only this model: A, B, C or D")
      ->type_name("M")
      ->group(g);
  cmd->add_option("--state", o.filter.state,
                  "only this state: QUEUED, RUNNING, SUCCEEDED, FAILED or CANCELLED")
      ->type_name("S")
      ->group(g);
  cmd->add_option("--label", o.filter.label, "only runs with exactly this label")
      ->type_name("TEXT")
      ->group(g);
  cmd->add_option("--tag", o.filter.tag, "only runs with this tag")->type_name("T")->group(g);
  cmd->add_option("--owner", o.filter.owner, "only runs submitted by USER@HOST")
      ->type_name("USER@HOST")
      ->group(g);
  cmd->add_option("--created-after", o.filter.created_after,
                  "created after T: RFC 3339 (2026-01-31T17:00:00Z) or a date (UTC)")
      ->type_name("T")
      ->group(g);
  cmd->add_option("--created-before", o.filter.created_before, "created before T (as above)")
      ->type_name("T")
      ->group(g);
  cmd->add_option("--limit", o.limit, "show at most N runs (default 50)")->type_name("N");
  cmd->add_option("--page-token", o.page_token,
                  "continue after an earlier list (it prints the token on stderr)")
      ->type_name("TOK");
  AddFormat(*cmd, o.format, "a ListRunsResponse in protobuf's JSON mapping");
  AddServerOptions(*cmd, o.call);
}

void AddWatch(CLI::App& app, WatchOptions& o) {
  CLI::App* cmd = app.add_subcommand(
      "watch",
      "follow a run live until it ends: on a terminal, per-point bars with rate, ETA, worker and\n"
      "heartbeat age, and the phi table filling in; elsewhere a line per change and progress\n"
      "every 5 s. Exit 0 SUCCEEDED, 1 FAILED or CANCELLED; Ctrl-C (130) leaves the run going.");
  Footer(*cmd, "Example: tapsim watch 12 && tapsim results 12 --format csv > phi.csv");
  AddRunArgument(*cmd, o.run);
  cmd->add_flag("--quiet,-q", o.quiet, "show nothing; only the exit status tells the outcome");
  AddServerOptions(*cmd, o.call);
}

void AddResults(CLI::App& app, ResultsOptions& o, int& point, CLI::Option*& point_option) {
  CLI::App* cmd = app.add_subcommand(
      "results",
      "print a run's results as tapsim run does: one row per intensity point (or, with --samples,\n"
      "per measured tap); the CSV is the contract's (DESIGN.md), byte for byte");
  Footer(*cmd,
         "Example: tapsim results 12 --format csv > phi.csv\n"
         "         tapsim results 12 --samples --point 0 --format csv --out taps.csv");
  AddRunArgument(*cmd, o.run);
  const std::string g = "Output";
  cmd->add_flag("--samples", o.output.samples, "one row per measured tap instead of one per point")
      ->group(g);
  point_option = cmd->add_option("--point", point, "only this intensity point (0-based)")
                     ->type_name("P")
                     ->group(g);
  AddFormat(*cmd, o.output.format, "spec, points and samples");
  cmd->add_option("--out", o.output.out,
                  "write the results (in --format) to FILE; the table still goes to stdout")
      ->type_name("FILE")
      ->group(g);
  cmd->add_flag("--quiet,-q", o.output.quiet, "no messages on stderr")->group(g);
  AddServerOptions(*cmd, o.call);
}

void AddPlot(CLI::App& app, PlotOptions& o) {
  CLI::App* cmd = app.add_subcommand(
      "plot",
      "draw a run's results: phi (main and half-width windows) against epsilon with error bars,\n"
      "and the number of arches and mean arch size when the model has arches");
  Footer(*cmd,
         "Example: tapsim plot 12 -o phi.png\n"
         "         tapsim plot 12 -o phi.pdf --size 1200x700   # vector, for a talk or a paper\n"
         "         tapsim plot 12 -o phi.png --size 1200x700 --dpi 192   # 2400 x 1400 pixels");
  AddRunArgument(*cmd, o.run);
  cmd->add_option("-o,--out", o.out, "the figure: FILE.png, FILE.svg or FILE.pdf")
      ->type_name("FILE")
      ->required();
  cmd->add_option("--size", o.size,
                  "the whole figure's size in pixels (1/96 inch; a PDF page is 0.75 pt each),\n"
                  "100 to 8000 each (default 800 wide, 420 a panel)")
      ->type_name("WxH");
  cmd->add_option("--dpi", o.dpi, "PNG resolution: image pixels = size x dpi / 96 (default 96)")
      ->type_name("N");
  cmd->add_flag("--quiet,-q", o.quiet, "no message on stderr");
  AddServerOptions(*cmd, o.call);
}

void AddPacking(CLI::App& app, PackingOptions& o, int& point, CLI::Option*& point_option) {
  CLI::App* cmd = app.add_subcommand(
      "packing",
      "save the final packings of a run's intensity points (the bed at the end of each point's\n"
      "last tap) as extended XYZ: N, a comment line (Lattice = the container in d, pbc, point,\n"
      "model, epsilon, taps), then per particle species, x y z (z the height), radius and, for\n"
      "models with supports, the arch id (-1 none) and support ids (particle index, -1 none,\n"
      "-2 floor, -3 left wall, -4 right wall). Opens in OVITO; tapsim arches reads it.\n"
      "Exit 1 when a point has no packing yet (still running).");
  Footer(*cmd,
         "Example: tapsim packing 12 --point 3 -o bed3.xyz && tapsim arches bed3.xyz\n"
         "         tapsim packing 12 --dir beds     # beds/point-0.xyz, beds/point-1.xyz, ...");
  AddRunArgument(*cmd, o.run);
  const std::string g = "Output";
  point_option = cmd->add_option("--point", point, "this intensity point only (0-based)")
                     ->type_name("K")
                     ->group(g);
  cmd->add_option("-o,--out", o.out, "with --point: write it to FILE (default stdout)")
      ->type_name("FILE")
      ->group(g);
  cmd->add_option("--dir", o.dir,
                  "write every point's packing (only K's with --point) as DIR/point-K.xyz,\n"
                  "creating DIR; prints each file written")
      ->type_name("DIR")
      ->group(g);
  cmd->add_flag("--quiet,-q", o.quiet, "no messages on stderr")->group(g);
  AddServerOptions(*cmd, o.call);
}

void AddCancel(CLI::App& app, CancelOptions& o) {
  CLI::App* cmd = app.add_subcommand(
      "cancel",
      "cancel a queued or running run (its workers stop within 2 s) and print its new state;\n"
      "a run that has already finished cannot be cancelled (exit 1)");
  Footer(*cmd, "Example: tapsim cancel runs/12");
  AddRunArgument(*cmd, o.run);
  AddFormat(*cmd, o.format, "the Run");
  AddServerOptions(*cmd, o.call);
}

void AddRetry(CLI::App& app, RetryOptions& o) {
  CLI::App* cmd = app.add_subcommand(
      "retry",
      "requeue the failed and cancelled tasks of a FAILED or CANCELLED run and print its new\n"
      "state; each task resumes from its last checkpoint, tasks that succeeded are kept.\n"
      "A run that is queued, running or has succeeded cannot be retried (exit 1)");
  Footer(*cmd, "Example: tapsim retry runs/12 && tapsim watch runs/12");
  AddRunArgument(*cmd, o.run);
  AddFormat(*cmd, o.format, "the Run");
  AddServerOptions(*cmd, o.call);
}

void AddArches(CLI::App& app, ArchesOptions& o) {
  CLI::App* cmd = app.add_subcommand(
      "arches",
      "find the supports and arches of a packing (MODELS.md, \"Supports and arches\"): the\n"
      "supports recorded in the file during deposition (the support columns tapsim packing\n"
      "and tapsim run --packings write for models that record them), or, for a packing made\n"
      "elsewhere (an experiment, another code), the geometric rule: contacts within\n"
      "--tolerance, the lowest valid pair (2D) or triple (3D). Then arches of mutually stable\n"
      "particles. Prints which supports were used, particles, stable particles, arches, mean\n"
      "arch size, particles in arches and n(s). Runs here, without a server.\n"
      "PACKING: CSV with a header naming x,z,r (2D) or x,y,z,r (3D), r the radius (or d the\n"
      "diameter), in particle diameters; or extended XYZ (line 1 N, line 2 a comment with\n"
      "Properties=species:S:1:pos:R:3:radius:R:1, optionally followed by\n"
      "arch:I:1:support1:I:1:support2:I:1 (+ support3:I:1 in 3D; ids: a particle's 0-based\n"
      "line, -1 none, -2 floor, -3 left wall, -4 right wall), and optionally Lattice=\"...\"\n"
      "giving the width and depth). 2D walls default to x = 0 and x = max(x + r).");
  Footer(*cmd,
         "Example: printf 'x,z,r\\n2,0.5,0.5\\n4.6,0.5,0.5\\n2.8,1.1,0.5\\n3.8,1.1,0.5\\n' > p.csv\n"
         "         tapsim arches p.csv --width 10 --picture p.png   # 1 arch of 2 particles\n"
         "         tapsim arches point-0.xyz --supports both      # recorded vs geometric\n"
         "         tapsim arches frame.xyz --width 20 --depth 20 --format json");
  cmd->add_option("PACKING", o.packing, "the packing: FILE.csv or an extended XYZ file")
      ->required();
  const std::string g = "Container";
  cmd->add_option("--dim", o.container.dim,
                  "2 or 3 (default: 2 when the CSV has no y column or every XYZ y is 0);\n"
                  "--dim 2 projects a 3D packing on x-z")
      ->type_name("2|3")
      ->group(g);
  cmd->add_option("--width", o.container.width,
                  "container width W in d: 2D walls at x = 0 and W (default max(x + r));\n"
                  "the period in x when periodic (required, unless the XYZ Lattice gives it)")
      ->type_name("W")
      ->group(g);
  cmd->add_option("--depth", o.container.depth, "3D: the period D in y, in d")
      ->type_name("D")
      ->group(g);
  cmd->add_option("--boundary", o.container.boundary,
                  "2D: walls (default) or periodic; 3D packings are periodic in x and y")
      ->type_name("KIND")
      ->group(g);
  cmd->add_option("--tolerance", o.tolerance,
                  absl::StrCat("contact when the surface gap is at most T mean diameters (default ",
                               ShortestDouble(o.tolerance), "); geometric supports only"))
      ->type_name("T");
  cmd->add_option("--max-overlap", o.max_overlap,
                  absl::StrCat("refuse the packing (exit 2, naming both lines) if two particles\n"
                               "overlap by more than F of the smaller diameter (default ",
                               ShortestDouble(o.max_overlap), ")"))
      ->type_name("F");
  cmd->add_option("--supports", o.supports,
                  "recorded: the file's support columns (exit 2 when it has none); geometric:\n"
                  "the rule, from the geometry; both: each, side by side (csv/json: a row each,\n"
                  "told apart by the supports field). Default: recorded when the file has\n"
                  "support columns, else geometric")
      ->type_name("recorded|geometric|both");
  cmd->add_option(
         "--link-cut", o.link_cuts,
         "the wedge diagnostic: for each height H (in d), the arches again without the\n"
         "mutual links whose contact lies more than H above the lower particle's centre\n"
         "(rows \"<supports>-hH\", after the full count), e.g. --link-cut 0.05,0.1,0.2,0.3")
      ->delimiter(',')
      ->type_name("H[,H...]");
  cmd->add_option("--picture", o.picture,
                  "draw the packing, each arch in its colour, supports as segments:\n"
                  "FILE.png or FILE.svg (3D: projected on x-z); with --supports both, the\n"
                  "recorded supports")
      ->type_name("FILE")
      ->group("Output");
  AddFormat(*cmd, o.format,
            "an object with the counts, size_counts and supports; --supports both: two");
}

CLI::App* AddRun(CLI::App& app, RunOptions& o) {
  CLI::App* run = app.add_subcommand(
      "run",
      "run a sweep on this machine and print its results: an embedded server and worker slots\n"
      "in this process, on a local database file that keeps every run. An identical spec\n"
      "already done there is shown, not run again (--force runs it anew); one left unfinished\n"
      "(Ctrl-C) continues from its checkpoints.\n"
      "Example: tapsim run --preset paper-C2 --particles 300 --eps 0.1:3:0.3 --plot phi.png\n"
      "         tapsim run --preset paper-C2 --particles 300 --packings beds   # + beds/point-K.xyz");
  AddSpecOptions(*run, o.spec);
  const std::string e = "Where it runs";
  run->add_option("--workers", o.workers,
                  "worker slots running intensity points at once (default: one per core)")
      ->type_name("N")
      ->group(e);
  run->add_option("--db", o.db,
                  "the database file, created if missing (default ./tapsim.db); :memory: keeps "
                  "nothing; tapsim-server --db FILE serves the same file to others")
      ->type_name("FILE")
      ->group(e);
  run->add_flag("--force", o.force, "run even if an identical spec is already done in --db")
      ->group(e);
  const std::string g = "Output";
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
                  "draw phi against epsilon with error bars into FILE.png, FILE.svg or FILE.pdf")
      ->type_name("FILE")
      ->group(g);
  run->add_option("--plot-size", o.plot_size,
                  "that figure's size in pixels (1/96 inch), as tapsim plot --size")
      ->type_name("WxH")
      ->group(g);
  run->add_option("--plot-dpi", o.plot_dpi, "that figure's PNG resolution (default 96)")
      ->type_name("N")
      ->group(g);
  run->add_option("--packings", o.packings,
                  "also save each point's final packing as DIR/point-K.xyz (extended XYZ, as\n"
                  "tapsim packing writes it), once the run has finished")
      ->type_name("DIR")
      ->group(g);
  run->add_flag("--quiet,-q", o.quiet, "no progress or messages on stderr")->group(g);
  return run;
}


CLI::App* AddReproduce(CLI::App& app, ReproduceOptions& o) {
  CLI::App* cmd = app.add_subcommand(
      "reproduce",
      "reproduce the paper: submit every sweep its seven figures need (one per model: A, B, C2,\n"
      "C3, D), follow them with one progress view, and write a report beside the paper's\n"
      "values: DIR/index.html (one self-contained page), report.md, report.json and\n"
      "fig1..fig7 as .png, .svg and .pdf, drawn as the paper draws them, with a table of every\n"
      "number the paper quotes (ours, its error, agree/disagree) and the spec hash, seed, code\n"
      "version and wall time of every run. Prints that table on stdout.\n"
      "Scales (two cores; the runs go on whatever --server has):\n"
      "  quick    small beds, few taps: the whole report in 2-3 minutes (CI runs it);\n"
      "           it shows the shapes, not the paper's values\n"
      "  reduced  the beds and taps of the reproduce/*.sh scripts (B 500 disks, C2 300, D 200,\n"
      "           A and C3 400 spheres): about 1-1.5 hours, estimated from the scripts' times\n"
      "  paper    Table I's set-ups (presets paper-A/B/C2/C3/D): days on two cores; meant\n"
      "           for a lab server with many workers\n"
      "Resumable: the same command again reuses every finished run (same spec hash) and\n"
      "continues the unfinished ones from their checkpoints; Ctrl-C exits 130 and keeps them.\n"
      "Runs are tagged reproduce, report:NAME, scale:SCALE and figN (tapsim list --tag).");
  Footer(*cmd,
         "Example: tapsim reproduce --scale quick --out reproduce-quick   # then open its index.html\n"
         "         tapsim reproduce --scale reduced --server lab:7070 --token-file ~/.tapsim-token\n"
         "         tapsim reproduce --scale quick --only fig2,fig5 --out b-and-d --format csv");
  cmd->add_option("--scale", o.scale, "quick, reduced (default) or paper")->type_name("SCALE");
  cmd->add_option("--out", o.out,
                  "the report's folder, created if missing (default reproduce-SCALE)")
      ->type_name("DIR");
  cmd->add_option("--name", o.name,
                  "the report's name, [A-Za-z0-9._-] up to 48 (default: --out's last part)")
      ->type_name("NAME");
  cmd->add_option("--seed", o.seed, "the seed of every sweep (default 2008)")->type_name("S");
  cmd->add_option("--only", o.only,
                  "only these figures and the runs they need, e.g. fig2,fig5 (default all)")
      ->type_name("FIGS");
  AddFormat(*cmd, o.format, "report.json");
  cmd->add_flag("--quiet,-q", o.quiet, "no progress or messages on stderr");
  const std::string e = "Where it runs (default: an embedded server, as tapsim run)";
  cmd->add_option("--db", o.db, "the embedded server's database file (default ./tapsim.db)")
      ->type_name("FILE")
      ->group(e);
  cmd->add_option("--workers", o.workers,
                  "the embedded server's worker slots (default: one per core)")
      ->type_name("N")
      ->group(e);
  AddServerOptions(*cmd, o.call);
  cmd->get_option("--server")->description(
      "send the sweeps to this tapsim server instead of running them here");
  return cmd;
}

}  // namespace

int Main(int argc, char** argv) {
  CLI::App app(kDescription, "tapsim");
  app.require_subcommand(1);
  app.set_help_all_flag("--help-all", "help for every command");
  RunOptions run_options;
  CLI::App* run = AddRun(app, run_options);
  SubmitOptions submit;
  AddSubmit(app, submit);
  StatusOptions status;
  AddStatus(app, status);
  ListOptions list;
  AddList(app, list);
  WatchOptions watch;
  AddWatch(app, watch);
  ResultsOptions results;
  int point = 0;
  CLI::Option* point_option = nullptr;
  AddResults(app, results, point, point_option);
  PlotOptions plot;
  AddPlot(app, plot);
  PackingOptions packing;
  int packing_point = 0;
  CLI::Option* packing_point_option = nullptr;
  AddPacking(app, packing, packing_point, packing_point_option);
  CancelOptions cancel;
  AddCancel(app, cancel);
  RetryOptions retry;
  AddRetry(app, retry);
  ArchesOptions arches;
  AddArches(app, arches);
  ReproduceOptions reproduce;
  CLI::App* reproduce_cmd = AddReproduce(app, reproduce);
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
  const std::string name = app.get_subcommands().front()->get_name();
  if (name == "submit") return SubmitCommand(submit);
  if (name == "status") return StatusCommand(status);
  if (name == "list") return ListCommand(list);
  if (name == "watch") return WatchCommand(watch);
  if (name == "results") {
    if (point_option->count() > 0) results.point = point;
    return ResultsCommand(results);
  }
  if (name == "plot") return PlotCommand(plot);
  if (name == "packing") {
    if (packing_point_option->count() > 0) packing.point = packing_point;
    return PackingCommand(packing);
  }
  if (name == "cancel") return CancelCommand(cancel);
  if (name == "retry") return RetryCommand(retry);
  if (name == "arches") return ArchesCommand(arches);
  if (name == "reproduce") {
    reproduce.remote = reproduce_cmd->get_option("--server")->count() > 0;
    return ReproduceCommand(reproduce);
  }
  return kExitBadInput;
}

}  // namespace tapsim::client
