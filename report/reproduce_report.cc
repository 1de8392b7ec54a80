#include "report/reproduce_report.h"

#include <algorithm>
#include <cmath>
#include <functional>
#include <string>
#include <vector>

#include "absl/status/status.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "absl/strings/str_join.h"
#include "sim/geometry/container.h"
#include "sim/models/granular_dynamics/granular_dynamics_model.h"
#include "sim/models/granular_dynamics/restitution.h"

namespace tapsim::report {
namespace {

bool Finite(double v) { return std::isfinite(v); }
double Or0(double v) { return Finite(v) ? v : 0; }

std::string Num(double v, int digits = 4) {
  if (!Finite(v)) return "n/a";
  return absl::StrFormat("%.*g", digits, v);
}

std::vector<double> Column(const ModelResult& m, double ReproducePoint::*field) {
  std::vector<double> out;
  for (const ReproducePoint& p : m.points) out.push_back(p.*field);
  return out;
}

// A - 1 against Gamma^2 through the origin over model D's points (Fig. 1).
SlopeFit ExpansionFit(const ModelResult& d) {
  std::vector<double> g2, a1;
  for (const ReproducePoint& p : d.points) {
    g2.push_back(p.gamma * p.gamma);
    a1.push_back(p.expansion - 1);
  }
  return FitSlopeThroughOrigin(g2, a1);
}

// Half the distance to the nearer neighbour of grid point i: how well a
// grid locates an extremum there.
double GridHalfStep(const std::vector<double>& x, int i) {
  double step = kNaN;
  if (i > 0) step = x[i] - x[i - 1];
  if (i + 1 < static_cast<int>(x.size())) {
    const double right = x[i + 1] - x[i];
    step = Finite(step) ? std::min(step, right) : right;
  }
  return Finite(step) ? step / 2 : 0;
}

QuotedRow StartRow(const QuotedNumber& q) {
  QuotedRow row;
  row.id = q.id;
  row.figure = q.figure;
  row.what = q.what;
  if (q.kind == "absolute" || q.kind == "same-point") {
    row.paper = Num(q.paper);
  } else if (q.kind == "range") {
    row.paper = absl::StrCat(Num(q.low), " to ", Num(q.high));
  } else {
    row.paper = q.paper_text;
  }
  row.verdict = "n/a";
  return row;
}

void NotRun(QuotedRow& row, const std::vector<std::string>& models) {
  row.ours = "n/a";
  row.error = "n/a";
  row.verdict = "n/a";
  row.why = absl::StrCat("model ", absl::StrJoin(models, " and "), " not run in this report");
}

// An absolute row: ours +- sigma against paper +- tolerance.
void Absolute(const QuotedNumber& q, double ours, double sigma, const std::string& how,
              QuotedRow& row) {
  row.ours = Num(ours);
  row.error = Finite(sigma) ? Num(sigma, 2) : "n/a";
  row.verdict = AbsoluteVerdict(ours, sigma, q.paper, q.tolerance);
  row.why = how;
  if (row.verdict == "disagree") {
    const double off = std::abs(ours - q.paper) - q.tolerance - kVerdictSigmas * Or0(sigma);
    absl::StrAppend(&row.why, "; off by ", Num(std::abs(ours - q.paper), 3), ", ", Num(off, 2),
                    " beyond tolerance ", Num(q.tolerance), " + 2 sigma");
  }
}

struct Extremum {
  double x = kNaN, half_step = 0;
  int index = -1;
};

Extremum MinimumOfPhi(const ModelResult& m) {
  Extremum e;
  const std::vector<double> eps = Column(m, &ReproducePoint::epsilon);
  e.index = MinimumIndex(Column(m, &ReproducePoint::phi));
  if (e.index < 0) return e;
  e.x = eps[e.index];
  e.half_step = GridHalfStep(eps, e.index);
  return e;
}

// The quoted numbers, each computed from the models it needs.
class RowMaker {
 public:
  explicit RowMaker(const ReproduceInput& input) : input_(input) {}

