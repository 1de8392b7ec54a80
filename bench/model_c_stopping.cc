// Model C's stopping rule (issue 19): one intensity point of a paper-size
// model C bed with a chosen (window, threshold), tapped as a sweep taps it,
// printing each tap's phi, the sweeps its deposition took and the CPU time
// it cost. bench/model-c-stopping runs the grid and makes the table.
//
//   tapsim_model_c_stopping --preset paper-C2 --eps 0.5 --window 1000
//       --threshold 0.01 --equilibrate 10 --average 40 [--seed 8]
//
// Output: a header line, then one CSV line a tap:
//   tap,measured,phi,phi_half,sweeps,capped,cpu_s
// measured is 1 for the taps after the equilibration. CPU time (std::clock)
// swings less than wall time on a shared machine.
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <string>

#include "absl/strings/numbers.h"
#include "sim/models/tapping_model.h"
#include "sim/sweep/presets.h"
#include "sim/sweep/sweep_spec.h"

namespace tapsim::sim {
namespace {

int Usage(const char* why) {
  std::fprintf(stderr,
               "tapsim_model_c_stopping: %s\n"
               "usage: tapsim_model_c_stopping --preset paper-C2|paper-C3 --eps E "
               "--window W --threshold T [--equilibrate N] [--average N] [--seed S]\n",
               why);
  return 2;
}

int Main(int argc, char** argv) {
  std::string preset = "paper-C2";
  double eps = 0.5, threshold = 0.01;
  int window = 100, equilibrate = 10, average = 40;
  uint64_t seed = 8;
  for (int i = 1; i + 1 < argc; i += 2) {
    const std::string flag = argv[i];
    const char* v = argv[i + 1];
    bool ok = true;
    if (flag == "--preset") {
      preset = v;
    } else if (flag == "--eps") {
      ok = absl::SimpleAtod(v, &eps);
    } else if (flag == "--window") {
      ok = absl::SimpleAtoi(v, &window);
    } else if (flag == "--threshold") {
      ok = absl::SimpleAtod(v, &threshold);
    } else if (flag == "--equilibrate") {
      ok = absl::SimpleAtoi(v, &equilibrate);
    } else if (flag == "--average") {
      ok = absl::SimpleAtoi(v, &average);
    } else if (flag == "--seed") {
      ok = absl::SimpleAtoi(v, &seed);
    } else {
      return Usage(("unknown option " + flag).c_str());
    }
    if (!ok) return Usage(("bad value for " + flag).c_str());
  }
  if (argc % 2 != 1) return Usage("options come in pairs");
  absl::StatusOr<SweepSpec> base = Preset(preset);
  if (!base.ok() || base->model != ModelKind::kC) return Usage("not a model C preset");
  SweepSpec spec = *base;
  spec.intensity_kind = IntensityKind::kEpsilon;
  spec.intensities = {eps};
  spec.equilibrate = equilibrate;
  spec.average = average;
  spec.every = 1;
  spec.seed = seed;
  spec.params["window"] = window;
  spec.params["threshold"] = threshold;
  if (absl::Status s = Validate(spec); !s.ok()) return Usage(std::string(s.message()).c_str());

  absl::StatusOr<std::unique_ptr<TappingModel>> model = MakeModel(spec, 0);
  if (!model.ok()) return Usage(std::string(model.status().message()).c_str());
  if (absl::Status s = (*model)->Prepare(); !s.ok()) return Usage(std::string(s.message()).c_str());
  const double argument = PointAt(spec, 0).tap_argument();
  std::printf("tap,measured,phi,phi_half,sweeps,capped,cpu_s\n");
  for (int tap = 1; tap <= equilibrate + average; ++tap) {
    const std::clock_t start = std::clock();
    if (absl::Status s = (*model)->Tap(argument, static_cast<uint32_t>(tap)); !s.ok()) {
      std::fprintf(stderr, "tap %d: %s\n", tap, std::string(s.message()).c_str());
      return 1;
    }
    const double cpu = static_cast<double>(std::clock() - start) / CLOCKS_PER_SEC;
    const Observation o = (*model)->Observe();
    std::printf("%d,%d,%.6f,%.6f,%lld,%d,%.3f\n", tap, tap > equilibrate ? 1 : 0, o.phi, o.phi_half,
                static_cast<long long>(o.deposition_sweeps), o.capped ? 1 : 0, cpu);
    std::fflush(stdout);
  }
  return 0;
}

}  // namespace
}  // namespace tapsim::sim

int main(int argc, char** argv) { return tapsim::sim::Main(argc, argv); }
