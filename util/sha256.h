// SHA-256 (FIPS 180-4), for the canonical spec hash. Not for secrets: no
// attempt is made at constant time.
//
//   Sha256 h;
//   h.Update("ab");
//   h.Update("c");
//   std::string hex = ToHex(h.Finish());   // "ba7816bf..."
//   std::string same = Sha256Hex("abc");
#ifndef TAPSIM_UTIL_SHA256_H_
#define TAPSIM_UTIL_SHA256_H_

#include <array>
#include <cstddef>
#include <cstdint>
#include <string>

#include "absl/strings/string_view.h"

namespace tapsim {

class Sha256 {
 public:
  using Digest = std::array<uint8_t, 32>;

  Sha256();
  // Appends bytes to the message. REQUIRES: Finish() not called yet.
  void Update(absl::string_view data);
  // Pads, processes the last block and returns the digest. Call once.
  Digest Finish();

 private:
  void Compress(const uint8_t* block);

  std::array<uint32_t, 8> state_;
  std::array<uint8_t, 64> buffer_;
  size_t buffered_ = 0;      // bytes in buffer_
  uint64_t total_bits_ = 0;  // message length so far
};

// Lowercase hexadecimal of the digest (64 characters).
std::string ToHex(const Sha256::Digest& digest);
// Hex SHA-256 of `data` in one call.
std::string Sha256Hex(absl::string_view data);

}  // namespace tapsim

#endif  // TAPSIM_UTIL_SHA256_H_
