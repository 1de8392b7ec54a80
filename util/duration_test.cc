#include "util/duration.h"

#include "gtest/gtest.h"

namespace tapsim {
namespace {

TEST(ParseDurationTest, ReadsEachUnit) {
  EXPECT_EQ(*ParseDuration("30s"), absl::Seconds(30));
  EXPECT_EQ(*ParseDuration("10m"), absl::Minutes(10));
  EXPECT_EQ(*ParseDuration("2h"), absl::Hours(2));
  EXPECT_EQ(*ParseDuration("1d"), absl::Hours(24));
  EXPECT_EQ(*ParseDuration("500ms"), absl::Milliseconds(500));
  EXPECT_EQ(*ParseDuration("0s"), absl::ZeroDuration());
}

TEST(ParseDurationTest, AddsTerms) {
  EXPECT_EQ(*ParseDuration("1h30m"), absl::Minutes(90));
  EXPECT_EQ(*ParseDuration("1m1s500ms"), absl::Milliseconds(61500));
}

TEST(ParseDurationTest, RefusesWhatIsNotADuration) {
  for (const char* bad : {"", "30", "s", "-5s", "+5s", "1.5h", "5 s", "5S", "10x", "1w", "m5",
                          "5sm", " 5s", "5s ", "99999999999s", "367d"}) {
    absl::StatusOr<absl::Duration> d = ParseDuration(bad);
    EXPECT_FALSE(d.ok()) << "'" << bad << "' parsed as " << *d;
    if (!d.ok()) {
      EXPECT_EQ(d.status().code(), absl::StatusCode::kInvalidArgument);
      EXPECT_NE(d.status().message().find("30s, 10m, 2h"), absl::string_view::npos) << bad;
    }
  }
}

TEST(ParseDurationTest, AcceptsUpToAYear) {
  EXPECT_EQ(*ParseDuration("366d"), absl::Hours(24 * 366));
}

TEST(FormatDurationShortTest, RoundTrips) {
  for (const char* text : {"0s", "45s", "1h30m", "2d", "1m500ms"}) {
    absl::StatusOr<absl::Duration> d = ParseDuration(text);
    ASSERT_TRUE(d.ok()) << text;
    EXPECT_EQ(FormatDurationShort(*d), text);
  }
}

}  // namespace
}  // namespace tapsim
