#include "client/packing_file.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <fstream>
#include <sstream>
#include <utility>

#include "absl/strings/ascii.h"
#include "absl/strings/match.h"
#include "absl/strings/numbers.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_split.h"
#include "util/format.h"
#include "util/status_macros.h"

namespace tapsim::client {
namespace {

absl::Status Bad(absl::string_view name, int line, absl::string_view what) {
  return absl::InvalidArgumentError(absl::StrCat(name, ":", line, ": ", what));
}

std::vector<absl::string_view> Lines(absl::string_view text) {
  return absl::StrSplit(text, '\n');  // a trailing \r goes with the whitespace
}

bool Skipped(absl::string_view line) {
  line = absl::StripAsciiWhitespace(line);
  return line.empty() || line[0] == '#';
}

absl::StatusOr<double> Number(absl::string_view field, absl::string_view what,
                              absl::string_view name, int line) {
  absl::StatusOr<double> v = ParseDouble(absl::StripAsciiWhitespace(field));
  if (!v.ok()) {
    return Bad(name, line, absl::StrCat(what, ": '", absl::StripAsciiWhitespace(field),
                                        "' is not a finite number"));
  }
  return *v;
}

absl::Status AddParticle(Packing& p, const sim::Vec3& pos, double r, absl::string_view name,
                         int line) {
  if (!(r > 0)) return Bad(name, line, absl::StrCat("radius must be > 0, got ", ShortestDouble(r)));
  p.pos.push_back(pos);
  p.radius.push_back(r);
  p.line.push_back(line);
  return absl::OkStatus();
}

// ---- CSV ----

absl::StatusOr<Packing> ParseCsv(const std::vector<absl::string_view>& lines,
                                 absl::string_view name) {
  size_t i = 0;
  while (i < lines.size() && Skipped(lines[i])) ++i;
  if (i == lines.size()) return Bad(name, 1, "empty file: want a header row (x,z,r or x,y,z,r)");
  const int header_line = static_cast<int>(i) + 1;
  std::vector<std::string> cols;
  for (absl::string_view c : absl::StrSplit(lines[i], ',')) {
    c = absl::StripAsciiWhitespace(c);
    if (c.size() >= 2 && c.front() == '"' && c.back() == '"') c = c.substr(1, c.size() - 2);
    cols.push_back(absl::AsciiStrToLower(c));
  }
  auto find = [&](absl::string_view n) -> int {
    auto it = std::find(cols.begin(), cols.end(), n);
    return it == cols.end() ? -1 : static_cast<int>(it - cols.begin());
  };
  const int cx = find("x"), cy = find("y"), cz = find("z"), cr = find("r"), cd = find("d");
  if (cx < 0 || cz < 0 || (cr < 0 && cd < 0)) {
    return Bad(name, header_line,
               absl::StrCat("the header names no ", cx < 0 ? "x" : cz < 0 ? "z" : "r (or d)",
                            " column: want x,z,r (2D) or x,y,z,r (3D), r the radius or d the "
                            "diameter, in particle diameters"));
  }
  Packing p;
  p.dim = cy < 0 ? 2 : 3;
  for (++i; i < lines.size(); ++i) {
    if (Skipped(lines[i])) continue;
    const int ln = static_cast<int>(i) + 1;
    std::vector<absl::string_view> f = absl::StrSplit(lines[i], ',');
    if (f.size() != cols.size()) {
      return Bad(name, ln, absl::StrCat(f.size(), " fields, but the header has ", cols.size()));
    }
    sim::Vec3 pos(0, 0, 0);
    absl::StatusOr<double> v = Number(f[cx], "x", name, ln);
    if (!v.ok()) return v.status();
    pos.x() = *v;
    if (cy >= 0) {
      v = Number(f[cy], "y", name, ln);
      if (!v.ok()) return v.status();
      pos.y() = *v;
    }
    v = Number(f[cz], "z", name, ln);
    if (!v.ok()) return v.status();
    pos.z() = *v;
    v = cr >= 0 ? Number(f[cr], "r", name, ln) : Number(f[cd], "d", name, ln);
    if (!v.ok()) return v.status();
    const double r = cr >= 0 ? *v : *v / 2;
    if (absl::Status st = AddParticle(p, pos, r, name, ln); !st.ok()) return st;
  }
  if (p.pos.empty()) return Bad(name, header_line, "no particle after the header");
  return p;
}

// ---- Extended XYZ ----

struct Property {
  std::string name;
  char type;
  int count;
};

// The value of key= in an extended XYZ comment line ("quoted" or bare).
std::optional<std::string> CommentValue(absl::string_view comment, absl::string_view key) {
  size_t at = 0;
  while (true) {
    at = absl::AsciiStrToLower(comment).find(absl::AsciiStrToLower(key) + "=", at);
    if (at == std::string::npos) return std::nullopt;
    if (at == 0 || absl::ascii_isspace(comment[at - 1])) break;
    ++at;
  }
  absl::string_view rest = comment.substr(at + key.size() + 1);
  if (!rest.empty() && rest[0] == '"') {
    size_t end = rest.find('"', 1);
    if (end == absl::string_view::npos) return std::nullopt;
    return std::string(rest.substr(1, end - 1));
  }
  size_t end = 0;
  while (end < rest.size() && !absl::ascii_isspace(rest[end])) ++end;
  return std::string(rest.substr(0, end));
}

// Where support1..support3 sit among a particle line's fields (-1: absent).
using SupportFields = std::array<int, sim::kMaxSupports>;

// The number of support columns, 0 when there are none. They must run from
// support1 without a gap; how many the packing's dim wants is checked later.
absl::StatusOr<int> SupportSlots(const SupportFields& at, absl::string_view name, int line) {
  int slots = 0;
  while (slots < sim::kMaxSupports && at[slots] >= 0) ++slots;
  for (int k = slots; k < sim::kMaxSupports; ++k) {
    if (at[k] >= 0) {
      return Bad(name, line, absl::StrCat("Properties: support", k + 1, " without support",
                                          slots + 1));
    }
  }
  if (slots == 1) return Bad(name, line, "Properties: support1 without support2");
  return slots;
}

// The support ids of particle `self` (0-based) of `n`, from its line's fields.
absl::StatusOr<std::array<int, sim::kMaxSupports>> SupportIds(
    const std::vector<absl::string_view>& f, const SupportFields& at, int slots, long long n,
    long long self, absl::string_view name, int line) {
  std::array<int, sim::kMaxSupports> ids;
  ids.fill(sim::kNone);
  for (int k = 0; k < slots; ++k) {
    const std::string col = absl::StrCat("support", k + 1);
    int id = 0;
    if (!absl::SimpleAtoi(f[at[k]], &id)) {
      return Bad(name, line, absl::StrCat(col, ": '", f[at[k]], "' is not an integer"));
    }
    if (id < sim::kRightWall || id >= n) {
      return Bad(name, line,
                 absl::StrCat(col, ": id ", id, " out of range: want a particle 0..", n - 1,
                              " (0-based line order) or -1 none, -2 floor, -3 left wall, "
                              "-4 right wall"));
    }
    if (id == self) {
      return Bad(name, line, absl::StrCat(col, ": particle ", self, " supports itself"));
    }
    ids[k] = id;
  }
  return ids;
}

// The particle count on line `first` (0-based), which a comment line follows.
absl::StatusOr<long long> ParseCount(const std::vector<absl::string_view>& lines, size_t first,
                                     absl::string_view name) {
  const int count_line = static_cast<int>(first) + 1;
  long long n = 0;
  if (!absl::SimpleAtoi(absl::StripAsciiWhitespace(lines[first]), &n) || n < 1) {
    return Bad(name, count_line, "want the number of particles (>= 1)");
  }
  if (first + 1 >= lines.size()) return Bad(name, count_line + 1, "missing the comment line");
  return n;
}

// ---- The comment line: Lattice, pbc ----

absl::Status ParseLattice(absl::string_view comment, absl::string_view name, int line, Packing& p) {
  std::optional<std::string> lat = CommentValue(comment, "Lattice");
  if (!lat) return absl::OkStatus();
  std::vector<double> a;
  for (absl::string_view t : absl::StrSplit(*lat, ' ', absl::SkipWhitespace())) {
    double v;
    if (!absl::SimpleAtod(t, &v) || !std::isfinite(v)) {
      return Bad(name, line, absl::StrCat("Lattice: '", t, "' is not a number"));
    }
    a.push_back(v);
  }
  if (a.size() != 9) return Bad(name, line, "Lattice: want 9 numbers");
  p.lattice_width = a[0];
  p.lattice_depth = a[4];
  return absl::OkStatus();
}

std::optional<bool> PbcFlag(absl::string_view f) {
  const std::string l = absl::AsciiStrToLower(f);
  if (l == "t" || l == "true" || l == "1") return true;
  if (l == "f" || l == "false" || l == "0") return false;
  return std::nullopt;
}

absl::Status ParsePbc(absl::string_view comment, absl::string_view name, int line, Packing& p) {
  std::optional<std::string> pbc = CommentValue(comment, "pbc");
  if (!pbc) return absl::OkStatus();
  std::vector<absl::string_view> flags = absl::StrSplit(*pbc, ' ', absl::SkipWhitespace());
  std::optional<bool> x = flags.size() == 3 ? PbcFlag(flags[0]) : std::nullopt;
  if (!x || !PbcFlag(flags[1]) || !PbcFlag(flags[2])) {
    return Bad(name, line, absl::StrCat("pbc: want three flags T or F, got '", *pbc, "'"));
  }
  p.periodic_x = *x;
  return absl::OkStatus();
}

// ---- The comment line: Properties, mapped to the fields of a line ----

SupportFields NoSupportFields() {
  SupportFields at;
  at.fill(-1);
  return at;
}

// Where a particle line's values sit among its fields (-1: absent).
struct Columns {
  int fields = 0;  // how many a line has
  int pos_at = -1, r_at = -1;
  bool diameter = false;  // r_at holds a diameter, not a radius
  SupportFields support_at = NoSupportFields();
  int slots = 0;  // support columns in use (SupportSlots)
};

// Fields a particle line may have: far beyond any real file, and small
// enough that counting them cannot overflow (the fuzzer's `pos:R:2147483647`).
constexpr int kMaxFields = 4096;

// Maps the property `pn` (lower case) of `count` fields, at cols.fields.
absl::Status MapProperty(const std::string& pn, int count, absl::string_view name, int line,
                         Columns& cols) {
  if (pn == "pos" && count == 3) cols.pos_at = cols.fields;
  if ((pn == "radius" || pn == "radii" || pn == "r") && count == 1) cols.r_at = cols.fields;
  if ((pn == "diameter" || pn == "d") && count == 1 && cols.r_at < 0) {
    cols.r_at = cols.fields;
    cols.diameter = true;
  }
  for (int slot = 0; slot < sim::kMaxSupports; ++slot) {
    if (pn != absl::StrCat("support", slot + 1)) continue;
    if (count != 1) return Bad(name, line, absl::StrCat("Properties: want ", pn, ":I:1"));
    cols.support_at[slot] = cols.fields;
  }
  if (count > kMaxFields - cols.fields) {
    return Bad(name, line, absl::StrCat("Properties: more than ", kMaxFields, " fields a line"));
  }
  cols.fields += count;
  return absl::OkStatus();
}

absl::StatusOr<Columns> ParseProperties(absl::string_view comment, absl::string_view name,
                                        int line) {
  const std::string spec =
      CommentValue(comment, "Properties").value_or("species:S:1:pos:R:3:radius:R:1");
  std::vector<std::string> parts = absl::StrSplit(spec, ':');
  if (parts.size() % 3 != 0) return Bad(name, line, "Properties: want name:type:count triples");
  Columns cols;
  for (size_t k = 0; k < parts.size(); k += 3) {
    int c = 0;
    if (parts[k + 1].size() != 1 || !absl::SimpleAtoi(parts[k + 2], &c) || c < 1) {
      return Bad(name, line,
                 absl::StrCat("Properties: bad entry '", parts[k], ":", parts[k + 1], ":",
                              parts[k + 2], "'"));
    }
    TAPSIM_RETURN_IF_ERROR(MapProperty(absl::AsciiStrToLower(parts[k]), c, name, line, cols));
  }
  if (cols.pos_at < 0) return Bad(name, line, "Properties: no pos:R:3");
  if (cols.r_at < 0) return Bad(name, line, "Properties: no radius:R:1 (or diameter:R:1)");
  absl::StatusOr<int> slots = SupportSlots(cols.support_at, name, line);
  if (!slots.ok()) return slots.status();
  cols.slots = *slots;
  return cols;
}

// ---- The particle lines ----

// Particle `k` (0-based) of `n`, from the line `ln` (1-based) split in `f`.
absl::Status AddParticleLine(const std::vector<absl::string_view>& f, const Columns& cols,
                             long long n, long long k, absl::string_view name, int ln, Packing& p) {
  if (static_cast<int>(f.size()) != cols.fields) {
    return Bad(name, ln, absl::StrCat(f.size(), " fields, but Properties gives ", cols.fields));
  }
  sim::Vec3 pos;
  static constexpr const char* kAxis[] = {"x", "y", "z"};
  for (int a = 0; a < 3; ++a) {
    absl::StatusOr<double> v = Number(f[cols.pos_at + a], kAxis[a], name, ln);
    if (!v.ok()) return v.status();
    pos[a] = *v;
  }
  absl::StatusOr<double> r = Number(f[cols.r_at], cols.diameter ? "diameter" : "radius", name, ln);
  if (!r.ok()) return r.status();
  if (absl::Status st = AddParticle(p, pos, cols.diameter ? *r / 2 : *r, name, ln); !st.ok())
    return st;
  if (!p.supports) return absl::OkStatus();
  absl::StatusOr<std::array<int, sim::kMaxSupports>> ids =
      SupportIds(f, cols.support_at, cols.slots, n, k, name, ln);
  if (!ids.ok()) return ids.status();
  p.supports->push_back(*ids);
  return absl::OkStatus();
}

// The `n` particle lines from lines[from], then nothing but blank lines.
absl::Status AddParticleLines(const std::vector<absl::string_view>& lines, size_t from, long long n,
                              const Columns& cols, absl::string_view name, Packing& p) {
  size_t i = from;
  for (long long k = 0; k < n; ++k, ++i) {
    if (i >= lines.size() || absl::StripAsciiWhitespace(lines[i]).empty()) {
      return Bad(name, static_cast<int>(i) + 1,
                 absl::StrCat("want ", n, " particle lines, found ", k));
    }
    std::vector<absl::string_view> f =
        absl::StrSplit(lines[i], absl::ByAnyChar(" \t\r"), absl::SkipEmpty());
    TAPSIM_RETURN_IF_ERROR(AddParticleLine(f, cols, n, k, name, static_cast<int>(i) + 1, p));
  }
  for (; i < lines.size(); ++i) {
    if (!absl::StripAsciiWhitespace(lines[i]).empty()) {
      return Bad(name, static_cast<int>(i) + 1,
                 absl::StrCat("more lines than the ", n, " particles announced (one frame only)"));
    }
  }
  return absl::OkStatus();
}

// 2D when every y is 0; the support columns must be those of that dim.
absl::Status SetDim(const Columns& cols, absl::string_view name, int comment_line, Packing& p) {
  p.dim = std::all_of(p.pos.begin(), p.pos.end(), [](const sim::Vec3& v) { return v.y() == 0; })
              ? 2
              : 3;
  if (p.supports && cols.slots != p.dim) {
    return Bad(name, comment_line,
               p.dim == 2 ? "Properties: support3 in a 2D packing (every y is 0): 2D supports "
                            "are support1 and support2"
                          : "Properties: a 3D packing needs support1, support2 and support3");
  }
  return absl::OkStatus();
}

absl::StatusOr<Packing> ParseXyz(const std::vector<absl::string_view>& lines, size_t first,
                                 absl::string_view name) {
  TAPSIM_ASSIGN_OR_RETURN(const long long n, ParseCount(lines, first, name));
  const absl::string_view comment = lines[first + 1];
  const int comment_line = static_cast<int>(first) + 2;
  Packing p;
  TAPSIM_RETURN_IF_ERROR(ParseLattice(comment, name, comment_line, p));
  TAPSIM_RETURN_IF_ERROR(ParsePbc(comment, name, comment_line, p));
  TAPSIM_ASSIGN_OR_RETURN(const Columns cols, ParseProperties(comment, name, comment_line));
  if (cols.slots > 0) p.supports.emplace();
  TAPSIM_RETURN_IF_ERROR(AddParticleLines(lines, first + 2, n, cols, name, p));
  TAPSIM_RETURN_IF_ERROR(SetDim(cols, name, comment_line, p));
  return p;
}

}  // namespace

absl::StatusOr<Packing> ParsePacking(absl::string_view text, absl::string_view name) {
  const std::vector<absl::string_view> lines = Lines(text);
  size_t first = 0;
  while (first < lines.size() && absl::StripAsciiWhitespace(lines[first]).empty()) ++first;
  if (first == lines.size()) return Bad(name, 1, "empty file");
  long long n;
  if (absl::SimpleAtoi(absl::StripAsciiWhitespace(lines[first]), &n)) {
    return ParseXyz(lines, first, name);
  }
  return ParseCsv(lines, name);
}

absl::StatusOr<Packing> ReadPacking(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return absl::NotFoundError(absl::StrCat(path, ": cannot open the file"));
  std::stringstream buf;
  buf << in.rdbuf();
  return ParsePacking(buf.str(), path);
}

absl::StatusOr<sim::Bed> MakeBed(const Packing& p, const ContainerChoice& c) {
  if (c.dim != 0 && c.dim != 2 && c.dim != 3) {
    return absl::InvalidArgumentError(absl::StrCat("--dim: want 2 or 3, got ", c.dim));
  }
  const int dim = c.dim == 0 ? p.dim : c.dim;
  if (dim == 3 && p.dim == 2) {
    return absl::InvalidArgumentError("--dim 3: the packing has no y coordinates");
  }
  if (!c.boundary.empty() && c.boundary != "walls" && c.boundary != "periodic") {
    return absl::InvalidArgumentError(
        absl::StrCat("--boundary: want walls or periodic, got '", c.boundary, "'"));
  }
  sim::Bed bed;
  bed.container.dim = dim;
  bed.pos = p.pos;
  bed.radius = p.radius;
  if (dim == 2) {
    for (sim::Vec3& v : bed.pos) v.y() = 0;  // --dim 2 projects a 3D packing on x-z
    const bool periodic =
        c.boundary == "periodic" || (c.boundary.empty() && p.periodic_x.value_or(false));
    bed.container.boundary = periodic ? sim::Boundary::kPeriodic : sim::Boundary::kWalls;
    double width = c.width > 0 ? c.width : p.lattice_width.value_or(0);
    if (width <= 0 && periodic) {
      return absl::InvalidArgumentError("--boundary periodic needs --width W (the period, in d)");
    }
    if (width <= 0) {
      for (size_t i = 0; i < bed.pos.size(); ++i)
        width = std::max(width, bed.pos[i].x() + bed.radius[i]);
    }
    if (!(width > 0)) return absl::InvalidArgumentError("--width: the container has no width");
    bed.container.width = width;
  } else {
    if (c.boundary == "walls") {
      return absl::InvalidArgumentError(
          "--boundary walls: 3D packings are periodic in x and y (give --width and --depth)");
    }
    bed.container.boundary = sim::Boundary::kPeriodic;
    bed.container.width = c.width > 0 ? c.width : p.lattice_width.value_or(0);
    bed.container.depth = c.depth > 0 ? c.depth : p.lattice_depth.value_or(0);
    if (!(bed.container.width > 0) || !(bed.container.depth > 0)) {
      return absl::InvalidArgumentError(
          "3D packings are periodic in x and y: give --width W and --depth D (the periods, "
          "in d), or a Lattice in the XYZ file");
    }
  }
  for (sim::Vec3& v : bed.pos) {
    if (bed.container.periodic_x()) v.x() = sim::Container::Wrap(v.x(), bed.container.width);
    if (bed.container.periodic_y()) v.y() = sim::Container::Wrap(v.y(), bed.container.depth);
  }
  return bed;
}

}  // namespace tapsim::client
