#include "sim/checkpoint.h"

#include <bit>
#include <cstring>

#include "absl/strings/str_cat.h"
#include "util/status_macros.h"

namespace tapsim::sim {
namespace {
constexpr uint32_t kBedTag = 0x44454254;  // "TBED"
constexpr size_t kMaxElements = size_t{1} << 31;
}  // namespace

void ByteWriter::U32(uint32_t v) {
  for (int i = 0; i < 4; ++i) out_.push_back(static_cast<char>(v >> (8 * i)));
}
void ByteWriter::U64(uint64_t v) {
  for (int i = 0; i < 8; ++i) out_.push_back(static_cast<char>(v >> (8 * i)));
}
void ByteWriter::F64(double v) { U64(std::bit_cast<uint64_t>(v)); }
void ByteWriter::Str(absl::string_view s) {
  U64(s.size());
  out_.append(s.data(), s.size());
}
void ByteWriter::F64s(const std::vector<double>& v) {
  U64(v.size());
  for (double x : v) F64(x);
}
void ByteWriter::Rng(const RandomStream::State& s) {
  U64(s.seed);
  U32(s.stream);
  U32(s.task);
  U32(s.tap);
  U64(s.position);
}
void ByteWriter::WriteBed(const Bed& bed) {
  Header(kBedTag, 1);
  U32(bed.container.dim);
  F64(bed.container.width);
  F64(bed.container.depth);
  U32(static_cast<uint32_t>(bed.container.boundary));
  U64(bed.pos.size());
  for (int i = 0; i < bed.size(); ++i) {
    for (int k = 0; k < 3; ++k) F64(bed.pos[i][k]);
    F64(bed.radius[i]);
  }
}

absl::Status ByteReader::Need(size_t n) {
  if (in_.size() - pos_ < n) {
    pos_ = in_.size();
    return absl::DataLossError("checkpoint is truncated");
  }
  return absl::OkStatus();
}
absl::StatusOr<uint8_t> ByteReader::U8() {
  TAPSIM_RETURN_IF_ERROR(Need(1));
  return static_cast<uint8_t>(in_[pos_++]);
}
absl::StatusOr<uint32_t> ByteReader::U32() {
  TAPSIM_RETURN_IF_ERROR(Need(4));
  uint32_t v = 0;
  for (int i = 0; i < 4; ++i) v |= uint32_t{static_cast<uint8_t>(in_[pos_++])} << (8 * i);
  return v;
}
absl::StatusOr<uint64_t> ByteReader::U64() {
  TAPSIM_RETURN_IF_ERROR(Need(8));
  uint64_t v = 0;
  for (int i = 0; i < 8; ++i) v |= uint64_t{static_cast<uint8_t>(in_[pos_++])} << (8 * i);
  return v;
}
absl::StatusOr<int64_t> ByteReader::I64() {
  TAPSIM_ASSIGN_OR_RETURN(uint64_t v, U64());
  return static_cast<int64_t>(v);
}
absl::StatusOr<double> ByteReader::F64() {
  TAPSIM_ASSIGN_OR_RETURN(uint64_t v, U64());
  return std::bit_cast<double>(v);
}
absl::StatusOr<std::string> ByteReader::Str() {
  TAPSIM_ASSIGN_OR_RETURN(uint64_t n, U64());
  TAPSIM_RETURN_IF_ERROR(Need(n));
  std::string s(in_.substr(pos_, n));
  pos_ += n;
  return s;
}
absl::StatusOr<std::vector<double>> ByteReader::F64s() {
  TAPSIM_ASSIGN_OR_RETURN(uint64_t n, U64());
  if (n > (in_.size() - pos_) / 8) return absl::DataLossError("checkpoint: bad vector length");
  std::vector<double> v(n);
  for (auto& x : v) {
    TAPSIM_ASSIGN_OR_RETURN(x, F64());
  }
  return v;
}
absl::StatusOr<uint32_t> ByteReader::Header(uint32_t tag, uint32_t max_version) {
  TAPSIM_ASSIGN_OR_RETURN(uint32_t got_tag, U32());
  TAPSIM_ASSIGN_OR_RETURN(uint32_t version, U32());
  if (got_tag != tag) {
    return absl::DataLossError(absl::StrCat("checkpoint: expected tag ", tag, ", got ", got_tag));
  }
  if (version == 0 || version > max_version) {
    return absl::DataLossError(absl::StrCat("checkpoint: unsupported version ", version));
  }
  return version;
}
absl::StatusOr<RandomStream::State> ByteReader::Rng() {
  RandomStream::State s;
  TAPSIM_ASSIGN_OR_RETURN(s.seed, U64());
  TAPSIM_ASSIGN_OR_RETURN(s.stream, U32());
  TAPSIM_ASSIGN_OR_RETURN(s.task, U32());
  TAPSIM_ASSIGN_OR_RETURN(s.tap, U32());
  TAPSIM_ASSIGN_OR_RETURN(s.position, U64());
  return s;
}
absl::StatusOr<Bed> ByteReader::ReadBed() {
  TAPSIM_RETURN_IF_ERROR(Header(kBedTag, 1).status());
  Bed bed;
  TAPSIM_ASSIGN_OR_RETURN(uint32_t dim, U32());
  if (dim != 2 && dim != 3) return absl::DataLossError("checkpoint: bad dimension");
  bed.container.dim = static_cast<int>(dim);
  TAPSIM_ASSIGN_OR_RETURN(bed.container.width, F64());
  TAPSIM_ASSIGN_OR_RETURN(bed.container.depth, F64());
  TAPSIM_ASSIGN_OR_RETURN(uint32_t boundary, U32());
  if (boundary > 2) return absl::DataLossError("checkpoint: bad boundary");
  bed.container.boundary = static_cast<Boundary>(boundary);
  TAPSIM_ASSIGN_OR_RETURN(uint64_t n, U64());
  if (n > kMaxElements || n > (in_.size() - pos_) / 32) {
    return absl::DataLossError("checkpoint: bad particle count");
  }
  bed.pos.resize(n);
  bed.radius.resize(n);
  for (uint64_t i = 0; i < n; ++i) {
    for (int k = 0; k < 3; ++k) {
      TAPSIM_ASSIGN_OR_RETURN(bed.pos[i][k], F64());
    }
    TAPSIM_ASSIGN_OR_RETURN(bed.radius[i], F64());
  }
  return bed;
}

void ByteWriter::WriteSupports(const Supports& supports) {
  for (const auto& slots : supports.of) {
    for (int k = 0; k < supports.slots(); ++k) U32(static_cast<uint32_t>(slots[k]));
  }
}

absl::StatusOr<Supports> ByteReader::ReadSupports(int particles, int dim) {
  Supports s = Supports::Unsupported(particles, dim);
  for (auto& slots : s.of) {
    for (int k = 0; k < s.slots(); ++k) {
      TAPSIM_ASSIGN_OR_RETURN(uint32_t v, U32());
      slots[k] = static_cast<int>(v);
    }
  }
  if (absl::Status st = ValidateSupports(s); !st.ok()) {
    return absl::DataLossError(absl::StrCat("checkpoint: bad supports: ", st.message()));
  }
  return s;
}

}  // namespace tapsim::sim
