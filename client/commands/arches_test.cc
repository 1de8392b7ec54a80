#include "client/commands/arches.h"

#include <array>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <fstream>
#include <iterator>
#include <map>
#include <string>
#include <utility>
#include <vector>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "sim/analysis/arches.h"
#include "sim/analysis/packing_xyz.h"
#include "sim/analysis/supports.h"
#include "util/format.h"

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
            "\"in_arches\": 2, \"fraction_in_arches\": 0.5, \"size_counts\": {\"2\": 1}, "
            "\"supports\": \"geometric\"}\n");
  const std::string png = ReadText(o.picture);
  ASSERT_GE(png.size(), 8u);
  EXPECT_EQ(png.substr(0, 8), std::string("\x89PNG\r\n\x1a\n", 8));
}

// A packing as `tapsim packing` writes it (its recorded supports give one
// arch of two) opens with `tapsim arches`, which uses those supports by
// default, the width from the Lattice and no flags; the geometry alone finds
// the same arch.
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
                              "fraction_in_arches,supports\n4,4,",
                              sim::FindArches(s).arches, ",2,2,0.5,recorded\n"));
  ArchesOptions o = Options(xyz, "csv");
  o.supports = "geometric";
  ASSERT_EQ(RunArches(o, &out), 0) << out;
  EXPECT_THAT(out, HasSubstr("\n4,4,1,2,2,0.5,geometric\n"));
}

TEST(ArchesCommandTest, TableAndCsvAndSvg) {
  const std::string csv = TempPath("pair2.csv");
  WriteText(csv, kLeaningPair);
  ArchesOptions o = Options(csv);  // walls at x = 0 and max(x + r) = 5.1
  std::string out;
  ASSERT_EQ(RunArches(o, &out), 0);
  EXPECT_THAT(out, HasSubstr("supports           geometric (contact tolerance 1e-06)\n"));
  EXPECT_THAT(out, HasSubstr("arches             1\n"));
  EXPECT_THAT(out, HasSubstr("in arches          2 (50.00%)\n"));
  EXPECT_THAT(out, HasSubstr("     2      1\n"));
  o.format = "csv";
  o.picture = TempPath("pair.svg");
  ASSERT_EQ(RunArches(o, &out), 0);
  EXPECT_EQ(out,
            "particles,stable,arches,mean_arch_size,in_arches,fraction_in_arches,supports\n"
            "4,4,1,2,2,0.5,geometric\n");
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
  EXPECT_THAT(out, HasSubstr("\n1,1,0,,0,0,geometric\n"));
  EXPECT_THAT(ReadText(o.picture), HasSubstr("<svg"));
}

// kLeaningPair with a small disk M on the floor under the pair, touching both
// leaners below their mutual contact (r = 121/320 makes |U1 - M| = 0.5 + r).
// Rows: L1, L2, U1, U2, M; walls at 0 and 10. The geometric rule rests U1 on
// L1 and M and U2 on M and L2 (the lowest contact either side): no arch. The
// recorded history has the pair leaning on each other (M came in later): one
// arch of two.
sim::Bed PairOverSmallDisk() {
  sim::Bed bed;
  bed.container = sim::Container{.dim = 2, .width = 10, .boundary = sim::Boundary::kWalls};
  for (auto [x, z] : {std::pair{2.0, 0.5}, {4.6, 0.5}, {2.8, 1.1}, {3.8, 1.1}}) {
    bed.pos.emplace_back(x, 0, z);
    bed.radius.push_back(0.5);
  }
  bed.pos.emplace_back(3.3, 0, 121.0 / 320);
  bed.radius.push_back(121.0 / 320);
  return bed;
}

sim::Supports PairOverSmallDiskHistory() {
  sim::Supports s = sim::Supports::Unsupported(5, 2);
  s.SetFloor(0);
  s.SetFloor(1);
  s.SetFloor(4);
  s.of[2] = {0, 3, sim::kNone};
  s.of[3] = {2, 1, sim::kNone};
  return s;
}

std::string WritePairOverSmallDisk(const std::string& name, bool with_supports) {
  const sim::Supports s = PairOverSmallDiskHistory();
  const std::string xyz = TempPath(name);
  WriteText(xyz, sim::FormatExtendedXyz(PairOverSmallDisk(), with_supports ? &s : nullptr,
                                        "point=0 model=B"));
  return xyz;
}

