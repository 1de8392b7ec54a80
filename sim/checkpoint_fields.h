// One field list for both directions of a checkpoint. A model lists the
// fields of its state once, as a template over the direction,
//
//   template <typename Fields, typename Self>  // Self: const MyModel to save, MyModel to restore
//   void MyModel::StateFields(Fields& f, Self& s) {
//     f.Bed(s.bed_, s.particles_, 2);
//     f.F64(s.last_expansion_);
//     f.Bool(s.last_.capped);
//   }
//
// and saves with SaveFields (a FieldWriter) and restores with RestoreFields
// (a FieldReader): what is written and what is read back can no longer
// drift apart. Every call is one value in the ByteWriter format
// (sim/checkpoint.h), in the order of the calls.
#ifndef TAPSIM_SIM_CHECKPOINT_FIELDS_H_
#define TAPSIM_SIM_CHECKPOINT_FIELDS_H_

#include <cstdint>
#include <optional>
#include <string>
#include <utility>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "absl/strings/string_view.h"
#include "sim/analysis/supports.h"
#include "sim/bed.h"
#include "sim/checkpoint.h"
#include "sim/geometry/container.h"

namespace tapsim::sim {

// Whether two containers are the same box (depth counts in 3D only).
bool SameContainer(const Container& a, const Container& b);

// The overlap a restored hard-particle bed may hold, as a fraction of the
// smaller diameter: a finished deposit of models A, B and C has none beyond
// 1e-9 d (MODELS.md), so 1e-6 leaves a margin of 1000 and still refuses any
// bed a deposit cannot have made.
inline constexpr double kRestoredMaxOverlap = 1e-6;
// INVALID_ARGUMENT naming the particle(s) unless every coordinate is finite
// and within kMaxCoordinate (sim/analysis/overlaps.h), every particle is
// above the floor and inside side walls, and no two overlap, each to within
// `max_overlap` (a fraction of the smaller diameter; of d for the floor and
// walls). Linear time and memory.
absl::Status CheckRestoredBed(const sim::Bed& bed, double max_overlap = kRestoredMaxOverlap);

// The saving direction: each field appended to a ByteWriter.
class FieldWriter {
 public:
  explicit FieldWriter(ByteWriter& w) : w_(w) {}
  FieldWriter(const FieldWriter&) = delete;
  FieldWriter& operator=(const FieldWriter&) = delete;

  void F64(double v) { w_.F64(v); }
  void I64(int64_t v) { w_.I64(v); }
  void Bool(bool v) { w_.U8(v ? 1 : 0); }                // one byte
  void U32(int v) { w_.U32(static_cast<uint32_t>(v)); }  // an int as four bytes
  // `container` and `particles` are what a reader requires of the bed.
  void Bed(const sim::Bed& bed, const Container& /*container*/, int /*particles*/) {
    w_.WriteBed(bed);
  }
  void Supports(const sim::Supports& supports, int /*particles*/, int /*dim*/) {
    w_.WriteSupports(supports);
  }
  // A part with its own format: T::Save(ByteWriter&). REQUIRES: v has a value.
  template <typename T>
  void Nested(const std::optional<T>& v) {
    v->Save(w_);
  }
  // Only the reader checks what it read.
  template <typename Predicate>
  void Check(Predicate&& /*holds*/, absl::string_view /*message*/) {}

 private:
  ByteWriter& w_;
};

// The restoring direction: each field read from a ByteReader into the field.
// The first failure stops the reading (later fields are left as they were)
// and is what Finish() returns.
class FieldReader {
 public:
  explicit FieldReader(ByteReader& r) : r_(r) {}
  FieldReader(const FieldReader&) = delete;
  FieldReader& operator=(const FieldReader&) = delete;

  void F64(double& v) {
    if (status_.ok()) Take(r_.F64(), v);
  }
  void I64(int64_t& v) {
    if (status_.ok()) Take(r_.I64(), v);
  }
  void Bool(bool& v) {
    uint8_t byte = 0;
    if (status_.ok() && Take(r_.U8(), byte)) v = byte != 0;
  }
  void U32(int& v) {
    uint32_t word = 0;
    if (status_.ok() && Take(r_.U32(), word)) v = static_cast<int>(word);
  }
  // INVALID_ARGUMENT for a bed of other than `particles` particles in another
  // container: it does not fit the model. The same for a bed that no
  // deposit can have left (CheckRestoredBed): the bytes came from outside
  // (a worker's checkpoint), so what they hold is checked like input.
  void Bed(sim::Bed& bed, const Container& container, int particles) {
    if (status_.ok()) Take(r_.ReadBed(), bed);
    Check([&] { return bed.size() == particles && SameContainer(bed.container, container); },
          "checkpoint: bed does not match the spec");
    if (status_.ok()) status_ = CheckRestoredBed(bed);
  }
  // DATA_LOSS as well for supports that break ValidateSupports.
  void Supports(sim::Supports& supports, int particles, int dim) {
    if (status_.ok()) Take(r_.ReadSupports(particles, dim), supports);
  }
  // A part with its own format: static absl::StatusOr<T> T::Load(ByteReader&).
  template <typename T>
  void Nested(std::optional<T>& v) {
    if (!status_.ok()) return;
    absl::StatusOr<T> part = T::Load(r_);
    if (!part.ok()) {
      status_ = part.status();
      return;
    }
    v.emplace(*std::move(part));
  }
  // INVALID_ARGUMENT with `message` unless holds() (called only if every
  // field so far was read): the state read does not fit the model.
  template <typename Predicate>
  void Check(Predicate&& holds, absl::string_view message) {
    if (status_.ok() && !holds()) status_ = absl::InvalidArgumentError(message);
  }

  // The first failure; else DATA_LOSS if bytes are left over; else OK.
  absl::Status Finish() const {
    if (!status_.ok()) return status_;
    if (!r_.done()) return absl::DataLossError("checkpoint: trailing bytes");
    return absl::OkStatus();
  }

 private:
  template <typename T, typename U>
  bool Take(absl::StatusOr<T> got, U& v) {
    if (!got.ok()) {
      status_ = got.status();
      return false;
    }
    v = *std::move(got);
    return true;
  }

  ByteReader& r_;
  absl::Status status_;
};

// A blob of `tag` and `version`: the header, then what `fields` writes
// (called with a FieldWriter&).
template <typename List>
std::string SaveFields(uint32_t tag, uint32_t version, List&& fields) {
  ByteWriter w;
  w.Header(tag, version);
  FieldWriter writer(w);
  fields(writer);
  return w.Release();
}

// Reads what SaveFields wrote into `self`, all or nothing: `fields` (called
// with a FieldReader& and a copy of `self`) fills the copy, which replaces
// `self` only if the header (`tag`, version at most `max_version`), every
// field and the end of the bytes check out.
template <typename Self, typename List>
absl::Status RestoreFields(absl::string_view bytes, uint32_t tag, uint32_t max_version, Self& self,
                           List&& fields) {
  ByteReader r(bytes);
  if (absl::Status st = r.Header(tag, max_version).status(); !st.ok()) return st;
  Self restored = self;
  FieldReader reader(r);
  fields(reader, restored);
  if (absl::Status st = reader.Finish(); !st.ok()) return st;
  self = std::move(restored);
  return absl::OkStatus();
}

}  // namespace tapsim::sim

#endif  // TAPSIM_SIM_CHECKPOINT_FIELDS_H_