  QuotedRow Make(const QuotedNumber& q) const {
    QuotedRow row = StartRow(q);
    const std::string& id = q.id;
    if (id == "fit-slope") return FitSlope(q, row);
    if (id == "restitution") return Restitution(q, row);
    if (id == "b-plateau") return Plateau(q, row, "B", false);
    if (id == "b-plateau-half" || id == "disk-sequential") return Plateau(q, row, "B", true);
    if (id == "sphere-sequential") return SphereSequential(q, row);
    if (id == "a-max") return AMax(q, row);
    if (id == "min-2d") return Minimum2D(q, row);
    if (id == "min-3d") return Minimum3D(q, row);
    if (id == "min-a-vs-c3") return MinimumAVsC3(q, row);
    if (id == "densest-2d") return Ordering(q, row, "D", {"B", "C2"});
    if (id == "denser-3d") return Ordering(q, row, "A", {"C3"});
    if (id == "arch-size-2d") return ArchRange(q, row, {"B", "D"});
    if (id == "arch-size-3d-low") return ASizeAt(q, row, /*at_minimum=*/false);
    if (id == "arch-size-3d-min") return ASizeAt(q, row, /*at_minimum=*/true);
    if (id == "d-arches-never-vanish") return ArchesPositive(q, row);
    if (id == "d-arch-peak-at-min") return ArchPeak(q, row, "D", /*same=*/true);
    if (id == "b-arch-peak-off-min") return ArchPeak(q, row, "B", /*same=*/false);
    row.ours = "n/a";
    row.error = "n/a";
    row.why = "no rule in this version of tapsim computes this entry";
    return row;
  }

 private:
  const ModelResult* Need(QuotedRow& row, const std::string& model) const {
    const ModelResult* m = FindModel(input_, model);
    if (m == nullptr || m->points.empty()) NotRun(row, {model});
    return m != nullptr && !m->points.empty() ? m : nullptr;
  }

  QuotedRow FitSlope(const QuotedNumber& q, QuotedRow row) const {
    const ModelResult* d = Need(row, "D");
    if (d == nullptr) return row;
    const SlopeFit fit = ExpansionFit(*d);
    Absolute(q, fit.slope, fit.err,
             absl::StrCat("least squares of A - 1 = s Gamma^2 through the origin over ", fit.points,
                          " points (mean A of each point's taps); error from the residuals"),
             row);
    return row;
  }

  QuotedRow Restitution(const QuotedNumber& q, QuotedRow row) const {
    const ModelResult* d = FindModel(input_, "D");
    sim::SweepSpec spec;
    spec.model = sim::ModelKind::kD;
    if (d != nullptr) spec = d->spec;
    absl::StatusOr<double> e = ModelDRestitution(spec);
    if (!e.ok()) {
      row.ours = "n/a";
      row.error = "n/a";
      row.why = absl::StrCat("the head-on collision failed: ", e.status().message());
      return row;
    }
    Absolute(q, *e, 0,
             absl::StrCat("a head-on collision of two disks (DEM engine, ",
                          d != nullptr ? "the D run's" : "model D's default",
                          " k_n, gamma_n, dt; g = 0): -(v1 - v2) after / before; deterministic, "
                          "so no sigma"),
             row);
    return row;
  }

  QuotedRow Plateau(const QuotedNumber& q, QuotedRow row, const std::string& model,
                    bool half) const {
    const ModelResult* m = Need(row, model);
    if (m == nullptr) return row;
    const ReproducePoint& p = m->points.back();
    Absolute(
        q, half ? p.phi_half : p.phi, half ? p.phi_half_err : p.phi_err,
        absl::StrCat("model ", model, "'s ", half ? "half-width-window phi" : "phi",
                     " at its largest epsilon, ", Num(p.epsilon), " (", DescribeBed(m->spec), ")"),
        row);
    return row;
  }

