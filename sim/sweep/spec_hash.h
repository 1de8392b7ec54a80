// The canonical form of a sweep spec and its hash: two specs whose runs give
// identical samples have the same hash, and two that may not have different
// ones. The server uses it to recognise a resubmitted sweep.
//
// The canonical text is one "key=value" line per field, keys sorted, after a
// format line; floats are written as shortest round-trip decimals, model
// parameters are listed with their defaults filled in (so giving a default
// explicitly hashes like omitting it), and the model's version
// (ModelVersion) is included, so a code change that alters a model's results
// changes every hash of that model. Label, tags and preset name are not part
// of it; neither is depth in 2D, which the models ignore.
//
//   sim::SweepSpec spec = ...;               // Validate(spec).ok()
//   std::string id = sim::SpecHash(spec);    // 64 hex digits
//
// Changing the canonical text changes every stored hash: bump
// kCanonicalSpecFormat when you must, and say so in the commit.
#ifndef TAPSIM_SIM_SWEEP_SPEC_HASH_H_
#define TAPSIM_SIM_SWEEP_SPEC_HASH_H_

#include <string>

#include "sim/sweep/sweep_spec.h"

namespace tapsim::sim {

inline constexpr int kCanonicalSpecFormat = 1;

// The canonical text. Meant for validated specs; any spec gives some text.
std::string CanonicalSpec(const SweepSpec& spec);
// Lowercase hex SHA-256 of CanonicalSpec(spec).
std::string SpecHash(const SweepSpec& spec);

}  // namespace tapsim::sim

#endif  // TAPSIM_SIM_SWEEP_SPEC_HASH_H_