TEST(ArchesCommandTest, PairOverSmallDiskPremise) {
  absl::StatusOr<sim::Supports> g = sim::GeometricSupports(PairOverSmallDisk());
  ASSERT_TRUE(g.ok()) << g.status();
  EXPECT_EQ(g->of[2], (std::array<int, 3>{0, 4, sim::kNone}));
  EXPECT_EQ(g->of[3], (std::array<int, 3>{4, 1, sim::kNone}));
  EXPECT_EQ(sim::FindArches(*g).arches, 0);
  EXPECT_EQ(sim::FindArches(PairOverSmallDiskHistory()).arches, 1);
}

constexpr char kCsvHeader[] =
    "particles,stable,arches,mean_arch_size,in_arches,fraction_in_arches,supports\n";

TEST(ArchesCommandTest, RecordedSupportsByDefaultGeometricOnRequest) {
  const std::string xyz = WritePairOverSmallDisk("small.xyz", true);
  std::string out;
  ASSERT_EQ(RunArches(Options(xyz, "csv"), &out), 0) << out;
  EXPECT_EQ(out, absl::StrCat(kCsvHeader, "5,5,1,2,2,0.4,recorded\n"));
  ArchesOptions o = Options(xyz, "csv");
  o.supports = "recorded";
  ASSERT_EQ(RunArches(o, &out), 0) << out;
  EXPECT_EQ(out, absl::StrCat(kCsvHeader, "5,5,1,2,2,0.4,recorded\n"));
  o.supports = "geometric";
  ASSERT_EQ(RunArches(o, &out), 0) << out;
  EXPECT_EQ(out, absl::StrCat(kCsvHeader, "5,5,0,,0,0,geometric\n"));
  o = Options(xyz);
  ASSERT_EQ(RunArches(o, &out), 0) << out;
  EXPECT_THAT(out, HasSubstr("supports           recorded (the file's support columns)\n"));
  EXPECT_THAT(out, HasSubstr("arches             1\n"));
}

TEST(ArchesCommandTest, BothPrintsEachAnalysis) {
  const std::string xyz = WritePairOverSmallDisk("both.xyz", true);
  ArchesOptions o = Options(xyz, "csv");
  o.supports = "both";
  std::string out;
  ASSERT_EQ(RunArches(o, &out), 0) << out;
  EXPECT_EQ(out, absl::StrCat(kCsvHeader, "5,5,1,2,2,0.4,recorded\n5,5,0,,0,0,geometric\n"));
  o.format = "json";
  ASSERT_EQ(RunArches(o, &out), 0) << out;
  EXPECT_EQ(out,
            "[{\"particles\": 5, \"stable\": 5, \"arches\": 1, \"mean_arch_size\": 2, "
            "\"in_arches\": 2, \"fraction_in_arches\": 0.4, \"size_counts\": {\"2\": 1}, "
            "\"supports\": \"recorded\"},\n"
            " {\"particles\": 5, \"stable\": 5, \"arches\": 0, \"mean_arch_size\": null, "
            "\"in_arches\": 0, \"fraction_in_arches\": 0, \"size_counts\": {}, "
            "\"supports\": \"geometric\"}]\n");
  o.format = "table";
  o.picture = TempPath("both.png");
  ASSERT_EQ(RunArches(o, &out), 0) << out;
  EXPECT_EQ(out,
            "supports           recorded      geometric\n"
            "particles          5             5\n"
            "stable particles   5             5\n"
            "arches             1             0\n"
            "mean arch size     2             - (no arch)\n"
            "in arches          2 (40.00%)    0 (0.00%)\n"
            "\n"
            "  size  recorded  geometric\n"
            "     2         1          0\n");
  // The picture draws the recorded supports, as --supports recorded does.
  ArchesOptions recorded = o;
  recorded.supports = "recorded";
  recorded.picture = TempPath("recorded.png");
  ASSERT_EQ(RunArches(recorded, &out), 0) << out;
  const std::string png = ReadText(o.picture);
  ASSERT_GE(png.size(), 8u);
  EXPECT_EQ(png, ReadText(recorded.picture));
}