  QuotedRow SphereSequential(const QuotedNumber& q, QuotedRow row) const {
    const ModelResult* a = Need(row, "A");
    if (a == nullptr) return row;
    double sum = 0, var = 0;
    int n = 0;
    for (const ReproducePoint& p : a->points) {
      if (p.epsilon > 3 + 1e-9) {
        sum += p.phi;
        var += Or0(p.phi_err) * Or0(p.phi_err);
        ++n;
      }
    }
    std::string how = "mean phi of model A's points at epsilon > 3";
    if (n == 0) {
      const ReproducePoint& p = a->points.back();
      sum = p.phi;
      var = Or0(p.phi_err) * Or0(p.phi_err);
      n = 1;
      how = absl::StrCat("model A's phi at its largest epsilon, ", Num(p.epsilon),
                         " (no point beyond 3)");
    }
    Absolute(q, sum / n, std::sqrt(var) / n, absl::StrCat(how, " (", n, " point(s))"), row);
    return row;
  }

  QuotedRow AMax(const QuotedNumber& q, QuotedRow row) const {
    const ModelResult* a = Need(row, "A");
    if (a == nullptr) return row;
    const int i = MaximumIndex(Column(*a, &ReproducePoint::phi));
    Absolute(q, a->points[i].phi, a->points[i].phi_err,
             absl::StrCat("model A's largest phi, at epsilon ", Num(a->points[i].epsilon)), row);
    return row;
  }

  QuotedRow Minimum2D(const QuotedNumber& q, QuotedRow row) const {
    std::vector<std::string> ours, errors, missing, off;
    bool all_agree = true;
    for (const std::string model : {"B", "C2", "D"}) {
      const ModelResult* m = FindModel(input_, model);
      if (m == nullptr || m->points.empty()) {
        missing.push_back(model);
        continue;
      }
      const Extremum e = MinimumOfPhi(*m);
      ours.push_back(absl::StrCat(model, " ", Num(e.x, 3)));
      errors.push_back(Num(e.half_step, 2));
      if (AbsoluteVerdict(e.x, e.half_step / kVerdictSigmas, q.paper, q.tolerance) != "agree") {
        all_agree = false;
        off.push_back(absl::StrCat(model, " by ", Num(std::abs(e.x - q.paper), 2)));
      }
    }
    if (ours.empty()) {
      NotRun(row, missing);
      return row;
    }
    row.ours = absl::StrJoin(ours, ", ");
    row.error = absl::StrJoin(errors, ", ");
    row.verdict = all_agree ? "agree" : "disagree";
    row.why =
        "the grid point of each model's smallest phi; error: half the step to the nearer "
        "neighbour; agree when each lies within the tolerance plus that half step";
    if (!off.empty()) absl::StrAppend(&row.why, "; off: ", absl::StrJoin(off, ", "));
    if (!missing.empty()) absl::StrAppend(&row.why, "; not run: ", absl::StrJoin(missing, ", "));
    return row;
  }

  QuotedRow Minimum3D(const QuotedNumber& q, QuotedRow row) const {
    const ModelResult* a = Need(row, "A");
    if (a == nullptr) return row;
    const Extremum e = MinimumOfPhi(*a);
    Absolute(q, e.x, e.half_step / kVerdictSigmas,
             "the grid point of model A's smallest phi; error: half the step to the nearer "
             "neighbour",
             row);
    row.error = Num(e.half_step, 2);
    return row;
  }

  QuotedRow MinimumAVsC3(const QuotedNumber& q, QuotedRow row) const {
    const ModelResult* a = FindModel(input_, "A");
    const ModelResult* c = FindModel(input_, "C3");
    if (a == nullptr || c == nullptr || a->points.empty() || c->points.empty()) {
      NotRun(row, {"A", "C3"});
      return row;
    }
    const Extremum ea = MinimumOfPhi(*a), ec = MinimumOfPhi(*c);
    const double half = std::hypot(ea.half_step, ec.half_step);
    Absolute(q, ec.x - ea.x, half / kVerdictSigmas,
             absl::StrCat("C3's minimum at epsilon ", Num(ec.x), " minus A's at ", Num(ea.x),
                          "; error: the two half grid steps combined"),
             row);
    row.error = Num(half, 2);
    return row;
  }

