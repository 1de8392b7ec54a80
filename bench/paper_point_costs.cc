// What one paper-size intensity point costs (issue 19): for each preset of
// Table I (paper-A: 1000 spheres, paper-B: 2000 disks, paper-C2: 1210 disks,
// paper-C3: 864 spheres, paper-D: 512 disks), at two intensities, the CPU
// seconds per tap on one core and the cost of one point, that times the
// preset's taps a point (equilibrate + average). bench/paper-point-costs
// builds and runs it.
//
//   tapsim_paper_point_costs [--warmup=N] [--taps=N] [--only=PRESET]
//
// Each (preset, intensity): a fresh model, Prepare (not timed), --warmup
// taps at that intensity (not timed: the bed forgets its first deposit),
// then --taps timed taps (std::clock, this process only: the figure does
// not depend on what else the machine runs, as long as it gets a core).
// Prints a Markdown table.
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <string>
#include <vector>

#include "absl/strings/numbers.h"
#include "absl/strings/str_format.h"
#include "absl/strings/string_view.h"
#include "sim/models/tapping_model.h"
#include "sim/sweep/presets.h"
#include "sim/sweep/sweep_spec.h"

namespace tapsim::sim {
namespace {

struct Row {
  const char* preset;
  const char* what;
  std::vector<double> intensities;  // in the preset's kind (epsilon or Gamma)
};

const std::vector<Row>& Rows() {
  static const auto* const kRows = new std::vector<Row>{
      {"paper-A", "A, 1000 spheres", {0.5, 2}},   {"paper-B", "B, 2000 disks", {0.5, 2}},
      {"paper-C2", "C2, 1210 disks", {0.5, 2}},   {"paper-C3", "C3, 864 spheres", {0.5, 2}},
      {"paper-D", "D, 512 disks", {5, 10}},
  };
  return *kRows;
}

struct Options {
  int warmup = 2;
  int taps = 3;
  std::string only;
};

[[noreturn]] void Usage(const std::string& why) {
  std::fprintf(stderr,
               "tapsim_paper_point_costs: %s\nusage: tapsim_paper_point_costs [--warmup=N] "
               "[--taps=N] [--only=PRESET]\n",
               why.c_str());
  std::exit(2);
}

Options Parse(int argc, char** argv) {
  Options o;
  for (int a = 1; a < argc; ++a) {
    const absl::string_view arg = argv[a];
    const size_t eq = arg.find('=');
    if (eq == absl::string_view::npos) Usage(absl::StrFormat("bad argument %s", arg));
    const absl::string_view key = arg.substr(0, eq), value = arg.substr(eq + 1);
    int n = 0;
    if (key == "--only") {
      o.only = std::string(value);
    } else if ((key == "--warmup" || key == "--taps") && absl::SimpleAtoi(value, &n) && n >= 0 &&
               n <= 10000) {
      (key == "--warmup" ? o.warmup : o.taps) = n;
    } else {
      Usage(absl::StrFormat("bad argument %s", arg));
    }
  }
  if (o.taps < 1) Usage("--taps must be at least 1");
  return o;
}

double CpuSeconds() { return static_cast<double>(std::clock()) / CLOCKS_PER_SEC; }

std::string Duration(double s) {
  if (s < 120) return absl::StrFormat("%.0f s", s);
  if (s < 7200) return absl::StrFormat("%.1f min", s / 60);
  return absl::StrFormat("%.1f h", s / 3600);
}

int Main(int argc, char** argv) {
  const Options o = Parse(argc, argv);
  std::printf("| model | intensity | s / tap | taps a point | one point | <= 15 min |\n");
  std::printf("|---|---|---|---|---|---|\n");
  for (const Row& row : Rows()) {
    if (!o.only.empty() && o.only != row.preset) continue;
    for (double intensity : row.intensities) {
      absl::StatusOr<SweepSpec> spec = Preset(row.preset);
      if (!spec.ok()) Usage(std::string(spec.status().message()));
      spec->intensities = {intensity};
      const double argument = PointAt(*spec, 0).tap_argument();
      absl::StatusOr<std::unique_ptr<TappingModel>> model = MakeModel(*spec, 0);
      if (!model.ok() || !(*model)->Prepare().ok()) {
        std::fprintf(stderr, "%s: could not prepare\n", row.preset);
        return 1;
      }
      uint32_t tap = 0;
      for (int k = 0; k < o.warmup; ++k) {
        if (!(*model)->Tap(argument, ++tap).ok()) return 1;
      }
      const double t0 = CpuSeconds();
      for (int k = 0; k < o.taps; ++k) {
        if (!(*model)->Tap(argument, ++tap).ok()) return 1;
      }
      const double per_tap = (CpuSeconds() - t0) / o.taps;
      const int taps_a_point = spec->equilibrate + spec->average;
      const double point = per_tap * taps_a_point;
      std::printf("| %s | %s %g | %.3g | %d | %s | %s |\n", row.what,
                  std::string(IntensityKindName(spec->intensity_kind)).c_str(), intensity, per_tap,
                  taps_a_point, Duration(point).c_str(), point <= 900 ? "yes" : "no");
      std::fflush(stdout);
    }
  }
  std::printf("\n(%d warm-up taps, then %d timed taps each; CPU time of one core)\n", o.warmup,
              o.taps);
  return 0;
}

}  // namespace
}  // namespace tapsim::sim

int main(int argc, char** argv) { return tapsim::sim::Main(argc, argv); }
