#include "web/web_assets.h"

#include <regex>
#include <string>

#include "gmock/gmock.h"
#include "gtest/gtest.h"

namespace tapsim::web {
namespace {

using ::testing::HasSubstr;
using ::testing::IsNull;
using ::testing::NotNull;
using ::testing::StartsWith;

TEST(WebAssetsTest, HasTheDashboardAndUPlot) {
  for (const char* name : {"index.html", "app.js", "style.css", "uPlot.iife.min.js",
                           "uPlot.min.css", "uPlot.LICENSE.txt"}) {
    const EmbeddedFile* f = FindFile(name);
    ASSERT_THAT(f, NotNull()) << name;
    EXPECT_FALSE(f->data.empty()) << name;
  }
  EXPECT_THAT(FindFile("nope.js"), IsNull());
  EXPECT_THAT(FindFile(""), IsNull());
}

// Issue 20: the paper's values are embedded from report/paper_values.json
// itself (the one source), not from a copy under web/.
TEST(WebAssetsTest, EmbedsThePapersValues) {
  const EmbeddedFile* f = FindFile("paper_values.json");
  ASSERT_THAT(f, NotNull());
  EXPECT_EQ(f->content_type, "application/json");
  const std::string text(f->data);
  EXPECT_THAT(text, HasSubstr("\"quoted\""));
  EXPECT_THAT(text, HasSubstr("\"id\": \"b-plateau\""));
  EXPECT_THAT(FindFile("paper_panel.js"), NotNull());
}

TEST(WebAssetsTest, ContentTypesFollowTheExtension) {
  EXPECT_EQ(FindFile("index.html")->content_type, "text/html; charset=utf-8");
  EXPECT_EQ(FindFile("app.js")->content_type, "text/javascript; charset=utf-8");
  EXPECT_EQ(FindFile("uPlot.min.css")->content_type, "text/css; charset=utf-8");
  EXPECT_EQ(FindFile("uPlot.LICENSE.txt")->content_type, "text/plain; charset=utf-8");
}

TEST(WebAssetsTest, FilesAreSortedAndByteExact) {
  const auto& files = Files();
  for (size_t i = 1; i < files.size(); ++i) EXPECT_LT(files[i - 1].path, files[i].path);
  const EmbeddedFile* html = FindFile("index.html");
  EXPECT_THAT(std::string(html->data), StartsWith("<!doctype html>"));
  EXPECT_THAT(std::string(FindFile("uPlot.iife.min.js")->data), HasSubstr("uPlot"));
}

// Every script and stylesheet the page loads is embedded and served from
// /static/: nothing comes from outside.
TEST(WebAssetsTest, IndexLoadsOnlyEmbeddedFiles) {
  const std::string html(FindFile("index.html")->data);
  const std::regex ref(R"re((?:src|href)="([^"#][^"]*)")re");
  int refs = 0;
  for (auto it = std::sregex_iterator(html.begin(), html.end(), ref); it != std::sregex_iterator();
       ++it) {
    const std::string url = (*it)[1];
    if (url.rfind("data:", 0) == 0) continue;
    ASSERT_THAT(url, StartsWith("/static/"));
    EXPECT_THAT(FindFile(url.substr(8)), NotNull()) << url;
    ++refs;
  }
  EXPECT_EQ(refs, 10);  // two stylesheets, uPlot and the dashboard's seven scripts
}

}  // namespace
}  // namespace tapsim::web