  QuotedRow Ordering(const QuotedNumber& q, QuotedRow row, const std::string& top,
                     const std::vector<std::string>& others) const {
    const ModelResult* t = Need(row, top);
    if (t == nullptr) return row;
    const std::vector<double> tx = Column(*t, &ReproducePoint::epsilon);
    const std::vector<double> ty = Column(*t, &ReproducePoint::phi);
    int compared = 0, above = 0;
    double closest = std::numeric_limits<double>::infinity();
    std::vector<std::string> used, below;
    for (const std::string& o : others) {
      const ModelResult* m = FindModel(input_, o);
      if (m == nullptr || m->points.empty()) continue;
      used.push_back(o);
      for (const ReproducePoint& p : m->points) {
        const double mine = Interpolate(tx, ty, p.epsilon);
        if (!Finite(mine) || !Finite(p.phi)) continue;
        ++compared;
        closest = std::min(closest, mine - p.phi);
        if (mine > p.phi) {
          ++above;
        } else {
          below.push_back(absl::StrCat(o, " at ", Num(p.epsilon, 3)));
        }
      }
    }
    if (used.empty()) {
      NotRun(row, others);
      return row;
    }
    if (compared == 0) {
      row.ours = "n/a";
      row.error = "n/a";
      row.why = "no epsilon in common range";
      return row;
    }
    row.ours = above == compared ? top : absl::StrCat(top, " above at ", above, "/", compared);
    row.error = absl::StrCat("closest gap ", Num(closest, 2));
    row.verdict = above == compared ? "agree" : "disagree";
    row.why = absl::StrCat("model ", top, "'s phi (interpolated linearly in epsilon) against ",
                           absl::StrJoin(used, " and "), " at each of their ", compared,
                           " points in its range");
    if (!below.empty()) absl::StrAppend(&row.why, "; not above: ", absl::StrJoin(below, ", "));
    return row;
  }

  QuotedRow ArchRange(const QuotedNumber& q, QuotedRow row,
                      const std::vector<std::string>& models) const {
    double lo = std::numeric_limits<double>::infinity(), hi = -lo, worst_err = 0;
    std::vector<std::string> used, outside;
    for (const std::string& model : models) {
      const ModelResult* m = FindModel(input_, model);
      if (m == nullptr) continue;
      used.push_back(model);
      for (const ReproducePoint& p : m->points) {
        if (!Finite(p.mean_arch_size)) continue;
        lo = std::min(lo, p.mean_arch_size);
        hi = std::max(hi, p.mean_arch_size);
        const double slack = kVerdictSigmas * Or0(p.mean_arch_size_err);
        worst_err = std::max(worst_err, Or0(p.mean_arch_size_err));
        if (p.mean_arch_size < q.low - slack || p.mean_arch_size > q.high + slack) {
          outside.push_back(absl::StrCat(model, " ", Num(p.mean_arch_size, 3), " at epsilon ",
                                         Num(p.epsilon, 3)));
        }
      }
    }
    if (used.empty() || !Finite(lo)) {
      NotRun(row, models);
      return row;
    }
    row.ours = absl::StrCat(Num(lo, 3), " to ", Num(hi, 3));
    row.error = absl::StrCat("up to ", Num(worst_err, 2));
    row.verdict = outside.empty() ? "agree" : "disagree";
    row.why = absl::StrCat("smallest and largest mean arch size of ", absl::StrJoin(used, " and "),
                           " over every point; each must lie in the range within 2 sigma");
    if (!outside.empty()) absl::StrAppend(&row.why, "; outside: ", absl::StrJoin(outside, ", "));
    return row;
  }

