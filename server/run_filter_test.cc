#include "server/run_filter.h"

#include "absl/time/time.h"
#include "gmock/gmock.h"
#include "gtest/gtest.h"

namespace tapsim::server {
namespace {

TEST(RunFilterTest, EmptyMatchesEverything) {
  auto f = ParseRunFilter("");
  ASSERT_TRUE(f.ok()) << f.status();
  EXPECT_FALSE(f->model || f->state || f->label || f->tag || f->owner || f->created_after ||
               f->created_before);
}

TEST(RunFilterTest, EveryTerm) {
  auto f = ParseRunFilter(
      R"(model=c state=running label="two words \"quoted\"" tag=paper owner=al@lab )"
      R"(created>2026-01-01T00:00:00Z created<2026-02-01T12:30:00Z)");
  ASSERT_TRUE(f.ok()) << f.status();
  EXPECT_EQ(*f->model, "C");
  EXPECT_EQ(*f->state, store::RunState::kRunning);
  EXPECT_EQ(*f->label, "two words \"quoted\"");
  EXPECT_EQ(*f->tag, "paper");
  EXPECT_EQ(*f->owner, "al@lab");
  EXPECT_EQ(*f->created_after, absl::FromUnixSeconds(1767225600));
  EXPECT_EQ(*f->created_before, absl::FromUnixSeconds(1769949000));
}

TEST(RunFilterTest, BadTermsNameWhatIsWrong) {
  struct Case {
    const char* filter;
    const char* says;
  } cases[] = {
      {"model=E", "model 'E'"},
      {"state=DONE", "state 'DONE'"},
      {"colour=red", "unknown key 'colour'"},
      {"label=\"open", "no closing quote"},
      {"created>yesterday", "RFC 3339"},
      {"model<C", "only created"},
      {"tag=a tag=b", "given twice"},
      {"justaword", "not KEY=VALUE"},
  };
  for (const Case& c : cases) {
    auto f = ParseRunFilter(c.filter);
    ASSERT_FALSE(f.ok()) << c.filter;
    EXPECT_EQ(f.status().code(), absl::StatusCode::kInvalidArgument);
    EXPECT_THAT(std::string(f.status().message()), ::testing::HasSubstr(c.says)) << c.filter;
    EXPECT_THAT(std::string(f.status().message()), ::testing::HasSubstr("filter:")) << c.filter;
  }
}

}  // namespace
}  // namespace tapsim::server
