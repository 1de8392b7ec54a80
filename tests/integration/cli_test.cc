// The real `tapsim` binary, as a user's script runs it.
#include <algorithm>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "absl/strings/match.h"
#include "absl/strings/str_split.h"
#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "tests/testing/subprocess.h"

namespace tapsim {
namespace {

using ::testing::HasSubstr;
using ::testing::Not;
using testing::ProcessResult;
using testing::RunProcess;
using ::testing::StartsWith;

ProcessResult Tapsim(std::vector<std::string> args) {
  args.insert(args.begin(), TAPSIM_BINARY);
  return RunProcess(args);
}

// A sweep small enough for CI: 40 disks, two points, a few taps, on a
// database that keeps nothing (so every call really runs).
std::vector<std::string> Tiny(std::vector<std::string> extra) {
  std::vector<std::string> args = {"run",     "--particles",   "40", "--width",   "5",
                                   "--eps",   "0.5,2",         "--equilibrate", "1",
                                   "--average", "3",           "--seed",  "3", "--db", ":memory:"};
  args.insert(args.end(), extra.begin(), extra.end());
  return args;
}

TEST(CliTest, HelpExplainsTheOptions) {
  const ProcessResult top = Tapsim({"--help"});
  EXPECT_EQ(top.exit_code, 0);
  EXPECT_THAT(top.out, HasSubstr("run"));
  const ProcessResult run = Tapsim({"run", "--help"});
  EXPECT_EQ(run.exit_code, 0);
  for (const char* option : {"--preset", "--particles", "--width", "--eps", "--expansion",
                             "--equilibrate", "--average", "--every", "--seed", "--protocol",
                             "--param", "--format", "--plot", "--workers", "step_xy", "paper-C2"}) {
    EXPECT_THAT(run.out, HasSubstr(option));
  }
}

// A preset's every is no secret: --help says it, and the run's first line.
TEST(CliTest, PresetsEveryIsShownInHelpAndTheSpecEcho) {
  EXPECT_THAT(Tapsim({"run", "--help"}).out, HasSubstr("paper-B 10"));
  const ProcessResult r = Tapsim({"run", "--particles", "8", "--eps", "1", "--equilibrate", "1",
                                  "--average", "4", "--every", "2", "--db", ":memory:"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_THAT(r.err, HasSubstr("1 point x (1 + 4) taps, measured every 2 (2 a point)"));
  // Two measured taps: no error bar, said so, never "+- 0.00000".
  EXPECT_THAT(r.out, HasSubstr("+- n/a"));
  EXPECT_THAT(r.out, Not(HasSubstr("+- 0.00000")));
  EXPECT_THAT(r.err, HasSubstr("warning: point 0: phi rests on as few as 2 measured taps"));
  // On a terminal or not, the table comes once.
  EXPECT_EQ(std::count(r.out.begin(), r.out.end(), '\n'), 2) << r.out;
}

TEST(CliTest, HelpNamesThePackingCommandAndOption) {
  EXPECT_THAT(Tapsim({"--help"}).out, HasSubstr("packing"));
  const ProcessResult packing = Tapsim({"packing", "--help"});
  EXPECT_EQ(packing.exit_code, 0);
  for (const char* option : {"--point", "--dir", "-o", "extended XYZ", "OVITO", "-2 floor"}) {
    EXPECT_THAT(packing.out, HasSubstr(option));
  }
  EXPECT_THAT(Tapsim({"run", "--help"}).out, HasSubstr("--packings"));
}

// `tapsim run --packings DIR` leaves one extended XYZ file per point, each
// opening with `tapsim arches`.
TEST(CliTest, RunWritesEachPointsPackingForArches) {
  const testing::ScopedTempDir temp("cli_packings");
  const std::string& dir = temp.path();
  const ProcessResult run = Tapsim(Tiny({"--packings", dir, "--format", "csv"}));
  ASSERT_EQ(run.exit_code, 0) << run.err;
  EXPECT_THAT(run.err, HasSubstr("wrote 2 packings into " + dir));
  for (const char* name : {"/point-0.xyz", "/point-1.xyz"}) {
    std::ifstream in(dir + name);
    std::string first;
    std::getline(in, first);
    EXPECT_EQ(first, "40") << name;
    const ProcessResult arches = Tapsim({"arches", dir + name});
    EXPECT_EQ(arches.exit_code, 0) << arches.err;
    EXPECT_THAT(arches.out, HasSubstr("particles          40"));
    EXPECT_THAT(arches.out, HasSubstr("supports           geometric"));  // model C records none
    const ProcessResult recorded = Tapsim({"arches", dir + name, "--supports", "recorded"});
    EXPECT_EQ(recorded.exit_code, 2) << recorded.err;
    EXPECT_THAT(recorded.err, HasSubstr("records no supports"));
  }
}

// Model B records supports: its packings' arches come from them by default,
// and --supports both prints the geometric analysis beside them.
TEST(CliTest, ArchesOfAModelBPackingUseItsRecordedSupports) {
  const testing::ScopedTempDir temp("cli_packings_b");
  const std::string& dir = temp.path();
  const ProcessResult run = Tapsim(
      Tiny({"--model", "B", "--packings", dir, "--samples", "--format", "csv", "--quiet"}));
  ASSERT_EQ(run.exit_code, 0) << run.err;
  // The packing is the bed of the point's last tap, and its recorded
  // supports give that tap's arches: the last sample row of point 0.
  std::string last_of_point0;
  for (absl::string_view row : absl::StrSplit(run.out, '\n', absl::SkipEmpty())) {
    if (absl::StartsWith(row, "0,")) last_of_point0 = std::string(row);
  }
  const std::vector<std::string> sample = absl::StrSplit(last_of_point0, ',');
  ASSERT_GE(sample.size(), 11u) << run.out;  // point,tap,...,arches (9th),...
  EXPECT_THAT(Tapsim({"arches", "--help"}).out, HasSubstr("--supports"));
  const std::string xyz = dir + "/point-0.xyz";
  EXPECT_THAT(Tapsim({"arches", xyz}).out, HasSubstr("supports           recorded"));
  const ProcessResult both = Tapsim({"arches", xyz, "--supports", "both", "--format", "csv"});
  ASSERT_EQ(both.exit_code, 0) << both.err;
  const std::vector<std::string> rows = absl::StrSplit(both.out, '\n', absl::SkipEmpty());
  ASSERT_EQ(rows.size(), 3u) << both.out;
  EXPECT_THAT(rows[0], StartsWith("particles,stable,arches,"));
  EXPECT_THAT(rows[1], StartsWith("40,"));
  EXPECT_THAT(rows[1], ::testing::EndsWith(",recorded"));
  EXPECT_THAT(rows[2], ::testing::EndsWith(",geometric"));
  const std::vector<std::string> recorded = absl::StrSplit(rows[1], ',');
  EXPECT_EQ(recorded[2], sample[8]) << "arches of the packing against the last sample: " << last_of_point0;
}

// Model D through the embedded server: Gamma set, epsilon measured per tap
// from the rise of the centre of mass, arches from the contact history.
TEST(CliTest, ModelDRunsAndReportsTheMeasuredEpsilon) {
  const ProcessResult r = Tapsim({"run", "--model", "D", "--particles", "20", "--width", "5",
                                  "--gamma", "5", "--equilibrate", "0", "--average", "8",
                                  "--db", ":memory:", "--format", "csv", "--quiet"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const std::vector<std::string> rows = absl::StrSplit(r.out, '\n', absl::SkipEmpty());
  ASSERT_EQ(rows.size(), 2u) << r.out;
  const std::vector<std::string> f = absl::StrSplit(rows[1], ',');
  EXPECT_GT(std::stod(f[1]), 0) << rows[1];  // epsilon, measured
  EXPECT_GT(std::stod(f[2]), 0) << rows[1];  // and its error (8 taps: the fewest that carry one)
  EXPECT_EQ(f[4], "5") << rows[1];           // gamma as set
  const ProcessResult table = Tapsim({"run", "--model", "D", "--particles", "20", "--width", "5",
                                      "--gamma", "5", "--equilibrate", "0", "--average", "1",
                                      "--db", ":memory:", "--quiet"});
  ASSERT_EQ(table.exit_code, 0) << table.err;
  EXPECT_THAT(table.out, HasSubstr("epsilon (measured)"));
  EXPECT_THAT(table.out, HasSubstr(" +- n/a"));  // one tap: no error bar, not +- 0
}

TEST(CliTest, BadInputExitsTwoAndNamesTheOption) {
  struct Case {
    std::vector<std::string> args;
    std::string option;
  } cases[] = {
      {{"run", "--particles", "0"}, "--particles"},
      {{"run", "--particles", "-4"}, "--particles"},
      {{"run", "--particles", "many"}, "--particles"},
      {{"run", "--width", "0.4"}, "--width"},
      {{"run", "--expansion", "1"}, "--expansion"},
      {{"run", "--expansion", "0.9,2"}, "--expansion"},
      {{"run", "--preset", "paper-Q"}, "--preset"},
      {{"run", "--eps", "0.1:x:0.1"}, "--eps"},
      {{"run", "--average", "2.5"}, "--average"},
      {{"run", "--param", "window=0"}, "--param window"},
      {{"run", "--format", "xml"}, "--format"},
      {{"run", "--plot", "phi.jpg"}, "--plot"},
      // Issue 21: an --average the preset's every (10) leaves one tap of;
      // paths that cannot be written, found before anything runs.
      {{"run", "--preset", "paper-B", "--average", "15"}, "--average"},
      {{"run", "--particles", "8", "--average", "8", "--eps", "1", "--db", ":memory:", "--plot",
        "/no/such/dir/phi.png"},
       "--plot"},
      {{"run", "--particles", "8", "--average", "8", "--eps", "1", "--db", ":memory:", "--out",
        "/no/such/dir/phi.csv"},
       "--out"},
      {{"run", "--particles", "8", "--average", "8", "--eps", "1", "--db", ":memory:", "--plot",
        "phi.pdf", "--plot-size", "12x7"},
       "--plot-size"},
      {{"run", "--particles", "8", "--average", "8", "--eps", "1", "--db", ":memory:", "--plot",
        "phi.png", "--plot-dpi", "5"},
       "--plot-dpi"},
      {{"run", "--no-such-option"}, "--no-such-option"},
      {{"run", "--particles"}, "--particles"},
  };
  for (const Case& c : cases) {
    const ProcessResult r = Tapsim(c.args);
    EXPECT_EQ(r.exit_code, 2) << c.option << ": " << r.err;
    EXPECT_THAT(r.err, HasSubstr(c.option));
    // One line of error (plus the hint for parse errors), nothing on stdout.
    EXPECT_LE(std::count(r.err.begin(), r.err.end(), '\n'), 2) << r.err;
    EXPECT_EQ(r.out, "");
  }
}

TEST(CliTest, CsvHasTheContractHeaderAndOneRowPerPoint) {
  const ProcessResult r = Tapsim(Tiny({"--format", "csv", "--quiet"}));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  std::vector<std::string> lines = absl::StrSplit(r.out, '\n', absl::SkipEmpty());
  ASSERT_EQ(lines.size(), 3u);
  EXPECT_THAT(lines[0],
              StartsWith("point,epsilon,epsilon_err,expansion,gamma,phi,phi_err,phi_half,"
                         "phi_half_err,arches,arches_err,mean_arch_size,mean_arch_size_err,"
                         "in_arches,samples"));
  EXPECT_THAT(lines[1], StartsWith("0,0.5,0,1.25,,0."));
  EXPECT_THAT(lines[2], StartsWith("1,2,0,5,,0."));
  EXPECT_EQ(r.err, "");
}

TEST(CliTest, SameSeedSameBytesWhateverTheWorkers) {
  const ProcessResult one = Tapsim(Tiny({"--format", "csv", "--samples", "--workers", "1", "-q"}));
  const ProcessResult two = Tapsim(Tiny({"--format", "csv", "--samples", "--workers", "2", "-q"}));
  ASSERT_EQ(one.exit_code, 0) << one.err;
  ASSERT_EQ(two.exit_code, 0) << two.err;
  EXPECT_EQ(one.out, two.out);
  EXPECT_THAT(one.out,
              StartsWith("point,tap,epsilon,expansion,phi,phi_half,bed_height,cm_height,arches,"
                         "mean_arch_size,in_arches"));
  std::vector<std::string> lines = absl::StrSplit(one.out, '\n', absl::SkipEmpty());
  EXPECT_EQ(lines.size(), 1u + 2 * 3);
  const ProcessResult other = Tapsim(Tiny({"--format", "csv", "--samples", "--seed", "4", "-q"}));
  EXPECT_NE(one.out, other.out);
}

TEST(CliTest, TableJsonAndPlotFiles) {
  const testing::ScopedTempDir temp("cli");
  const std::string& dir = temp.path();
  const std::string json = dir + "/results.json", png = dir + "/phi.png", svg = dir + "/phi.svg";
  const ProcessResult r = Tapsim(Tiny({"--format", "json", "--out", json, "--plot", png}));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_THAT(r.out, HasSubstr("phi_half"));  // the table still goes to stdout
  EXPECT_THAT(r.out, HasSubstr(" +- "));
  // Not a terminal: plain lines of the watch, ending with the run's state.
  EXPECT_THAT(r.err, HasSubstr("runs/1: SUCCEEDED"));
  const std::string text = testing::ReadFileOrEmpty(json);
  EXPECT_THAT(text, StartsWith("{\"spec\":{\"model\":\"C\""));
  EXPECT_THAT(text, HasSubstr("\"points\":[{\"point\":0,"));
  EXPECT_EQ(testing::ReadFileOrEmpty(png).substr(1, 3), "PNG");
  const ProcessResult s = Tapsim(Tiny({"-q", "--plot", svg}));
  ASSERT_EQ(s.exit_code, 0) << s.err;
  EXPECT_THAT(testing::ReadFileOrEmpty(svg), HasSubstr("<svg"));
  // A PDF of a chosen size, and a sharper PNG (issue 21).
  const std::string pdf = dir + "/phi.pdf", big = dir + "/big.png";
  ASSERT_EQ(Tapsim(Tiny({"-q", "--plot", pdf, "--plot-size", "1200x700"})).exit_code, 0);
  EXPECT_THAT(testing::ReadFileOrEmpty(pdf), StartsWith("%PDF-"));
  EXPECT_THAT(testing::ReadFileOrEmpty(pdf), HasSubstr("/MediaBox [ 0 0 900 525 ]"));
  ASSERT_EQ(Tapsim(Tiny({"-q", "--plot", big, "--plot-size", "1000x500", "--plot-dpi", "192"}))
                .exit_code,
            0);
  const std::string bytes = testing::ReadFileOrEmpty(big);
  ASSERT_GE(bytes.size(), 24u);
  EXPECT_EQ(static_cast<unsigned char>(bytes[18]) * 256 + static_cast<unsigned char>(bytes[19]),
            2000);  // IHDR width: 1000 px at 192 dpi
}

// A spec file (protobuf JSON) gives the same run as the same spec in flags.
TEST(CliTest, SpecFileRunsLikeTheFlags) {
  const testing::ScopedTempDir temp("spec");
  const std::string& dir = temp.path();
  const std::string path = dir + "/tiny.json";
  std::ofstream(path) << R"({"model": "C", "dim": 2, "particles": 40, "width": 5, "depth": 0,
      "boundary": "WALLS", "intensityKind": "EPSILON", "intensities": [0.5, 2],
      "equilibrate": 1, "average": 3, "every": 1, "seed": "3", "protocol": "INDEPENDENT"})";
  const ProcessResult from_file = Tapsim({"run", "--spec", path, "--format", "csv", "-q", "--db", ":memory:"});
  const ProcessResult from_flags = Tapsim(Tiny({"--format", "csv", "-q"}));
  ASSERT_EQ(from_file.exit_code, 0) << from_file.err;
  EXPECT_EQ(from_file.out, from_flags.out);
  std::ofstream(dir + "/bad.json") << R"({"model": "C", "particles": "many"})";
  const ProcessResult bad = Tapsim({"run", "--spec", dir + "/bad.json", "-q"});
  EXPECT_EQ(bad.exit_code, 2);
  EXPECT_THAT(bad.err, HasSubstr("--spec: "));
  EXPECT_THAT(bad.err, HasSubstr("particles"));
}

// The database keeps the run: the same spec again is shown, not rerun;
// --force runs it anew, with the same bytes.
TEST(CliTest, RunKeepsItsRunsInTheDatabase) {
  const testing::ScopedTempDir temp("rundb");
  const std::string& dir = temp.path();
  const std::string db = dir + "/lab.db";
  std::vector<std::string> base = {"run",       "--particles",   "40", "--width",   "5",
                                   "--eps",     "0.5,2",         "--equilibrate", "1",
                                   "--average", "3",             "--seed",  "3", "--db", db,
                                   "--format", "csv", "--samples"};
  const ProcessResult first = Tapsim(base);
  ASSERT_EQ(first.exit_code, 0) << first.err;
  EXPECT_TRUE(std::filesystem::exists(db));
  const ProcessResult again = Tapsim(base);
  ASSERT_EQ(again.exit_code, 0) << again.err;
  EXPECT_THAT(again.err, HasSubstr("runs/1 in " + db + " already has this spec (SUCCEEDED)"));
  EXPECT_EQ(again.out, first.out);
  base.push_back("--force");
  const ProcessResult forced = Tapsim(base);
  ASSERT_EQ(forced.exit_code, 0) << forced.err;
  EXPECT_THAT(forced.err, HasSubstr("runs/2"));
  EXPECT_EQ(forced.out, first.out);
  const ProcessResult memory = Tapsim(Tiny({"--format", "csv", "--samples", "-q"}));
  ASSERT_EQ(memory.exit_code, 0) << memory.err;
  EXPECT_EQ(memory.out, first.out);
}

// Every model of the paper is available now, so the CLI can only name a
// model that does not exist; it is refused as bad input before any run.
TEST(CliTest, UnknownModelIsRefusedAsBadInput) {
  const ProcessResult r = Tapsim({"run", "--model", "E", "-q"});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_THAT(r.err, HasSubstr("'E' is not one of A, B, C, D"));
}

// The commands that talk to a server: their help, their bad input, and a
// server that is not there. (With a real server: see the server's tests.)
TEST(CliTest, ServerCommandsExplainTheirOptions) {
  const std::vector<std::pair<std::string, std::vector<std::string>>> commands = {
      {"submit",
       {"--preset", "--particles", "--eps", "--label", "--tag", "--force", "--request-id",
        "--format", "--server", "--timeout", "Example: "}},
      {"status", {"RUN", "--format", "--server", "--timeout", "Example: "}},
      {"list",
       {"--model", "--state", "--label", "--tag", "--owner", "--created-after", "--created-before",
        "--limit", "--page-token", "--format", "--server", "--timeout", "Example: "}},
      {"watch", {"RUN", "--quiet", "--server", "--timeout", "Ctrl-C", "Example: "}},
      {"results",
       {"RUN", "--samples", "--point", "--format", "--out", "--server", "--timeout", "Example: "}},
      {"plot", {"RUN", "-o,--out", ".png", ".svg", "--server", "--timeout", "Example: "}},
      {"cancel", {"RUN", "--format", "--server", "--timeout", "Example: "}},
      {"retry", {"RUN", "--format", "--server", "--timeout", "checkpoint", "Example: "}},
  };
  const ProcessResult top = Tapsim({"--help"});
  for (const auto& [command, options] : commands) {
    EXPECT_THAT(top.out, HasSubstr(command));
    const ProcessResult r = Tapsim({command, "--help"});
    EXPECT_EQ(r.exit_code, 0) << command;
    for (const std::string& option : options) {
      EXPECT_THAT(r.out, HasSubstr(option)) << command;
    }
  }
}

TEST(CliTest, ServerCommandsRefuseBadInputWithExitTwo) {
  struct Case {
    std::vector<std::string> args;
    std::string names;
  } cases[] = {
      {{"submit", "--particles", "0"}, "--particles"},
      {{"submit", "--tag", "two words"}, "--tag"},
      {{"submit", "--format", "xml"}, "--format"},
      {{"submit", "--timeout", "0"}, "--timeout"},
      {{"status"}, "RUN"},
      {{"status", "5", "--timeout", "soon"}, "--timeout"},
      {{"status", "runs/5/tasks/0"}, "RUN"},
      {{"list", "--limit", "0"}, "--limit"},
      {{"list", "--state", "DONE"}, "--state"},
      {{"list", "--model", "E"}, "--model"},
      {{"list", "--created-after", "yesterday"}, "--created-after"},
      {{"list", "--tag", "a b"}, "--tag"},
      {{"watch", "5", "--no-such-option"}, "--no-such-option"},
      {{"results", "5", "--format", "xml"}, "--format"},
      {{"results", "5", "--point", "-1"}, "--point"},
      {{"plot", "5"}, "-o"},
      {{"plot", "5", "-o", "phi.jpg"}, "-o"},
      {{"cancel", "a/b"}, "RUN"},
      {{"retry", "a/b"}, "RUN"},
      {{"retry"}, "RUN"},
  };
  for (const Case& c : cases) {
    const ProcessResult r = Tapsim(c.args);
    EXPECT_EQ(r.exit_code, 2) << c.args[0] << " " << c.names << ": " << r.err;
    EXPECT_THAT(r.err, HasSubstr(c.names)) << c.args[0];
    EXPECT_LE(std::count(r.err.begin(), r.err.end(), '\n'), 2) << r.err;
    EXPECT_EQ(r.out, "");
  }
}

TEST(CliTest, NoServerListeningExitsOneAndSaysHowToStartOne) {
  for (const std::vector<std::string>& args : {std::vector<std::string>{"status", "5"},
                                               {"watch", "5"},
                                               {"list"},
                                               {"results", "5"},
                                               {"cancel", "5"},
                                               {"retry", "5"},
                                               {"submit", "--particles", "40"}}) {
    std::vector<std::string> full = args;
    for (const char* extra : {"--server", "127.0.0.1:1", "--timeout", "3"}) full.push_back(extra);
    const auto start = std::chrono::steady_clock::now();
    const ProcessResult r = Tapsim(full);
    EXPECT_LT(std::chrono::steady_clock::now() - start, std::chrono::seconds(3)) << args[0];
    EXPECT_EQ(r.exit_code, 1) << args[0] << ": " << r.err;
    EXPECT_THAT(r.err, StartsWith("tapsim " + args[0] +
                                  ": the server at 127.0.0.1:1 is not "
                                  "reachable"));
    EXPECT_THAT(r.err, HasSubstr("tapsim-server --db FILE"));
    EXPECT_EQ(r.out, "");
  }
}

}  // namespace
}  // namespace tapsim
