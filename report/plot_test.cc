#include "report/plot.h"

#include <cairo.h>
#include <fontconfig/fontconfig.h>

#include <cmath>
#include <cstdint>
#include <fstream>
#include <iterator>
#include <limits>
#include <memory>
#include <regex>
#include <string>

#include "gtest/gtest.h"

namespace tapsim::report {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr std::uint32_t kFirstSeriesRgb = 0x0072B2;   // palette[0]
constexpr std::uint32_t kSecondSeriesRgb = 0xD55E00;  // palette[1]

// Drops cairo's process-wide font caches after the last test, so that leak
// checkers (ASan, valgrind) see only what WriteFigure itself failed to free.
class CairoCacheReset : public ::testing::Environment {
 public:
  void TearDown() override {
    cairo_debug_reset_static_data();
    FcFini();  // fontconfig's configuration, loaded by cairo's toy font API
  }
};
const ::testing::Environment* const kCairoCacheReset =
    ::testing::AddGlobalTestEnvironment(new CairoCacheReset);

std::string TempPath(const std::string& name) {
  return ::testing::TempDir() + "/plot_test_" + name;
}

std::string ReadFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

PlotSeries Series(std::string label, std::vector<double> x, std::vector<double> y,
                  std::vector<double> y_err = {}) {
  PlotSeries s;
  s.label = std::move(label);
  s.x = std::move(x);
  s.y = std::move(y);
  s.y_err = std::move(y_err);
  return s;
}

// phi, number of arches and mean arch size against epsilon.
Figure ThreePanelFigure() {
  Figure f;
  f.title = "Tapping sweep";
  f.x_label = "epsilon";
  f.width_px = 640;
  f.panel_height_px = 300;
  const std::vector<double> eps = {0.1, 0.5, 1, 2, 3};
  f.panels.push_back(
      {"phi",
       {Series("mean", eps, {0.80, 0.79, 0.78, 0.785, 0.79}, {0.004, 0.003, 0.005, 0.004, 0.003}),
        Series("half-width", eps, {0.79, 0.78, 0.77, 0.775, 0.78})}});
  f.panels.push_back({"arches", {Series("", eps, {12, 19, 27, 31, 30}, {1, 2, 2, 2, 2})}});
  f.panels.push_back({"arch size", {Series("", eps, {2.1, 2.4, 2.9, 3.3, 3.4})}});
  return f;
}

// Reads big-endian uint32 at `offset`.
std::uint32_t BigEndian32(const std::string& bytes, size_t offset) {
  std::uint32_t v = 0;
  for (size_t i = 0; i < 4; ++i) v = (v << 8) | static_cast<unsigned char>(bytes[offset + i]);
  return v;
}

struct PixelCounts {
  int non_white = 0;
  int first_series = 0;
  int second_series = 0;
};

// Loads the PNG at `path` with cairo and counts pixels by colour.
PixelCounts CountPixels(const std::string& path) {
  std::unique_ptr<cairo_surface_t, decltype(&cairo_surface_destroy)> png(
      cairo_image_surface_create_from_png(path.c_str()), &cairo_surface_destroy);
  PixelCounts counts;
  EXPECT_EQ(cairo_surface_status(png.get()), CAIRO_STATUS_SUCCESS);
  if (cairo_surface_status(png.get()) != CAIRO_STATUS_SUCCESS) return counts;
  const unsigned char* data = cairo_image_surface_get_data(png.get());
  const int stride = cairo_image_surface_get_stride(png.get());
  for (int row = 0; row < cairo_image_surface_get_height(png.get()); ++row) {
    const auto* line = reinterpret_cast<const std::uint32_t*>(data + row * stride);
    for (int col = 0; col < cairo_image_surface_get_width(png.get()); ++col) {
      const std::uint32_t rgb = line[col] & 0xFFFFFF;  // opaque: alpha is 0xFF
      counts.non_white += rgb != 0xFFFFFF;
      counts.first_series += rgb == kFirstSeriesRgb;
      counts.second_series += rgb == kSecondSeriesRgb;
    }
  }
  return counts;
}

TEST(WriteFigureTest, PngHasSignatureAndDocumentedSize) {
  const Figure f = ThreePanelFigure();
  const std::string path = TempPath("three.png");
  ASSERT_TRUE(WriteFigure(f, path).ok());
  const std::string png = ReadFile(path);
  ASSERT_GE(png.size(), 24u);
  EXPECT_EQ(png.substr(0, 8), std::string("\x89PNG\r\n\x1a\n", 8));
  EXPECT_EQ(png.substr(12, 4), "IHDR");
  EXPECT_EQ(BigEndian32(png, 16), 640u);
  EXPECT_EQ(BigEndian32(png, 20), 3u * 300u);
}

// A figure for a talk or a paper: PDF (vector), a page of 0.75 pt a pixel.
TEST(WriteFigureTest, PdfIsWrittenAndRendered) {
  const std::string path = TempPath("three.pdf");
  ASSERT_TRUE(WriteFigure(ThreePanelFigure(), path).ok());
  const std::string pdf = ReadFile(path);
  EXPECT_EQ(pdf.substr(0, 5), "%PDF-");
  EXPECT_NE(pdf.find("/MediaBox [ 0 0 480 675 ]"), std::string::npos)  // 640 x 900 px
      << pdf.substr(0, 2000);
  const absl::StatusOr<std::string> bytes = RenderFigure(ThreePanelFigure(), "PDF");
  ASSERT_TRUE(bytes.ok()) << bytes.status();
  EXPECT_EQ(bytes->substr(0, 5), "%PDF-");
  EXPECT_TRUE(WriteFigure(ThreePanelFigure(), TempPath("upper.PDF")).ok());
}

// --dpi scales a PNG's pixels, not its layout; --size sets the whole figure.
TEST(WriteFigureTest, DpiAndSizeSetThePngPixels) {
  Figure f = ThreePanelFigure();
  ASSERT_TRUE(ApplyFigureSize("1200x600", "--size", f).ok());
  EXPECT_EQ(f.width_px, 1200);
  EXPECT_EQ(f.panel_height_px, 200);  // three panels share the height
  f.dpi = 192;
  const std::string path = TempPath("sized.png");
  ASSERT_TRUE(WriteFigure(f, path).ok());
  const std::string png = ReadFile(path);
  ASSERT_GE(png.size(), 24u);
  EXPECT_EQ(BigEndian32(png, 16), 2400u);
  EXPECT_EQ(BigEndian32(png, 20), 1200u);
  for (const char* bad : {"12x7", "1200", "axb", "1200x700x3", "9000x700", ""}) {
    Figure g = ThreePanelFigure();
    const absl::Status st = ApplyFigureSize(bad, "--size", g);
    EXPECT_EQ(st.code(), absl::StatusCode::kInvalidArgument) << bad;
    EXPECT_NE(st.message().find("--size"), absl::string_view::npos);
  }
  f.dpi = 5;
  EXPECT_EQ(WriteFigure(f, TempPath("lowdpi.png")).code(), absl::StatusCode::kInvalidArgument);
}

TEST(WriteFigureTest, PngShowsTheSeries) {
  const std::string path = TempPath("pixels.png");
  ASSERT_TRUE(WriteFigure(ThreePanelFigure(), path).ok());
  const PixelCounts counts = CountPixels(path);
  EXPECT_GT(counts.non_white, 1000);
  EXPECT_GT(counts.first_series, 20);
  EXPECT_GT(counts.second_series, 20);
}

TEST(WriteFigureTest, NoPlottablePointsMeansNoSeriesColour) {
  Figure f;
  f.panels.push_back({"y", {Series("", {kNaN, 1}, {1, kNaN})}});
  const std::string path = TempPath("empty_data.png");
  ASSERT_TRUE(WriteFigure(f, path).ok());
  const PixelCounts counts = CountPixels(path);
  EXPECT_GT(counts.non_white, 0);  // frame, ticks and labels
  EXPECT_EQ(counts.first_series, 0);
}

TEST(WriteFigureTest, SvgIsWritten) {
  const std::string path = TempPath("three.svg");
  ASSERT_TRUE(WriteFigure(ThreePanelFigure(), path).ok());
  const std::string svg = ReadFile(path);
  EXPECT_NE(svg.find("<svg"), std::string::npos);
  EXPECT_NE(svg.find("viewBox=\"0 0 640 900\""), std::string::npos);
}

TEST(RenderFigureTest, BytesAreThoseOfTheFile) {
  // cairo numbers the surfaces of a process in its SVG ids ("surface12").
  const std::regex surface_id("surface[0-9]+");
  for (const char* format : {"png", "svg"}) {
    const std::string path = TempPath(std::string("same.") + format);
    ASSERT_TRUE(WriteFigure(ThreePanelFigure(), path).ok());
    const absl::StatusOr<std::string> bytes = RenderFigure(ThreePanelFigure(), format);
    ASSERT_TRUE(bytes.ok()) << bytes.status();
    EXPECT_EQ(std::regex_replace(*bytes, surface_id, "surface"),
              std::regex_replace(ReadFile(path), surface_id, "surface"))
        << format;
  }
  EXPECT_EQ(RenderFigure(ThreePanelFigure(), "SVG")->substr(0, 5), "<?xml");
  EXPECT_EQ(RenderFigure(ThreePanelFigure(), "jpg").status().code(),
            absl::StatusCode::kInvalidArgument);
  EXPECT_EQ(RenderFigure(Figure{}, "png").status().code(), absl::StatusCode::kInvalidArgument);
}

TEST(WriteFigureTest, ExtensionIsCaseInsensitive) {
  EXPECT_TRUE(WriteFigure(ThreePanelFigure(), TempPath("upper.PNG")).ok());
  EXPECT_TRUE(WriteFigure(ThreePanelFigure(), TempPath("upper.Svg")).ok());
}

TEST(WriteFigureTest, NanPointsAndDegenerateSeriesStillWrite) {
  Figure f;
  f.x_label = "x";
  f.panels.push_back(
      {"nan",
       {Series("gappy", {0, 1, kNaN, 3, 4}, {1, kNaN, 2, 3, 2}, {0.1, 0.1, 0.1, kNaN, 0.2})}});
  f.panels.push_back({"single", {Series("one", {2}, {5}, {0})}});
  f.panels.push_back({"flat", {Series("", {1, 2, 3}, {0, 0, 0})}});
  f.panels.push_back({"none", {}});
  f.panels.push_back({"inf", {Series("", {1, 2}, {INFINITY, -INFINITY})}});
  const std::string png = TempPath("degenerate.png");
  ASSERT_TRUE(WriteFigure(f, png).ok());
  EXPECT_GT(CountPixels(png).first_series, 0);
  EXPECT_TRUE(WriteFigure(f, TempPath("degenerate.svg")).ok());
}

TEST(WriteFigureTest, SinglePointFigureWrites) {
  Figure f;
  f.panels.push_back({"", {Series("", {7}, {7})}});
  const std::string path = TempPath("single.png");
  ASSERT_TRUE(WriteFigure(f, path).ok());
  EXPECT_GT(CountPixels(path).first_series, 0);
}

TEST(WriteFigureTest, RejectsOtherExtensions) {
  const Figure f = ThreePanelFigure();
  for (const char* name : {"plot.jpg", "plot", "plot.png.txt", "plotpng"}) {
    EXPECT_EQ(WriteFigure(f, TempPath(name)).code(), absl::StatusCode::kInvalidArgument) << name;
  }
}

TEST(WriteFigureTest, RejectsEmptyFigure) {
  EXPECT_EQ(WriteFigure(Figure{}, TempPath("none.png")).code(), absl::StatusCode::kInvalidArgument);
}

TEST(WriteFigureTest, RejectsMismatchedLengths) {
  Figure f = ThreePanelFigure();
  f.panels[1].series[0].x.pop_back();
  EXPECT_EQ(WriteFigure(f, TempPath("bad.png")).code(), absl::StatusCode::kInvalidArgument);
  f = ThreePanelFigure();
  f.panels[1].series[0].y_err.pop_back();
  EXPECT_EQ(WriteFigure(f, TempPath("bad.svg")).code(), absl::StatusCode::kInvalidArgument);
}

TEST(WriteFigureTest, RejectsNegativeErrorBar) {
  Figure f = ThreePanelFigure();
  f.panels[0].series[0].y_err[2] = -0.001;
  EXPECT_EQ(WriteFigure(f, TempPath("negative.png")).code(), absl::StatusCode::kInvalidArgument);
}

// Horizontal error bars: checked as the vertical ones, and drawn (they
// widen the x range, so a bar's ends move the frame's content).
TEST(WriteFigureTest, XErrorBarsMarkersAndDashes) {
  Figure f = ThreePanelFigure();
  f.panels[0].series[0].x_err = {0.05, 0.05, 0.05, 0.05};  // one short
  EXPECT_EQ(WriteFigure(f, TempPath("xerr.png")).code(), absl::StatusCode::kInvalidArgument);
  f.panels[0].series[0].x_err = {0.05, 0.05, -0.05, 0.05, 0.05};
  EXPECT_EQ(WriteFigure(f, TempPath("xerr.png")).code(), absl::StatusCode::kInvalidArgument);
  f.panels[0].series[0].x_err = {0.05, 0.05, 0.05, 0.05, 0.5};
  f.panels[0].series[0].marker = Marker::kSquare;
  f.panels[0].series[1].marker = Marker::kDiamond;
  f.panels[0].series[1].dashed = true;
  f.panels[1].series[0].marker = Marker::kNone;
  ASSERT_TRUE(WriteFigure(f, TempPath("xerr.png")).ok());
  const PixelCounts with_bars = CountPixels(TempPath("xerr.png"));
  EXPECT_GT(with_bars.first_series, 0);
  EXPECT_GT(with_bars.second_series, 0);
  f.panels[0].series[0].x_err.clear();
  ASSERT_TRUE(WriteFigure(f, TempPath("no_xerr.png")).ok());
  EXPECT_NE(ReadFile(TempPath("xerr.png")), ReadFile(TempPath("no_xerr.png")));
}

TEST(WriteFigureTest, RejectsBadSizes) {
  Figure f = ThreePanelFigure();
  f.width_px = 0;
  EXPECT_EQ(WriteFigure(f, TempPath("size.png")).code(), absl::StatusCode::kInvalidArgument);
  f = ThreePanelFigure();
  f.panel_height_px = 20000;  // 3 panels exceed cairo's 32767 px
  EXPECT_EQ(WriteFigure(f, TempPath("size.png")).code(), absl::StatusCode::kInvalidArgument);
}

TEST(WriteFigureTest, UnwritablePathIsUnknown) {
  const std::string dir = TempPath("no_such_dir");
  EXPECT_EQ(WriteFigure(ThreePanelFigure(), dir + "/f.png").code(), absl::StatusCode::kUnknown);
  EXPECT_EQ(WriteFigure(ThreePanelFigure(), dir + "/f.svg").code(), absl::StatusCode::kUnknown);
}

}  // namespace
}  // namespace tapsim::report