  QuotedRow ASizeAt(const QuotedNumber& q, QuotedRow row, bool at_minimum) const {
    const ModelResult* a = Need(row, "A");
    if (a == nullptr) return row;
    const int i = at_minimum ? MinimumOfPhi(*a).index : 0;
    const ReproducePoint& p = a->points[i];
    Absolute(q, p.mean_arch_size, p.mean_arch_size_err,
             absl::StrCat("model A's mean arch size at epsilon ", Num(p.epsilon),
                          at_minimum ? " (its smallest phi)" : " (its lowest epsilon)"),
             row);
    return row;
  }

  QuotedRow ArchesPositive(const QuotedNumber& q, QuotedRow row) const {
    const ModelResult* d = Need(row, "D");
    if (d == nullptr) return row;
    const ReproducePoint& p = d->points.back();
    row.ours = Num(p.arches);
    row.error = Num(p.arches_err, 2);
    const bool positive = Finite(p.arches) && p.arches - kVerdictSigmas * Or0(p.arches_err) > 0;
    row.verdict = Finite(p.arches) ? (positive ? "agree" : "disagree") : "n/a";
    row.why = absl::StrCat("model D's number of arches at its largest Gamma (", Num(p.gamma),
                           ", epsilon ", Num(p.epsilon, 3), "); agree when above 0 by 2 sigma");
    (void)q;
    return row;
  }

  QuotedRow ArchPeak(const QuotedNumber& q, QuotedRow row, const std::string& model,
                     bool same) const {
    const ModelResult* m = Need(row, model);
    if (m == nullptr) return row;
    const int peak = MaximumIndex(Column(*m, &ReproducePoint::arches));
    const int low = MinimumOfPhi(*m).index;
    if (peak < 0 || low < 0) {
      row.ours = "n/a";
      row.error = "n/a";
      row.why = "no arches measured";
      return row;
    }
    const double dx = m->points[peak].epsilon - m->points[low].epsilon;
    const int apart = std::abs(peak - low);
    row.ours = same ? Num(dx, 3) : (apart == 0 ? "at the minimum" : "away from the minimum");
    row.error = absl::StrCat(apart, " grid point", apart == 1 ? "" : "s", " apart");
    row.verdict = same ? (apart <= q.tolerance_points ? "agree" : "disagree")
                       : (apart > 0 ? "agree" : "disagree");
    row.why =
        absl::StrCat("model ", model, "'s most arches at epsilon ", Num(m->points[peak].epsilon, 3),
                     ", its smallest phi at ", Num(m->points[low].epsilon, 3));
    if (same) {
      absl::StrAppend(&row.why, "; agree within ", q.tolerance_points, " grid point(s)");
    }
    return row;
  }

