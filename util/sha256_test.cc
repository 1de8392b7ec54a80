#include "util/sha256.h"

#include <string>

#include "gtest/gtest.h"

namespace tapsim {
namespace {

// Test vectors of FIPS 180-2, appendix B, and the empty message.
TEST(Sha256Test, OneBlockMessage) {
  EXPECT_EQ(Sha256Hex("abc"), "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad");
}

TEST(Sha256Test, EmptyMessage) {
  EXPECT_EQ(Sha256Hex(""), "e3b0c44298fc1c149afbf4c8996fb92427ae41e4649b934ca495991b7852b855");
}

TEST(Sha256Test, TwoBlockMessage) {
  EXPECT_EQ(Sha256Hex("abcdbcdecdefdefgefghfghighijhijkijkljklmklmnlmnomnopnopq"),
            "248d6a61d20638b8e5c026930c3e6039a33ce45964ff2167f6ecedd419db06c1");
}

TEST(Sha256Test, OneMillionA) {
  EXPECT_EQ(Sha256Hex(std::string(1000000, 'a')),
            "cdc76e5c9914fb9281a1c7e284d73e67f1809a48a497200e046d39ccc7112cd0");
}

TEST(Sha256Test, IncrementalUpdatesMatchOneShot) {
  const std::string message(1000, 'x');
  const std::string expected = Sha256Hex(message);
  // Every split point crossing the 64-byte block and the 56-byte padding edge.
  for (size_t split : {0, 1, 55, 56, 63, 64, 65, 119, 120, 128, 999, 1000}) {
    Sha256 h;
    h.Update(absl::string_view(message).substr(0, split));
    h.Update(absl::string_view(message).substr(split));
    EXPECT_EQ(ToHex(h.Finish()), expected) << "split " << split;
  }
  // Byte by byte.
  Sha256 h;
  for (char c : message) h.Update(absl::string_view(&c, 1));
  EXPECT_EQ(ToHex(h.Finish()), expected);
}

TEST(Sha256Test, PaddingLengthsAroundTheBlockEdge) {
  // Lengths 55 and 56 need one and two padding blocks respectively
  // (values from sha256sum).
  EXPECT_EQ(Sha256Hex(std::string(55, 'a')),
            "9f4390f8d30c2dd92ec9f095b65e2b9ae9b0a925a5258e241c9f1e910f734318");
  EXPECT_EQ(Sha256Hex(std::string(56, 'a')),
            "b35439a4ac6f0948b6d6f9e3c6af0f5f590ce20f1bde7090ef7970686ec6738a");
  EXPECT_EQ(Sha256Hex(std::string(64, 'a')),
            "ffe054fe7ae0cb6dc65c3af9b61d5209f439851db43d0ba5997337df154668eb");
}

}  // namespace
}  // namespace tapsim
