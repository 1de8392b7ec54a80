#include "sim/sweep/spec_hash.h"

#include <map>
#include <string>

#include "absl/strings/escaping.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_join.h"
#include "sim/models/model_params.h"
#include "util/format.h"
#include "util/sha256.h"

namespace tapsim::sim {

std::string CanonicalSpec(const SweepSpec& spec) {
  // Every parameter the model knows, at its default unless the spec sets it;
  // names the model does not know (an invalid spec) are kept too.
  std::map<std::string, double> params;
  for (const ParamDef& def : ModelParamDefs(spec.model)) {
    params[std::string(def.name)] = def.default_value;
  }
  for (const auto& [name, value] : spec.params) params[name] = value;

  const Container& box = spec.container;
  std::map<std::string, std::string> fields = {
      {"average", absl::StrCat(spec.average)},
      {"boundary", std::string(BoundaryName(box.boundary))},
      {"depth", ShortestDouble(box.dim == 3 ? box.depth : 0.0)},
      {"dim", absl::StrCat(box.dim)},
      {"equilibrate", absl::StrCat(spec.equilibrate)},
      {"every", absl::StrCat(spec.every)},
      {"intensities",
       absl::StrJoin(spec.intensities, ",",
                     [](std::string* out, double v) { out->append(ShortestDouble(v)); })},
      {"intensity_kind", std::string(IntensityKindName(spec.intensity_kind))},
      {"model", std::string(ModelName(spec.model))},
      {"model_version", absl::StrCat(ModelVersion(spec.model))},
      {"particles", absl::StrCat(spec.particles)},
      {"protocol", std::string(ProtocolName(spec.protocol))},
      {"seed", absl::StrCat(spec.seed)},
      {"width", ShortestDouble(box.width)},
  };
  for (const auto& [name, value] : params) {
    fields[absl::StrCat("param.", absl::CEscape(name))] = ShortestDouble(value);
  }

  std::string text = absl::StrCat("tapsim-canonical-spec=", kCanonicalSpecFormat, "\n");
  for (const auto& [key, value] : fields) absl::StrAppend(&text, key, "=", value, "\n");
  return text;
}

std::string SpecHash(const SweepSpec& spec) { return Sha256Hex(CanonicalSpec(spec)); }

}  // namespace tapsim::sim
