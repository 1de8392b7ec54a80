#include "util/text.h"

#include "gmock/gmock.h"
#include "gtest/gtest.h"

namespace tapsim {
namespace {

using ::testing::HasSubstr;

TEST(TextTest, Utf8IsCheckedStrictly) {
  EXPECT_TRUE(IsValidUtf8(""));
  EXPECT_TRUE(IsValidUtf8("phi \xCF\x86, epsilon \xCE\xB5, \xF0\x9F\x98\x80"));
  EXPECT_FALSE(IsValidUtf8("\xC3"));                // cut mid-character
  EXPECT_FALSE(IsValidUtf8("\xC0\xAF"));            // overlong "/"
  EXPECT_FALSE(IsValidUtf8("\xED\xA0\x80"));        // a surrogate
  EXPECT_FALSE(IsValidUtf8("\xF4\x90\x80\x80"));    // past U+10FFFF
  EXPECT_FALSE(IsValidUtf8("\xFF"));
}

TEST(TextTest, CheckTextNamesTheFieldAndTheRule) {
  EXPECT_TRUE(CheckText("label", "C2 small \xC3\xA9", 64).ok());
  absl::Status st = CheckText("label", std::string(300, 'a'), 255);
  EXPECT_EQ(st.code(), absl::StatusCode::kInvalidArgument);
  EXPECT_THAT(st.message(), HasSubstr("label: at most 255 bytes, got 300"));
  st = CheckText("owner", std::string(255, 'a') + "\xC3", 1024);
  EXPECT_THAT(st.message(), HasSubstr("owner: not valid UTF-8 (byte 255)"));
  st = CheckText("label", "x\x1b]52;c;aGk=\x07", 64);
  EXPECT_THAT(st.message(), HasSubstr("label: control character U+001B at byte 1"));
  EXPECT_THAT(CheckText("tag", "a\xC2\x9B" "b", 64).message(), HasSubstr("U+009B"));  // C1 CSI
  EXPECT_FALSE(CheckText("label", "two\nlines", 64).ok());
  EXPECT_TRUE(CheckText("error", "two\nlines\tand a tab", 64, TextKind::kMultiline).ok());
  EXPECT_FALSE(CheckText("error", "bell\a", 64, TextKind::kMultiline).ok());
}

TEST(TextTest, TruncateNeverSplitsACharacter) {
  EXPECT_EQ(TruncateUtf8("abc", 5), "abc");
  EXPECT_EQ(TruncateUtf8("ab\xC3\xA9", 3), "ab");
  EXPECT_EQ(TruncateUtf8("ab\xC3\xA9", 4), "ab\xC3\xA9");
  EXPECT_EQ(TruncateUtf8(std::string(255, 'a') + "\xC3\xA9", 256), std::string(255, 'a'));
}

TEST(TextTest, TerminalSafeDropsEscapesAndRepairsBytes) {
  EXPECT_EQ(TerminalSafe("runs/1 \xCF\x86"), "runs/1 \xCF\x86");
  // OSC 52 (write to the clipboard): ESC and BEL go, the rest is inert text.
  EXPECT_EQ(TerminalSafe("a\x1b]52;c;aGk=\x07z"), "a]52;c;aGk=z");
  EXPECT_EQ(TerminalSafe("\xC2\x9B" "31m"), "31m");  // C1 CSI
  EXPECT_EQ(TerminalSafe("x\xFFy"), "x\xEF\xBF\xBDy");
  EXPECT_EQ(TerminalSafe("a\r\nb"), "ab");
  EXPECT_EQ(TerminalSafe("a\r\nb\tc", true), "a\nb\tc");
}

}  // namespace
}  // namespace tapsim
