// A tapping sweep, as a user submits it: a model, a bed, a list of tap
// intensities and how many taps to make at each. A plain value type; the
// service layer converts it to and from protobuf.
#ifndef TAPSIM_SIM_SWEEP_SWEEP_SPEC_H_
#define TAPSIM_SIM_SWEEP_SWEEP_SPEC_H_

#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "absl/strings/string_view.h"
#include "sim/geometry/container.h"

namespace tapsim::sim {

// Limits Validate() enforces (and the CLI's messages quote).
inline constexpr int kMaxParticles = 1000000;
inline constexpr int kMaxTaps = 100000000;  // equilibrate and average, each

enum class ModelKind { kA, kB, kC, kD };
// How the intensities of a spec are given: epsilon = sqrt(A - 1), the
// expansion factor A itself, or Gamma = z0 omega^2 / g (model D only).
// Model D is always tapped by Gamma; an epsilon or A given for it is turned
// into Gamma through the paper's fit (kModelDExpansionFit), and its epsilon
// is then measured like that of a Gamma point.
enum class IntensityKind { kEpsilon, kExpansion, kGamma };

// The paper's fit of model D's expansion against Gamma (its Fig. 1):
// A = 1 + kModelDExpansionFit Gamma^2, so Gamma = epsilon / sqrt(fit). The
// default omega reproduces it within 10% in the slope (measured: 3%; see
// reproduce/model-d-calibration.sh).
inline constexpr double kModelDExpansionFit = 0.0159;
enum class Protocol { kIndependent, kAnnealing };

absl::string_view ModelName(ModelKind m);  // "A".."D"
absl::StatusOr<ModelKind> ParseModel(absl::string_view name);
absl::string_view IntensityKindName(IntensityKind k);  // "epsilon", "expansion", "gamma"
absl::string_view ProtocolName(Protocol p);            // "independent", "annealing"
absl::StatusOr<Protocol> ParseProtocol(absl::string_view name);

struct SweepSpec {
  ModelKind model = ModelKind::kC;
  Container container;
  int particles = 0;
  IntensityKind intensity_kind = IntensityKind::kEpsilon;
  std::vector<double> intensities;  // one point each, in the order given
  int equilibrate = 0;              // taps before averaging starts
  int average = 1;                  // taps in the averaging window
  int every = 1;                    // measure every k-th tap of the window
  uint64_t seed = 1;
  Protocol protocol = Protocol::kIndependent;
  std::map<std::string, double> params;  // model parameters; absent = default
  std::string preset;                    // the preset it started from, if any
};

// Everything the spec says about one intensity point.
struct PointIntensity {
  double epsilon = 0;    // NaN for model D (measured there, not set)
  double expansion = 0;  // A; NaN for model D
  double gamma = 0;      // NaN for models A-C; for model D given epsilon or A,
                         // Gamma from kModelDExpansionFit
  // What the model's Tap() takes: A for models A-C, Gamma for model D.
  double tap_argument() const;
};

// Checks every field; the error names the field and the allowed range.
absl::Status Validate(const SweepSpec& spec);

PointIntensity PointAt(const SweepSpec& spec, int point);
int PointCount(const SweepSpec& spec);
// Measured taps per point: floor(average / every).
int SamplesPerPoint(const SweepSpec& spec);
// Independent: one task per point. Annealing: one task walking every point.
int TaskCount(const SweepSpec& spec);
std::vector<int> PointsOfTask(const SweepSpec& spec, int task);
int64_t TapsPerTask(const SweepSpec& spec, int task);

// A model parameter with its default, or the value the spec sets.
double Param(const SweepSpec& spec, absl::string_view name);

}  // namespace tapsim::sim

#endif  // TAPSIM_SIM_SWEEP_SWEEP_SPEC_H_
