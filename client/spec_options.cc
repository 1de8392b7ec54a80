#include "client/spec_options.h"

#include <cmath>
#include <fstream>
#include <limits>
#include <map>
#include <sstream>
#include <string>

#include "absl/strings/match.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_join.h"
#include "absl/strings/str_split.h"
#include "absl/strings/strip.h"
#include "wire/spec_convert.h"
#include "wire/json.h"
#include "sim/models/model_params.h"
#include "sim/sweep/presets.h"
#include "util/format.h"
#include "sim/sweep/statistics.h"
#include "util/status_macros.h"

namespace tapsim::client {
namespace {

constexpr int kMaxListLength = 10000;

absl::Status Bad(absl::string_view option, absl::string_view what) {
  return absl::InvalidArgumentError(absl::StrCat("--", option, ": ", what));
}

// What an option accepts, for the message when its value does not parse
// (Validate() says it for values that parse but are out of range).
std::string Allowed(absl::string_view option) {
  static const auto* const kAllowed = new std::map<std::string, std::string, std::less<>>{
      {"dim", "2 or 3"},
      {"particles", absl::StrCat("an integer from 1 to ", sim::kMaxParticles)},
      {"width", "a number >= 1"},
      {"depth", "a number >= 1"},
      {"equilibrate", absl::StrCat("an integer from 0 to ", sim::kMaxTaps)},
      {"average", absl::StrCat("an integer from 1 to ", sim::kMaxTaps)},
      {"every", "an integer from 1 to --average"},
      {"eps", "numbers > 0"},
      {"expansion", "numbers > 1"},
      {"gamma", "numbers > 0"},
  };
  auto it = kAllowed->find(option);
  if (it != kAllowed->end()) return absl::StrCat(" (allowed: ", it->second, ")");
  if (absl::StartsWith(option, "param ")) {
    for (const auto& d : sim::ModelParamDefs(sim::ModelKind::kC)) {
      if (option.substr(6) == d.name) {
        return absl::StrCat(" (allowed: ", ShortestDouble(d.min), " to ", ShortestDouble(d.max),
                            ")");
      }
    }
  }
  return "";
}

absl::StatusOr<double> Number(absl::string_view option, absl::string_view text) {
  auto v = ParseDouble(text);
  if (!v.ok()) return Bad(option, absl::StrCat(v.status().message(), Allowed(option)));
  return *v;
}

absl::StatusOr<int> Integer(absl::string_view option, absl::string_view text) {
  auto v = ParseInt(text);
  if (!v.ok()) return Bad(option, absl::StrCat(v.status().message(), Allowed(option)));
  if (*v < std::numeric_limits<int>::min() || *v > std::numeric_limits<int>::max()) {
    return Bad(option, absl::StrCat("'", text, "' is out of range", Allowed(option)));
  }
  return static_cast<int>(*v);
}

// Validate() and the parsers name fields as the options are named
// ("particles: ...", "param window: ..."); give them their dashes.
absl::Status AsOptionError(const absl::Status& st) {
  if (st.code() != absl::StatusCode::kInvalidArgument) return st;
  const absl::string_view msg = st.message();
  const size_t colon = msg.find(':');
  if (colon == absl::string_view::npos || absl::StartsWith(msg, "--")) return st;
  const absl::string_view field = msg.substr(0, colon);
  const bool is_option = absl::StartsWith(field, "param ") ||
                         (field != "intensities" && field.find(' ') == absl::string_view::npos);
  return is_option ? absl::InvalidArgumentError(absl::StrCat("--", msg)) : st;
}

absl::Status ApplyIntensities(const SpecFlags& f, sim::SweepSpec& spec) {
  int given = 0;
  for (const auto& [text, kind, name] :
       {std::tuple{&f.eps, sim::IntensityKind::kEpsilon, "eps"},
        std::tuple{&f.expansion, sim::IntensityKind::kExpansion, "expansion"},
        std::tuple{&f.gamma, sim::IntensityKind::kGamma, "gamma"}}) {
    if (text->empty()) continue;
    ++given;
    TAPSIM_ASSIGN_OR_RETURN(spec.intensities, ParseList(*text, name));
    spec.intensity_kind = kind;
  }
  if (given > 1) return Bad("eps", "give only one of --eps, --expansion, --gamma");
  return absl::OkStatus();
}

absl::Status ApplyParams(const SpecFlags& f, sim::SweepSpec& spec) {
  for (const std::string& p : f.params) {
    std::pair<std::string, std::string> kv = absl::StrSplit(p, absl::MaxSplits('=', 1));
    if (kv.first.empty() || p.find('=') == std::string::npos) {
      return Bad("param", absl::StrCat("'", p, "' is not NAME=VALUE"));
    }
    TAPSIM_ASSIGN_OR_RETURN(double v, Number(absl::StrCat("param ", kv.first), kv.second));
    spec.params[kv.first] = v;
  }
  return absl::OkStatus();
}

// An --average given without --every keeps the every of the preset or spec
// file; one that leaves it fewer than kMinSamplesForError measured taps is
// refused (it used to become every 1 silently, or give one tap "+- 0").
absl::Status CheckInheritedEvery(const sim::SweepSpec& spec) {
  if (spec.every <= 1) return absl::OkStatus();
  const int measured = spec.average >= 1 ? spec.average / spec.every : 0;
  if (measured >= sim::kMinSamplesForError) return absl::OkStatus();
  const std::string from =
      spec.preset.empty() ? std::string("the spec file") : absl::StrCat("preset ", spec.preset);
  return Bad("average",
             absl::StrCat(spec.average, " taps, one measured in every ", spec.every, " (the --every of ",
                          from, "), give ", measured, " measured tap", measured == 1 ? "" : "s",
                          "; an error bar needs ", sim::kMinSamplesForError, ": give --average ",
                          sim::kMinSamplesForError * spec.every, " or more, or --every K"));
}

absl::Status ApplyScalars(const SpecFlags& f, sim::SweepSpec& spec) {
  if (!f.model.empty()) {
    TAPSIM_ASSIGN_OR_RETURN(spec.model, sim::ParseModel(f.model));
  }
  if (!f.dim.empty()) {
    TAPSIM_ASSIGN_OR_RETURN(spec.container.dim, Integer("dim", f.dim));
    if (spec.container.dim == 3 && f.boundary.empty())
      spec.container.boundary = sim::Boundary::kPeriodic;
  }
  if (!f.particles.empty()) {
    TAPSIM_ASSIGN_OR_RETURN(spec.particles, Integer("particles", f.particles));
  }
  if (!f.width.empty()) {
    TAPSIM_ASSIGN_OR_RETURN(spec.container.width, Number("width", f.width));
  }
  if (!f.depth.empty()) {
    TAPSIM_ASSIGN_OR_RETURN(spec.container.depth, Number("depth", f.depth));
  }
  if (!f.boundary.empty()) {
    TAPSIM_ASSIGN_OR_RETURN(spec.container.boundary, sim::ParseBoundary(f.boundary));
  }
  if (!f.equilibrate.empty()) {
    TAPSIM_ASSIGN_OR_RETURN(spec.equilibrate, Integer("equilibrate", f.equilibrate));
  }
  if (!f.average.empty()) {
    TAPSIM_ASSIGN_OR_RETURN(spec.average, Integer("average", f.average));
    if (f.every.empty()) TAPSIM_RETURN_IF_ERROR(CheckInheritedEvery(spec));
  }
  if (!f.every.empty()) {
    TAPSIM_ASSIGN_OR_RETURN(spec.every, Integer("every", f.every));
  }
  if (!f.seed.empty()) {
    auto seed = ParseInt(f.seed);
    if (!seed.ok() || *seed < 0)
      return Bad("seed", absl::StrCat("'", f.seed, "' is not an integer >= 0"));
    spec.seed = static_cast<uint64_t>(*seed);
  }
  if (!f.protocol.empty()) {
    TAPSIM_ASSIGN_OR_RETURN(spec.protocol, sim::ParseProtocol(f.protocol));
  }
  // A 3D bed made from a 2D default gets a square cross-section.
  if (spec.container.dim == 3 && f.depth.empty() && spec.container.depth < 1) {
    spec.container.depth = spec.container.width;
  }
  return absl::OkStatus();
}

// The spec a run starts from when no preset is named: a small model-C disk bed.
sim::SweepSpec DefaultSpec() {
  sim::SweepSpec s;
  s.model = sim::ModelKind::kC;
  s.container = sim::Container{2, 12.39, 0, sim::Boundary::kWalls};
  s.particles = 300;
  s.equilibrate = 20;
  s.average = 100;
  s.every = 1;
  s.intensities = {0.1, 0.5, 1, 2, 3};
  return s;
}

absl::StatusOr<tapsim::v1::SweepSpec> ReadSpecFileProto(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return Bad("spec", absl::StrCat("cannot read ", path));
  std::stringstream text;
  text << in.rdbuf();
  auto proto = wire::SpecFromJson(text.str());
  if (!proto.ok()) return Bad("spec", absl::StrCat(path, ": ", proto.status().message()));
  return *proto;
}

absl::StatusOr<sim::SweepSpec> ReadSpecFile(const std::string& path) {
  TAPSIM_ASSIGN_OR_RETURN(tapsim::v1::SweepSpec proto, ReadSpecFileProto(path));
  auto spec = wire::FromProto(proto);
  if (!spec.ok()) return Bad("spec", absl::StrCat(path, ": ", spec.status().message()));
  return *spec;
}

}  // namespace

absl::StatusOr<std::vector<double>> ParseList(absl::string_view text, absl::string_view option) {
  std::vector<double> out;
  if (text.find(':') != absl::string_view::npos) {
    std::vector<absl::string_view> parts = absl::StrSplit(text, ':');
    if (parts.size() != 3) return Bad(option, absl::StrCat("'", text, "' is not START:STOP:STEP"));
    TAPSIM_ASSIGN_OR_RETURN(double start, Number(option, parts[0]));
    TAPSIM_ASSIGN_OR_RETURN(double stop, Number(option, parts[1]));
    TAPSIM_ASSIGN_OR_RETURN(double step, Number(option, parts[2]));
    if (!(step > 0)) return Bad(option, absl::StrCat("STEP must be > 0, got ", parts[2]));
    if (stop < start) return Bad(option, "STOP must not be below START");
    const double count = std::floor((stop - start) / step + 1e-9) + 1;
    if (count > kMaxListLength)
      return Bad(option, absl::StrCat("more than ", kMaxListLength, " values"));
    for (int i = 0; i < static_cast<int>(count); ++i) out.push_back(start + i * step);
    return out;
  }
  for (absl::string_view item : absl::StrSplit(text, ',')) {
    TAPSIM_ASSIGN_OR_RETURN(double v, Number(option, absl::StripAsciiWhitespace(item)));
    out.push_back(v);
  }
  if (out.size() > kMaxListLength)
    return Bad(option, absl::StrCat("more than ", kMaxListLength, " values"));
  return out;
}

absl::StatusOr<sim::SweepSpec> BuildSpec(const SpecFlags& f) {
  sim::SweepSpec spec = DefaultSpec();
  if (!f.preset.empty() && !f.spec_file.empty()) {
    return Bad("spec", "give either --spec or --preset, not both");
  }
  if (!f.preset.empty()) {
    auto preset = sim::Preset(f.preset);
    if (!preset.ok()) return AsOptionError(preset.status());
    spec = *preset;
  }
  if (!f.spec_file.empty()) {
    TAPSIM_ASSIGN_OR_RETURN(spec, ReadSpecFile(f.spec_file));
  }
  absl::Status st = ApplyScalars(f, spec);
  if (st.ok()) st = ApplyIntensities(f, spec);
  if (st.ok()) st = ApplyParams(f, spec);
  if (!st.ok()) return AsOptionError(st);
  TAPSIM_RETURN_IF_ERROR(AsOptionError(sim::Validate(spec)));
  return spec;
}

absl::StatusOr<tapsim::v1::SweepSpec> BuildSpecProto(const SpecFlags& f) {
  TAPSIM_ASSIGN_OR_RETURN(sim::SweepSpec spec, BuildSpec(f));
  tapsim::v1::SweepSpec proto = wire::ToProto(spec);
  if (!f.spec_file.empty() && (f.label.empty() || f.tags.empty())) {
    TAPSIM_ASSIGN_OR_RETURN(tapsim::v1::SweepSpec file, ReadSpecFileProto(f.spec_file));
    proto.set_label(file.label());
    *proto.mutable_tags() = file.tags();
  }
  if (!f.label.empty()) proto.set_label(f.label);
  if (!f.tags.empty()) {
    proto.clear_tags();
    for (const std::string& tag : f.tags) proto.add_tags(tag);
  }
  // The limits on label and tags, with the options' names.
  if (auto submitted = wire::SubmittedFromProto(proto); !submitted.ok()) {
    absl::string_view msg = submitted.status().message();
    if (absl::ConsumePrefix(&msg, "tags: ")) return Bad("tag", msg);
    if (absl::ConsumePrefix(&msg, "label: ")) return Bad("label", msg);
    return submitted.status();
  }
  return proto;
}

}  // namespace tapsim::client
