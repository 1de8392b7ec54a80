// `tapsim packing RUN`: the final packings of a run's intensity points (the
// bed at the end of each point's last tap) as extended XYZ files, which OVITO
// opens and `tapsim arches` reads (format: sim/analysis/packing_xyz.h).
//
//   $ tapsim packing 12 --point 3 -o eps-2.xyz     # one point, to a file (or stdout)
//   $ tapsim packing 12 --dir beds                 # every point: beds/point-K.xyz
//   $ tapsim arches beds/point-3.xyz --picture p3.png
//
// WritePackings is the piece `tapsim run --packings DIR` shares.
#ifndef TAPSIM_CLIENT_COMMANDS_PACKING_H_
#define TAPSIM_CLIENT_COMMANDS_PACKING_H_

#include <cstdio>
#include <optional>
#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "client/rpc.h"
#include "proto/tapsim/v1/tapsim.grpc.pb.h"

namespace tapsim::client {

// GetPacking with a deadline. `name` is "runs/N". NOT_FOUND while the point
// has no packing yet; INVALID_ARGUMENT for a point outside the run's.
absl::StatusOr<tapsim::v1::Packing> FetchPacking(tapsim::v1::TapSim::StubInterface& stub,
                                                 const std::string& name, int point,
                                                 const CallOptions& call);

// DIR/point-K.xyz.
std::string PackingPath(const std::string& dir, int point);

struct WrittenPackings {
  std::vector<std::string> paths;  // written, by point
  std::vector<int> missing;        // points with no packing (yet)
  tapsim::v1::Run run;             // as read before the packings
};

// Writes the packing of each of `points` (empty: every point of the run)
// into `dir` (created if missing) as PackingPath(dir, K). Points without a
// packing are listed in `missing`, not an error. Errors: the server's status
// for any other failed call; PERMISSION_DENIED / DATA_LOSS when a file
// cannot be written.
absl::StatusOr<WrittenPackings> WritePackings(tapsim::v1::TapSim::StubInterface& stub,
                                              const std::string& name, const std::string& dir,
                                              const std::vector<int>& points,
                                              const CallOptions& call);

struct PackingOptions {
  std::string run;
  std::optional<int> point{};  // --point K
  std::string out{};           // -o FILE (one point); empty: stdout
  std::string dir{};           // --dir DIR: point-K.xyz files
  bool quiet = false;        // no messages on stderr
  CallOptions call;
};

// With --point K (and no --dir): that point's text on `out` or into -o FILE.
// With --dir DIR: every point's packing (or only K's, with --point) written
// as DIR/point-K.xyz, each path printed on `out`. Exit 0 when everything
// asked for was written; 1 when a point has no packing yet (the others are
// still written; stderr names them), the run is unknown, or a file cannot
// be written; 2 for bad input (no --point nor --dir, -o with --dir, a
// negative or out-of-range point, a bad run name).
int PackingCommand(const PackingOptions& options, std::FILE* out = stdout);
int PackingCommand(const PackingOptions& options, tapsim::v1::TapSim::StubInterface& stub,
                   std::FILE* out = stdout);

}  // namespace tapsim::client

#endif  // TAPSIM_CLIENT_COMMANDS_PACKING_H_