  const ReproduceInput& input_;
};

// ---- Figures ----------------------------------------------------------------

Marker MarkerOf(const std::string& name) {
  if (name == "squares") return Marker::kSquare;
  if (name == "diamonds") return Marker::kDiamond;
  return Marker::kCircle;
}

std::string AxisLabel(const std::string& name) {
  if (name == "epsilon") return "epsilon = sqrt(A - 1)";
  return name;
}

double ReproducePoint::*YField(const std::string& axis) {
  if (axis == "phi") return &ReproducePoint::phi;
  if (axis == "number of arches") return &ReproducePoint::arches;
  if (axis == "mean arch size") return &ReproducePoint::mean_arch_size;
  if (axis == "A") return &ReproducePoint::expansion;
  return nullptr;
}

double ReproducePoint::*YErrField(const std::string& axis) {
  if (axis == "phi") return &ReproducePoint::phi_err;
  if (axis == "number of arches") return &ReproducePoint::arches_err;
  if (axis == "mean arch size") return &ReproducePoint::mean_arch_size_err;
  if (axis == "A") return &ReproducePoint::expansion_sd;
  return nullptr;
}

// The paper's fit and ours, as lines over D's Gamma range.
void AddFitLines(const ModelResult& d, PlotPanel& panel) {
  double g_max = 0;
  for (const ReproducePoint& p : d.points) {
    if (Finite(p.gamma)) g_max = std::max(g_max, p.gamma);
  }
  const SlopeFit ours = ExpansionFit(d);
  for (int k = 0; k < 2; ++k) {
    const double s = k == 0 ? sim::kModelDExpansionFit : ours.slope;
    if (!Finite(s)) continue;
    PlotSeries line;
    line.label = k == 0 ? "paper: A = 0.0159 Gamma^2 + 1"
                        : absl::StrCat("ours: A = ", Num(s, 3), " Gamma^2 + 1");
    line.marker = Marker::kNone;
    line.dashed = k == 0;
    for (int i = 0; i <= 40; ++i) {
      const double g = g_max * i / 40;
      line.x.push_back(g);
      line.y.push_back(s * g * g + 1);
    }
    panel.series.push_back(std::move(line));
  }
}

}  // namespace

int MinimumIndex(const std::vector<double>& y) {
  int best = -1;
  for (int i = 0; i < static_cast<int>(y.size()); ++i) {
    if (Finite(y[i]) && (best < 0 || y[i] < y[best])) best = i;
  }
  return best;
}

int MaximumIndex(const std::vector<double>& y) {
  int best = -1;
  for (int i = 0; i < static_cast<int>(y.size()); ++i) {
    if (Finite(y[i]) && (best < 0 || y[i] > y[best])) best = i;
  }
  return best;
}

SlopeFit FitSlopeThroughOrigin(const std::vector<double>& x, const std::vector<double>& y) {
  SlopeFit fit;
  double sxx = 0, sxy = 0;
  for (size_t i = 0; i < x.size() && i < y.size(); ++i) {
    if (!Finite(x[i]) || !Finite(y[i])) continue;
    sxx += x[i] * x[i];
    sxy += x[i] * y[i];
    ++fit.points;
  }
  if (fit.points == 0 || sxx == 0) return fit;
  fit.slope = sxy / sxx;
  if (fit.points < 2) return fit;
  double rss = 0;
  for (size_t i = 0; i < x.size() && i < y.size(); ++i) {
    if (!Finite(x[i]) || !Finite(y[i])) continue;
    const double r = y[i] - fit.slope * x[i];
    rss += r * r;
  }
  fit.err = std::sqrt(rss / (fit.points - 1) / sxx);
  return fit;
}

ShapeCheck CheckMinimumThenRise(const std::vector<double>& y, const std::vector<double>& err) {
  ShapeCheck c;
  c.minimum = MinimumIndex(y);
  const int n = static_cast<int>(y.size());
  if (c.minimum < 0 || n < 3) return c;
  auto e = [&](int i) { return i < static_cast<int>(err.size()) ? Or0(err[i]) : 0.0; };
  const int m = c.minimum;
  c.interior = m > 0 && m < n - 1;
  c.falls = y[0] - y[m] > kShapeSigmas * std::hypot(e(0), e(m));
  c.rises = y[n - 1] - y[m] > kShapeSigmas * std::hypot(e(n - 1), e(m));
  return c;
}

std::string AbsoluteVerdict(double ours, double sigma, double paper, double tolerance) {
  if (!Finite(ours)) return "n/a";
  return std::abs(ours - paper) <= tolerance + kVerdictSigmas * Or0(sigma) ? "agree" : "disagree";
}

double Interpolate(const std::vector<double>& x, const std::vector<double>& y, double at) {
  if (x.empty() || x.size() != y.size() || !Finite(at)) return kNaN;
  if (at < x.front() || at > x.back()) return kNaN;
  for (size_t i = 1; i < x.size(); ++i) {
    if (at <= x[i]) {
      const double span = x[i] - x[i - 1];
      if (span <= 0) return y[i];
      return y[i - 1] + (y[i] - y[i - 1]) * (at - x[i - 1]) / span;
    }
  }
  return y.back();
}

absl::StatusOr<double> ModelDRestitution(const sim::SweepSpec& spec) {
  absl::StatusOr<sim::granular_dynamics::HeadOnCollision> c =
      sim::granular_dynamics::CollideHeadOn(sim::DemParamsOf(spec));
  if (!c.ok()) return c.status();
  return c->restitution;
}

const ModelResult* FindModel(const ReproduceInput& input, const std::string& model) {
  for (const ModelResult& m : input.models) {
    if (m.model == model) return &m;
  }
  return nullptr;
}

std::vector<QuotedRow> QuotedRows(const PaperValues& paper, const ReproduceInput& input) {
  std::vector<QuotedRow> rows;
  const RowMaker maker(input);
  for (const QuotedNumber& q : paper.quoted) rows.push_back(maker.Make(q));
  return rows;
}

namespace {

// The bed alone, for the caption inside a figure (the page's has the taps too).
std::string ShortBed(const sim::SweepSpec& spec) {
  const bool spheres = spec.container.dim == 3;
  return absl::StrCat(spec.particles, spheres ? " spheres" : " disks",
                      ", W = ", Num(spec.container.width),
                      spheres ? absl::StrCat(" x ", Num(spec.container.depth)) : "", " d");
}

}  // namespace

std::string DescribeBed(const sim::SweepSpec& spec) {
  return absl::StrCat(ShortBed(spec), ", ", sim::BoundaryName(spec.container.boundary), ", ",
                      spec.equilibrate, " + ", spec.average, " taps");
}

std::vector<ReportFigure> ReportFigures(const PaperValues& paper, const ReproduceInput& input) {
  std::vector<ReportFigure> out;
  for (const PaperFigure& pf : paper.figures) {
    ReportFigure rf;
    rf.id = pf.id;
    rf.figure.title = absl::StrCat("Fig. ", pf.number, " (", input.scale, " scale)");
    rf.figure.x_label = AxisLabel(pf.x);
    PlotPanel panel;
    panel.y_label = pf.y;
    std::vector<std::string> beds, short_beds;
    const bool fig1 = pf.x == "Gamma";
    for (const PaperSeries& ps : pf.series) {
      const ModelResult* m = FindModel(input, ps.model);
      if (m == nullptr || m->points.empty()) continue;
      PlotSeries s;
      s.label = absl::StrCat("model ", ps.model);
      s.marker = MarkerOf(ps.marker);
      s.connect = !fig1;
      double ReproducePoint::*yf = YField(pf.y);
      double ReproducePoint::*ef = YErrField(pf.y);
      for (const ReproducePoint& p : m->points) {
        s.x.push_back(fig1 ? p.gamma : p.epsilon);
        s.x_err.push_back(fig1 ? 0 : Or0(p.epsilon_err));
        s.y.push_back(yf != nullptr ? p.*yf : kNaN);
        s.y_err.push_back(ef != nullptr ? Or0(p.*ef) : 0);
      }
      panel.series.push_back(std::move(s));
      if (fig1) AddFitLines(*m, panel);
      beds.push_back(absl::StrCat(ps.model, ": ", DescribeBed(m->spec)));
      short_beds.push_back(absl::StrCat(ps.model, ": ", ShortBed(m->spec)));
    }
    if (panel.series.empty()) continue;
    const std::string bars = fig1 ? "error bars: standard deviation over the taps"
                                  : "error bars: standard error of the mean";
    rf.figure.caption = absl::StrCat(absl::StrJoin(short_beds, "; "),
                                     fig1 ? "; bars: SD over the taps" : "; bars: standard error");
    rf.caption = absl::StrCat("Fig. ", pf.number, ". ", pf.caption, " Ours (", input.scale,
                              " scale): ", absl::StrJoin(beds, "; "), "; ", bars, ".");
    rf.figure.panels.push_back(std::move(panel));
    rf.figure.panel_height_px = 480;
    out.push_back(std::move(rf));
  }
  return out;
}

}  // namespace tapsim::report