TEST(ArchesCommandTest, FileWithoutSupportColumnsIsGeometric) {
  const std::string xyz = WritePairOverSmallDisk("bare.xyz", false);
  std::string out;
  ASSERT_EQ(RunArches(Options(xyz, "csv"), &out), 0) << out;
  EXPECT_EQ(out, absl::StrCat(kCsvHeader, "5,5,0,,0,0,geometric\n"));
  for (const char* mode : {"recorded", "both"}) {
    ArchesOptions o = Options(xyz, "csv");
    o.supports = mode;
    EXPECT_EQ(RunArches(o, &out), 2) << mode;
    EXPECT_TRUE(out.empty()) << mode;
  }
}

// A 3D record cannot serve the 2D projection --dim 2 makes of its packing.
TEST(ArchesCommandTest, ProjectedThreeDimensionalRecordIsNotUsed) {
  sim::Bed bed;
  bed.container = sim::Container{.dim = 3, .width = 4, .depth = 4,
                                 .boundary = sim::Boundary::kPeriodic};
  bed.pos = {sim::Vec3(1, 1, 0.5)};
  bed.radius = {0.5};
  sim::Supports s = sim::Supports::Unsupported(1, 3);
  s.SetFloor(0);
  const std::string xyz = TempPath("3d.xyz");
  WriteText(xyz, sim::FormatExtendedXyz(bed, &s, ""));
  std::string out;
  ASSERT_EQ(RunArches(Options(xyz, "csv"), &out), 0) << out;
  EXPECT_THAT(out, HasSubstr("\n1,1,0,,0,0,recorded\n"));
  ArchesOptions o = Options(xyz, "csv");
  o.container.dim = 2;
  ASSERT_EQ(RunArches(o, &out), 0) << out;
  EXPECT_THAT(out, HasSubstr("\n1,1,0,,0,0,geometric\n"));
  o.supports = "recorded";
  EXPECT_EQ(RunArches(o, &out), 2);
}

// Two disks on the floor, the second line's supports replaced by `ids`.
std::string TwoDisks(const std::string& ids) {
  return "2\nLattice=\"10 0 0 0 1 0 0 0 1\" "
         "Properties=species:S:1:pos:R:3:radius:R:1:arch:I:1:support1:I:1:support2:I:1 "
         "pbc=\"F F F\"\nP 1 0 0.5 0.5 -1 -2 -2\nP 2 0 0.5 0.5 -1 " +
         ids + "\n";
}

TEST(ArchesCommandTest, BadRecordedSupportsAreRefused) {
  const std::string xyz = TempPath("bad-supports.xyz");
  std::string out;
  // Malformed ids: the file is bad input.
  for (const char* ids : {"2 -2", "1 0", "-5 0", "0 x"}) {
    WriteText(xyz, TwoDisks(ids));
    EXPECT_EQ(RunArches(Options(xyz), &out), 2) << ids;
    EXPECT_TRUE(out.empty()) << ids;
  }
  // Ids each fine, the record not: a body twice, the floor in one slot.
  for (const char* ids : {"0 0", "-2 0"}) {
    WriteText(xyz, TwoDisks(ids));
    EXPECT_EQ(RunArches(Options(xyz), &out), 1) << ids;
    EXPECT_TRUE(out.empty()) << ids;
    ArchesOptions o = Options(xyz);
    o.supports = "geometric";  // the record is not read
    EXPECT_EQ(RunArches(o, &out), 0) << ids;
  }
  WriteText(xyz, TwoDisks("-2 -2"));
  EXPECT_EQ(RunArches(Options(xyz), &out), 0);
}

