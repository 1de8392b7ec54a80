// Byte serialization of simulation state, for checkpoints. The caller does
// all I/O: these classes only turn values into bytes and back.
//
// Format: little-endian fixed-width integers, doubles as their IEEE-754 bit
// patterns (so a restore is bit-exact), strings and vectors length-prefixed.
// Every blob begins with a tag and a version, checked on read.
#ifndef TAPSIM_SIM_CHECKPOINT_H_
#define TAPSIM_SIM_CHECKPOINT_H_

#include <cstdint>
#include <string>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "absl/strings/string_view.h"
#include "sim/analysis/supports.h"
#include "sim/bed.h"
#include "sim/rng/philox.h"

namespace tapsim::sim {

class ByteWriter {
 public:
  void U8(uint8_t v) { out_.push_back(static_cast<char>(v)); }
  void U32(uint32_t v);
  void U64(uint64_t v);
  void I64(int64_t v) { U64(static_cast<uint64_t>(v)); }
  void F64(double v);
  void Str(absl::string_view s);
  void F64s(const std::vector<double>& v);
  void Header(uint32_t tag, uint32_t version) {
    U32(tag);
    U32(version);
  }
  void Rng(const RandomStream::State& s);
  void WriteBed(const Bed& bed);
  // The dim slots of each particle (a 2D record is two words a disk).
  void WriteSupports(const Supports& supports);

  const std::string& bytes() const { return out_; }
  std::string Release() { return std::move(out_); }

 private:
  std::string out_;
};

// Reads what a ByteWriter wrote. Every read fails with DATA_LOSS once the
// input is short or malformed; later reads keep failing.
class ByteReader {
 public:
  explicit ByteReader(absl::string_view in) : in_(in) {}

  absl::StatusOr<uint8_t> U8();
  absl::StatusOr<uint32_t> U32();
  absl::StatusOr<uint64_t> U64();
  absl::StatusOr<int64_t> I64();
  absl::StatusOr<double> F64();
  absl::StatusOr<std::string> Str();
  absl::StatusOr<std::vector<double>> F64s();
  // Checks the tag and that the version is at most `max_version`; returns it.
  absl::StatusOr<uint32_t> Header(uint32_t tag, uint32_t max_version);
  absl::StatusOr<RandomStream::State> Rng();
  absl::StatusOr<Bed> ReadBed();
  // What WriteSupports wrote for `particles` particles in `dim` dimensions;
  // DATA_LOSS as well when they break ValidateSupports.
  absl::StatusOr<Supports> ReadSupports(int particles, int dim);

  bool done() const { return pos_ == in_.size(); }
  // Bytes not read yet: a bound on how many records a count may announce.
  size_t remaining() const { return in_.size() - pos_; }

 private:
  absl::Status Need(size_t n);
  absl::string_view in_;
  size_t pos_ = 0;
};

}  // namespace tapsim::sim

#endif  // TAPSIM_SIM_CHECKPOINT_H_
