#include "util/format.h"

#include <cmath>
#include <limits>

#include "gtest/gtest.h"

namespace tapsim {
namespace {

TEST(ShortestDoubleTest, RoundTripsExactly) {
  for (double v : {0.1, 1.0 / 3.0, 0.78539816339744828, 1e-300, -2.5, 123456789.125}) {
    auto back = ParseDouble(ShortestDouble(v));
    ASSERT_TRUE(back.ok());
    EXPECT_EQ(*back, v);
  }
  EXPECT_EQ(ShortestDouble(0.1), "0.1");
  EXPECT_EQ(ShortestDouble(2.0), "2");
  EXPECT_EQ(ShortestDouble(std::nan("")), "nan");
}

TEST(ParseTest, RejectsGarbage) {
  EXPECT_FALSE(ParseDouble("").ok());
  EXPECT_FALSE(ParseDouble("1.5x").ok());
  EXPECT_FALSE(ParseDouble("abc").ok());
  EXPECT_FALSE(ParseDouble("inf").ok());
  EXPECT_TRUE(ParseDouble("+2.5").ok());
  EXPECT_FALSE(ParseInt("2.5").ok());
  EXPECT_EQ(*ParseInt("42"), 42);
}

}  // namespace
}  // namespace tapsim

namespace tapsim {
namespace {

TEST(JsonQuoteTest, EscapesQuotesBackslashesAndControlCharacters) {
  EXPECT_EQ(JsonQuote(""), "\"\"");
  EXPECT_EQ(JsonQuote("plain é"), "\"plain é\"");
  EXPECT_EQ(JsonQuote("a\"b\\c"), "\"a\\\"b\\\\c\"");
  EXPECT_EQ(JsonQuote("line\nnext\ttab\x01"), "\"line\\nnext\\u0009tab\\u0001\"");
}

}  // namespace
}  // namespace tapsim