// What FormatExtendedXyz writes, `tapsim arches` reads back: the arches of
// the recorded supports, exactly. A floor row, then chains of 2, 3, 2 and 4
// particles each leaning on its neighbours and ending on floor disks (one
// arch each), a particle on two floor disks, one on the left wall and a floor
// disk, one on two arch members (in no arch) and one left unstable.
TEST(ArchesCommandTest, RecordedRoundTripGivesFindArchesOfTheRecord) {
  sim::Bed bed;
  bed.container = sim::Container{.dim = 2, .width = 30, .boundary = sim::Boundary::kWalls};
  std::vector<std::array<int, 3>> of;
  auto add = [&](double x, double z, std::array<int, 3> supports) {
    bed.pos.emplace_back(x, 0, z);
    bed.radius.push_back(0.5);
    of.push_back(supports);
    return static_cast<int>(of.size()) - 1;
  };
  for (int i = 0; i < 14; ++i) add(1 + 2 * i, 0.5, {sim::kFloor, sim::kFloor, sim::kNone});
  int floor_disk = 0;
  for (int k : {2, 3, 2, 4}) {
    const int first = static_cast<int>(of.size());
    for (int m = 0; m < k; ++m) {
      const int left = m == 0 ? floor_disk : first + m - 1;
      const int right = m == k - 1 ? floor_disk + 1 : first + m + 1;
      add(1.5 + 2 * floor_disk + m * 0.3, 1.4 + 0.1 * m, {left, right, sim::kNone});
    }
    floor_disk += 2;
  }
  add(22, 1.4, {10, 11, sim::kNone});
  add(0.5, 1.5, {sim::kLeftWall, 0, sim::kNone});
  add(3, 2.4, {14, 15, sim::kNone});
  add(26, 1.4, {12, sim::kNone, sim::kNone});
  sim::Supports s{.dim = 2, .of = of};
  ASSERT_TRUE(sim::ValidateSupports(s).ok()) << sim::ValidateSupports(s);
  const sim::ArchStats want = sim::FindArches(s);
  ASSERT_EQ(want.arches, 4);
  EXPECT_EQ(want.size_counts, (std::map<int, int64_t>{{2, 2}, {3, 1}, {4, 1}}));

  const std::string xyz = TempPath("round-trip.xyz");
  WriteText(xyz, sim::FormatExtendedXyz(bed, &s, "point=1 model=B"));
  ArchesOptions o = Options(xyz, "csv");
  o.supports = "recorded";
  // The chains are a schematic of who rests on whom, 0.3 d apart: they
  // overlap by design, and only the recorded supports are read.
  o.max_overlap = 1;
  std::string out;
  ASSERT_EQ(RunArches(o, &out), 0) << out;
  EXPECT_EQ(out, absl::StrCat(kCsvHeader, s.size(), ",", s.size() - 1, ",", want.arches, ",",
                              ShortestDouble(want.mean_arch_size), ",", want.particles_in_arches,
                              ",", ShortestDouble(want.fraction_in_arches()), ",recorded\n"));
  o.format = "json";
  ASSERT_EQ(RunArches(o, &out), 0) << out;
  EXPECT_THAT(out, HasSubstr("\"size_counts\": {\"2\": 2, \"3\": 1, \"4\": 1}"));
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
  o = Options(ok);
  o.supports = "history";
  EXPECT_EQ(RunArches(o, &out), 2);
  EXPECT_TRUE(out.empty());
}

}  // namespace
}  // namespace tapsim::client

