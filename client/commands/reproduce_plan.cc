#include "client/commands/reproduce_plan.h"

#include <algorithm>
#include <string>
#include <vector>

#include "absl/strings/ascii.h"
#include "absl/strings/numbers.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_join.h"
#include "absl/strings/str_split.h"
#include "absl/strings/strip.h"

namespace tapsim::client {
namespace {

// A model of the paper, the figures it feeds, and its bed and taps at the
// quick and reduced scales (paper: the preset alone).
struct ModelRow {
  const char* model;
  const char* preset;
  std::vector<std::string> figures;
  SpecFlags quick, reduced;
};

SpecFlags Flags(std::string particles, std::string width, std::string depth,
                std::string intensities, bool gamma, std::string equilibrate, std::string average,
                std::string every) {
  SpecFlags f;
  f.particles = std::move(particles);
  f.width = std::move(width);
  f.depth = std::move(depth);
  (gamma ? f.gamma : f.eps) = std::move(intensities);
  f.equilibrate = std::move(equilibrate);
  f.average = std::move(average);
  f.every = std::move(every);
  return f;
}

// Reduced: the reproduce/*.sh scripts' beds and taps (model-a-spheres.sh,
// model-b-disks.sh, model-c-disks.sh, model-a-variants.sh's C3,
// model-d-disks.sh). Quick: chosen so the whole report takes under three
// minutes of two cores (README, "Reproducing the paper").
const std::vector<ModelRow>& Rows() {
  static const auto* const kRows = new std::vector<ModelRow>{
      {"A",
       "paper-A",
       {"fig3", "fig6", "fig7"},
       Flags("150", "4", "4", "0.5,1,2,3,4", false, "10", "20", "2"),
       Flags("400", "5", "5", "0.5,1,1.5,2,2.5,3,4", false, "60", "120", "4")},
      {"B",
       "paper-B",
       {"fig2", "fig4", "fig5"},
       Flags("300", "", "", "0.3,0.6,1,2,3", false, "40", "100", "1"),
       Flags("500", "", "", "0.1,0.25,0.5,0.75,1,1.5,2,2.5,3", false, "100", "300", "2")},
      {"C2",
       "paper-C2",
       {"fig2"},
       Flags("150", "", "", "0.1,0.3,0.5,1,2,3", false, "20", "40", ""),
       Flags("300", "", "", "0.1,0.2,0.3,0.5,0.75,1,1.25,1.5,2,2.5,3", false, "20", "100", "")},
      {"C3",
       "paper-C3",
       {"fig3"},
       Flags("50", "3", "3", "0.5,1,2,3,4", false, "5", "10", ""),
       Flags("400", "5", "5", "0.5,1,1.5,2,2.5,3,3.5,4", false, "20", "40", "2")},
      {"D",
       "paper-D",
       {"fig1", "fig2", "fig4", "fig5"},
       Flags("100", "", "", "2,4,8,12", true, "3", "12", "1"),
       Flags("200", "", "", "2,4,6,8,10,15,20", true, "10", "30", "1")},
  };
  return *kRows;
}

bool ReportNameChar(char c) {
  return absl::ascii_isalnum(static_cast<unsigned char>(c)) || c == '.' || c == '_' || c == '-';
}

}  // namespace

absl::Status CheckReportName(absl::string_view name) {
  if (name.empty() || name.size() > 48 || !std::all_of(name.begin(), name.end(), ReportNameChar)) {
    return absl::InvalidArgumentError(absl::StrCat(
        "--name: '", name,
        "' is not a report name: 1 to 48 of A-Z a-z 0-9 . _ - (it names the report and tags "
        "its runs report:NAME; give --name when --out's last part is not one)"));
  }
  return absl::OkStatus();
}

std::string ReportNameFromOut(absl::string_view out) {
  while (absl::ConsumeSuffix(&out, "/")) {
  }
  const size_t slash = out.rfind('/');
  return std::string(slash == absl::string_view::npos ? out : out.substr(slash + 1));
}

absl::StatusOr<std::vector<std::string>> ParseOnlyFigures(absl::string_view only) {
  std::vector<std::string> figures;
  for (absl::string_view part : absl::StrSplit(only, ',', absl::SkipWhitespace())) {
    part = absl::StripAsciiWhitespace(part);
    absl::string_view digits = part;
    absl::ConsumePrefix(&digits, "fig");
    int n = 0;
    if (!absl::SimpleAtoi(digits, &n) || n < 1 || n > 7) {
      return absl::InvalidArgumentError(
          absl::StrCat("--only: '", part, "' is not a figure: fig1 to fig7 (or 1 to 7)"));
    }
    const std::string id = absl::StrCat("fig", n);
    if (std::find(figures.begin(), figures.end(), id) == figures.end()) figures.push_back(id);
  }
  return figures;
}

std::string ReproduceLabel(absl::string_view scale, absl::string_view model,
                           const std::vector<std::string>& figures) {
  std::vector<std::string> numbers;
  for (const std::string& f : figures) numbers.push_back(f.substr(3));
  return absl::StrCat("tapsim reproduce (", scale, "): model ", model,
                      numbers.size() == 1 ? ", Fig. " : ", Figs. ", absl::StrJoin(numbers, ", "));
}

absl::StatusOr<std::vector<PlannedRun>> PlanReproduce(absl::string_view scale,
                                                      absl::string_view name,
                                                      absl::string_view seed,
                                                      absl::string_view only) {
  if (scale != "quick" && scale != "reduced" && scale != "paper") {
    return absl::InvalidArgumentError(
        absl::StrCat("--scale: '", scale, "' is not a scale: ", kReproduceScales));
  }
  if (absl::Status st = CheckReportName(name); !st.ok()) return st;
  uint64_t seed_value = 0;
  if (!seed.empty() && !absl::SimpleAtoi(seed, &seed_value)) {
    return absl::InvalidArgumentError(absl::StrCat("--seed: '", seed, "' is not an integer >= 0"));
  }
  absl::StatusOr<std::vector<std::string>> wanted = ParseOnlyFigures(only);
  if (!wanted.ok()) return wanted.status();
  std::vector<PlannedRun> plan;
  for (const ModelRow& row : Rows()) {
    const bool used =
        wanted->empty() || std::any_of(row.figures.begin(), row.figures.end(), [&](auto& f) {
          return std::find(wanted->begin(), wanted->end(), f) != wanted->end();
        });
    if (!used) continue;
    PlannedRun run;
    run.model = row.model;
    run.preset = row.preset;
    run.figures = row.figures;
    if (scale == "quick") run.flags = row.quick;
    if (scale == "reduced") run.flags = row.reduced;
    run.flags.preset = row.preset;
    run.flags.seed = seed.empty() ? kReproduceDefaultSeed : std::string(seed);
    run.flags.label = ReproduceLabel(scale, row.model, row.figures);
    run.flags.tags = {"reproduce", absl::StrCat("report:", name), absl::StrCat("scale:", scale)};
    for (const std::string& f : row.figures) run.flags.tags.push_back(f);
    plan.push_back(std::move(run));
  }
  return plan;
}

}  // namespace tapsim::client
