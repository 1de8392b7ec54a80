#include "client/commands/arches.h"

#include <cstdio>
#include <fstream>
#include <iterator>
#include <string>
#include <utility>

#include "absl/strings/str_cat.h"
#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "sim/analysis/arches.h"
#include "sim/analysis/packing_xyz.h"

namespace tapsim::client {
namespace {

using ::testing::HasSubstr;

std::string TempPath(const std::string& name) {
  return ::testing::TempDir() + "/arches_test_" + name;
}

void WriteText(const std::string& path, const std::string& text) {
  std::ofstream(path, std::ios::binary) << text;
}

std::string ReadText(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

ArchesOptions Options(const std::string& packing, const std::string& format = "table") {
  ArchesOptions o;
  o.packing = packing;
  o.format = format;
  return o;
}

// Runs the command with its stdout captured; returns the exit status.
int RunArches(const ArchesOptions& o, std::string* out) {
  std::FILE* f = std::tmpfile();
  const int code = ArchesCommand(o, f);
  std::rewind(f);
  out->clear();
  char buf[4096];
  for (size_t n; (n = std::fread(buf, 1, sizeof buf, f)) > 0;) out->append(buf, n);
  std::fclose(f);
  return code;
}

// sim/analysis/arches_test.cc's LeaningPair: two disks U1, U2 leaning on each
// other over the gap between floor disks L1, L2, each resting on its own floor
// disk, with exact contacts U1 - L1 = (0.8, 0.6), U2 - U1 = (1, 0),
// L2 - U2 = (0.8, -0.6). Rows: L1, L2, U1, U2 (d = 1).
constexpr char kLeaningPair[] = "x,z,r\n2.0,0.5,0.5\n4.6,0.5,0.5\n2.8,1.1,0.5\n3.8,1.1,0.5\n";

TEST(ArchesCommandTest, LeaningPairIsOneArchOfTwo) {
  const std::string csv = TempPath("pair.csv");
  WriteText(csv, kLeaningPair);
  ArchesOptions o = Options(csv, "json");
  o.container.width = 10;
  o.picture = TempPath("pair.png");
  std::remove(o.picture.c_str());
  std::string out;
  ASSERT_EQ(RunArches(o, &out), 0) << out;
  EXPECT_EQ(out,
            "{\"particles\": 4, \"stable\": 4, \"arches\": 1, \"mean_arch_size\": 2, "
            "\"in_arches\": 2, \"fraction_in_arches\": 0.5, \"size_counts\": {\"2\": 1}}\n");
  const std::string png = ReadText(o.picture);
  ASSERT_GE(png.size(), 8u);
  EXPECT_EQ(png.substr(0, 8), std::string("\x89PNG\r\n\x1a\n", 8));
}

// A packing as `tapsim packing` writes it (its recorded supports give one
// arch of two) opens with `tapsim arches`, which finds that arch again from
// the geometry, the width from the Lattice and no flags.
TEST(ArchesCommandTest, ExtendedXyzWrittenByTapsimGivesTheArchesOfItsSupports) {
  sim::Bed bed;
  bed.container = sim::Container{.dim = 2, .width = 10, .boundary = sim::Boundary::kWalls};
  for (auto [x, z] : {std::pair{2.0, 0.5}, {4.6, 0.5}, {2.8, 1.1}, {3.8, 1.1}}) {
    bed.pos.emplace_back(x, 0, z);
    bed.radius.push_back(0.5);
  }
  sim::Supports s = sim::Supports::Unsupported(4, 2);
  s.SetFloor(0);
  s.SetFloor(1);
  s.of[2] = {0, 3, sim::kNone};
  s.of[3] = {2, 1, sim::kNone};
  const std::string xyz = TempPath("point-0.xyz");
  WriteText(xyz, sim::FormatExtendedXyz(bed, &s, "point=0 model=B taps=120"));
  std::string out;
  ASSERT_EQ(RunArches(Options(xyz, "csv"), &out), 0) << out;
  EXPECT_EQ(out, absl::StrCat("particles,stable,arches,mean_arch_size,in_arches,"
                              "fraction_in_arches\n4,4,",
                              sim::FindArches(s).arches, ",2,2,0.5\n"));
}

TEST(ArchesCommandTest, TableAndCsvAndSvg) {
  const std::string csv = TempPath("pair2.csv");
  WriteText(csv, kLeaningPair);
  ArchesOptions o = Options(csv);  // walls at x = 0 and max(x + r) = 5.1
  std::string out;
  ASSERT_EQ(RunArches(o, &out), 0);
  EXPECT_THAT(out, HasSubstr("arches             1\n"));
  EXPECT_THAT(out, HasSubstr("in arches          2 (50.00%)\n"));
  EXPECT_THAT(out, HasSubstr("     2      1\n"));
  o.format = "csv";
  o.picture = TempPath("pair.svg");
  ASSERT_EQ(RunArches(o, &out), 0);
  EXPECT_EQ(out,
            "particles,stable,arches,mean_arch_size,in_arches,fraction_in_arches\n"
            "4,4,1,2,2,0.5\n");
  EXPECT_THAT(ReadText(o.picture), HasSubstr("<svg"));
}

TEST(ArchesCommandTest, ThreeDimensionalPictureIsProjected) {
  const std::string xyz = TempPath("one.xyz");
  WriteText(xyz, "1\nProperties=pos:R:3:radius:R:1\n1 1 0.5 0.5\n");
  ArchesOptions o = Options(xyz, "csv");
  o.container.width = 4;
  o.container.depth = 4;
  o.picture = TempPath("one.svg");
  std::string out;
  ASSERT_EQ(RunArches(o, &out), 0);
  EXPECT_THAT(out, HasSubstr("\n1,1,0,,0,0\n"));
  EXPECT_THAT(ReadText(o.picture), HasSubstr("<svg"));
}

TEST(ArchesCommandTest, BadInputIsExitTwo) {
  const std::string bad = TempPath("bad.csv");
  WriteText(bad, "x,z,r\n1,0.5,0.5\n1,zz,0.5\n");
  std::string out;
  EXPECT_EQ(RunArches(Options(bad), &out), 2);
  EXPECT_EQ(RunArches(Options(TempPath("missing.csv")), &out), 2);
  const std::string ok = TempPath("ok.csv");
  WriteText(ok, kLeaningPair);
  EXPECT_EQ(RunArches(Options(ok, "yaml"), &out), 2);
  ArchesOptions o = Options(ok);
  o.picture = "p.jpg";
  EXPECT_EQ(RunArches(o, &out), 2);
  o = Options(ok);
  o.tolerance = -1;
  EXPECT_EQ(RunArches(o, &out), 2);
  o = Options(ok);
  o.container.boundary = "periodic";  // without --width
  EXPECT_EQ(RunArches(o, &out), 2);
  EXPECT_TRUE(out.empty());
}

}  // namespace
}  // namespace tapsim::client