namespace tapsim::client {
namespace {

// Issue 15: a packing of particles piled on each other is refused, naming
// both lines, before any analysis (10,000 coincident disks ran the analysis
// past 30 s at 4.3 GB).
TEST(ArchesCommandTest, OverlapDeeperThanTheLimitIsRefusedNamingBothLines) {
  const std::string csv = TempPath("overlap.csv");
  WriteText(csv, "x,z,r\n0.5,0.5,0.5\n# a comment line\n1.2,0.5,0.5\n");  // 0.3 d deep
  std::string out;
  ::testing::internal::CaptureStderr();
  EXPECT_EQ(RunArches(Options(csv), &out), 2);
  const std::string err = ::testing::internal::GetCapturedStderr();
  EXPECT_TRUE(out.empty());
  EXPECT_THAT(err, HasSubstr(csv + ":2: the particle overlaps the one on line 4 by 0.3 d"));
  EXPECT_THAT(err, HasSubstr("--max-overlap is 5%"));
  ArchesOptions o = Options(csv);
  o.max_overlap = 0.5;
  EXPECT_EQ(RunArches(o, &out), 0);
  EXPECT_THAT(out, HasSubstr("particles"));
}

TEST(ArchesCommandTest, TenThousandCoincidentDisksAreRefused) {
  std::string text = "x,z,r\n";
  for (int i = 0; i < 10000; ++i) text += "1,0.5,0.5\n";
  const std::string csv = TempPath("coincident.csv");
  WriteText(csv, text);
  std::string out;
  ::testing::internal::CaptureStderr();
  EXPECT_EQ(RunArches(Options(csv), &out), 2);
  EXPECT_THAT(::testing::internal::GetCapturedStderr(),
              HasSubstr(csv + ":2: the particle overlaps the one on line 3 by 1 d"));
}

TEST(ArchesCommandTest, CoordinateBeyondTheBoundIsRefusedWithItsLine) {
  const std::string csv = TempPath("far.csv");
  WriteText(csv, "x,z,r\n0.5,0.5,0.5\n1e300,0.5,0.5\n");
  std::string out;
  ::testing::internal::CaptureStderr();
  EXPECT_EQ(RunArches(Options(csv), &out), 2);
  EXPECT_THAT(::testing::internal::GetCapturedStderr(),
              HasSubstr(csv + ":3: a coordinate is beyond"));
}

TEST(ArchesCommandTest, MaxOverlapMustBeAFiniteFractionAtLeastZero) {
  const std::string csv = TempPath("pair-flag.csv");
  WriteText(csv, kLeaningPair);
  std::string out;
  for (double bad : {-0.1, std::nan("")}) {
    ArchesOptions o = Options(csv);
    o.max_overlap = bad;
    EXPECT_EQ(RunArches(o, &out), 2) << bad;
  }
}

// Issue 18's wedge diagnostic: the level pair of the leaning disks stays an
// arch at every cut; a wedge (a mutual contact 0.35 d above the lower disk's
// centre) is dropped at 0.3. Rows come after the full count, named by their
// height.
TEST(ArchesCommandTest, LinkCutsReportEachHeightAfterTheFullCount) {
  const std::string level = TempPath("level.csv");
  WriteText(level, "x,z,r\n2,0.5,0.5\n4.6,0.5,0.5\n2.8,1.1,0.5\n3.8,1.1,0.5\n");
  ArchesOptions o = Options(level, "csv");
  o.container.width = 10;
  o.link_cuts = {0, 0.3};
  std::string out;
  ASSERT_EQ(RunArches(o, &out), 0);
  EXPECT_EQ(out,
            "particles,stable,arches,mean_arch_size,in_arches,fraction_in_arches,supports\n"
            "4,4,1,2,2,0.5,geometric\n4,4,1,2,2,0.5,geometric-h0\n4,4,1,2,2,0.5,geometric-h0.3\n");

  // Recorded supports: disk 1 rests on the floor disk 0 and on disk 2, whose
  // centre is 0.7 d above its own (contact 0.35 d up); disk 2 rests on 1 and
  // on the floor disk 3. Mutual 1-2: a wedge.
  const double dx = std::sqrt(1 - 0.7 * 0.7);
  const std::string wedge = TempPath("wedge.xyz");
  WriteText(wedge,
            absl::StrCat("4\nProperties=species:S:1:pos:R:3:radius:R:1:arch:I:1:support1:I:1:"
                         "support2:I:1\n",
                         "P 2 0 0.5 0.5 -1 -2 -2\n", "P 2 0 1.5 0.5 -1 0 2\n",
                         absl::StrFormat("P %.17g 0 2.2 0.5 -1 1 3\n", 2 + dx),
                         absl::StrFormat("P %.17g 0 1.6 0.5 -1 -2 -2\n", 2 + dx + 0.8)));
  ArchesOptions w = Options(wedge, "csv");
  w.container.width = 10;
  w.link_cuts = {0.3, 0.4};
  ASSERT_EQ(RunArches(w, &out), 0);
  EXPECT_THAT(out, HasSubstr(",1,2,2,0.5,recorded\n"));
  EXPECT_THAT(out, HasSubstr(",0,,0,0,recorded-h0.3\n"));
  EXPECT_THAT(out, HasSubstr(",1,2,2,0.5,recorded-h0.4\n"));

  o.link_cuts = {-0.1};
  ::testing::internal::CaptureStderr();
  EXPECT_EQ(RunArches(o, &out), 2);
  EXPECT_THAT(::testing::internal::GetCapturedStderr(),
              HasSubstr("--link-cut: want finite heights >= 0"));
}

}  // namespace
}  // namespace tapsim::client
