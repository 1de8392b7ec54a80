// What `tapsim reproduce` submits: one sweep per model of the paper (A, B,
// C2, C3, D), each feeding the figures that show it, at one of three scales:
//   paper    the presets of Table I as they are (paper-A/B/C2/C3/D)
//   reduced  the beds and taps of the reproduce/*.sh scripts
//   quick    small beds and few taps: the whole report in a few minutes
// Every run carries the tags `reproduce`, `report:NAME`, `scale:SCALE` and a
// `figN` per figure it feeds, and a label such as
// "tapsim reproduce (reduced): model B, Figs. 2, 4, 5". Tags and label are
// not in the spec hash, so a spec already run is found again (resumption).
#ifndef TAPSIM_CLIENT_COMMANDS_REPRODUCE_PLAN_H_
#define TAPSIM_CLIENT_COMMANDS_REPRODUCE_PLAN_H_

#include <string>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "absl/strings/string_view.h"
#include "client/spec_options.h"

namespace tapsim::client {

inline constexpr char kReproduceScales[] = "quick, reduced or paper";
// The seed of every sweep unless --seed says otherwise (the scripts' too).
inline constexpr char kReproduceDefaultSeed[] = "2008";

struct PlannedRun {
  std::string model;                 // "A", "B", "C2", "C3", "D": the paper's names
  std::string preset;                // "paper-B"
  std::vector<std::string> figures;  // "fig2", "fig4", "fig5"
  SpecFlags flags;                   // the spec, label and tags as `tapsim submit` takes them
};

// The runs for `scale`, named `name`, with `seed` (digits; empty: the
// default). `only`: "fig2,fig5" keeps the runs that feed one of those
// figures (empty: all seven). INVALID_ARGUMENT naming the option for an
// unknown scale, figure or a bad name.
absl::StatusOr<std::vector<PlannedRun>> PlanReproduce(absl::string_view scale,
                                                      absl::string_view name,
                                                      absl::string_view seed,
                                                      absl::string_view only);

// The figures --only names ("fig2,fig5" -> {"fig2", "fig5"}; "2,5" too);
// empty for all. INVALID_ARGUMENT for one outside fig1..fig7.
absl::StatusOr<std::vector<std::string>> ParseOnlyFigures(absl::string_view only);

// OK when `name` matches [A-Za-z0-9._-]{1,48} (it becomes a tag, report:NAME).
absl::Status CheckReportName(absl::string_view name);

// The report's name from --out: its last path component ("out/rep-1/" ->
// "rep-1").
std::string ReportNameFromOut(absl::string_view out);

// "tapsim reproduce (reduced): model B, Figs. 2, 4, 5".
std::string ReproduceLabel(absl::string_view scale, absl::string_view model,
                           const std::vector<std::string>& figures);

}  // namespace tapsim::client

#endif  // TAPSIM_CLIENT_COMMANDS_REPRODUCE_PLAN_H_
