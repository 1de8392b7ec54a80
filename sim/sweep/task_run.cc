#include "sim/sweep/task_run.h"

#include <cmath>
#include <limits>

#include "absl/strings/str_cat.h"
#include "sim/analysis/packing_xyz.h"
#include "sim/checkpoint.h"
#include "sim/sweep/statistics.h"
#include "util/format.h"
#include "util/sha256.h"
#include "util/status_macros.h"

namespace tapsim::sim {
namespace {

constexpr uint32_t kTaskTag = 0x4B534154;  // "TASK"
// Version 2 adds the point's arch size distribution so far; 1 is still read.
// Version 3 ends with a checksum: the first 8 bytes of the SHA-256 of all
// the bytes before it. A checkpoint travels and rests in places that can
// corrupt it (a network, a database file), and a flipped bit would otherwise
// resume silently into wrong samples: a shifted tap counter draws from the
// wrong random streams, a flipped stored sample skews the point's summary.
// Versions 1 and 2 (no checksum) are still read.
constexpr uint32_t kTaskVersion = 3;
constexpr size_t kChecksumBytes = 8;

std::string Checksum(absl::string_view bytes) {
  const Sha256::Digest d = [&] {
    Sha256 h;
    h.Update(bytes);
    return h.Finish();
  }();
  return std::string(reinterpret_cast<const char*>(d.data()), kChecksumBytes);
}
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

void WriteSample(ByteWriter& w, const Sample& s) {
  w.U32(static_cast<uint32_t>(s.point));
  w.I64(s.tap);
  for (double v : {s.epsilon, s.expansion, s.phi, s.phi_half, s.bed_height, s.cm_height, s.arches,
                   s.mean_arch_size, s.in_arches}) {
    w.F64(v);
  }
  w.I64(s.deposition_sweeps);
  w.U8(s.capped);
}

absl::StatusOr<Sample> ReadSample(ByteReader& r) {
  Sample s;
  TAPSIM_ASSIGN_OR_RETURN(uint32_t point, r.U32());
  s.point = static_cast<int>(point);
  TAPSIM_ASSIGN_OR_RETURN(s.tap, r.I64());
  for (double* v : {&s.epsilon, &s.expansion, &s.phi, &s.phi_half, &s.bed_height, &s.cm_height,
                    &s.arches, &s.mean_arch_size, &s.in_arches}) {
    TAPSIM_ASSIGN_OR_RETURN(*v, r.F64());
  }
  TAPSIM_ASSIGN_OR_RETURN(s.deposition_sweeps, r.I64());
  TAPSIM_ASSIGN_OR_RETURN(uint8_t capped, r.U8());
  s.capped = capped != 0;
  return s;
}

// The comment line of a point's final packing: what the point was, as
// key=value pairs. `taps`: taps made at the point; `task_tap`: the task's tap
// counter at its end (they differ under annealing).
std::string PackingComment(const SweepSpec& spec, const PointSummary& summary, int taps,
                           int64_t task_tap) {
  const PointIntensity in = PointAt(spec, summary.point);
  std::string c = absl::StrCat("point=", summary.point, " model=", ModelName(spec.model));
  if (std::isnan(in.epsilon)) {  // model D: Gamma set, epsilon measured
    absl::StrAppend(&c, " gamma=", ShortestDouble(in.gamma), " epsilon=",
                    ShortestDouble(summary.epsilon.mean));
  } else {
    absl::StrAppend(&c, " epsilon=", ShortestDouble(in.epsilon), " expansion=",
                    ShortestDouble(in.expansion));
  }
  absl::StrAppend(&c, " taps=", taps, " task_tap=", task_tap, " seed=", spec.seed,
                  " units=diameter");
  return c;
}

template <class F>
Estimate Over(const std::vector<Sample>& samples, F field) {
  std::vector<double> v;
  v.reserve(samples.size());
  for (const Sample& s : samples) v.push_back(field(s));
  return BlockAverage(v);
}

}  // namespace

PointSummary Summarize(const SweepSpec& spec, int point, const std::vector<Sample>& samples) {
  const PointIntensity in = PointAt(spec, point);
  PointSummary p;
  p.point = point;
  p.expansion = in.expansion;
  p.gamma = in.gamma;
  if (std::isnan(in.epsilon)) {
    p.epsilon = Over(samples, [](const Sample& s) { return s.epsilon; });
  } else {
    // Set, not measured: exact, so no blocks and nothing to converge.
    p.epsilon = Estimate{in.epsilon, 0.0, static_cast<int>(samples.size()), 0, true};
  }
  p.phi = Over(samples, [](const Sample& s) { return s.phi; });
  p.phi_half = Over(samples, [](const Sample& s) { return s.phi_half; });
  p.arches = Over(samples, [](const Sample& s) { return s.arches; });
  p.mean_arch_size = Over(samples, [](const Sample& s) { return s.mean_arch_size; });
  p.in_arches = Over(samples, [](const Sample& s) { return s.in_arches; });
  p.samples = static_cast<int>(samples.size());
  for (const Sample& s : samples) p.capped_taps += s.capped;
  return p;
}

TaskRun::TaskRun(const SweepSpec& spec, int task, std::unique_ptr<TappingModel> model)
    : spec_(spec), task_(task), points_(PointsOfTask(spec, task)), model_(std::move(model)) {}

absl::StatusOr<TaskRun> TaskRun::Start(const SweepSpec& spec, int task) {
  TAPSIM_ASSIGN_OR_RETURN(auto model, MakeModel(spec, task));
  TAPSIM_RETURN_IF_ERROR(model->Prepare());
  return TaskRun(spec, task, std::move(model));
}

absl::StatusOr<TaskRun> TaskRun::Resume(const SweepSpec& spec, int task,
                                        absl::string_view checkpoint) {
  TAPSIM_ASSIGN_OR_RETURN(auto model, MakeModel(spec, task));
  TaskRun run(spec, task, std::move(model));
  TAPSIM_ASSIGN_OR_RETURN(const uint32_t version,
                          ByteReader(checkpoint).Header(kTaskTag, kTaskVersion));
  if (version >= 3) {
    if (checkpoint.size() < 8 + kChecksumBytes) return absl::DataLossError("checkpoint: truncated");
    const absl::string_view body = checkpoint.substr(0, checkpoint.size() - kChecksumBytes);
    if (Checksum(body) != checkpoint.substr(body.size())) {
      return absl::DataLossError("checkpoint: checksum mismatch (the bytes are corrupted)");
    }
    checkpoint = body;
  }
  ByteReader r(checkpoint);
  TAPSIM_RETURN_IF_ERROR(r.Header(kTaskTag, kTaskVersion).status());
  TAPSIM_ASSIGN_OR_RETURN(uint32_t saved_task, r.U32());
  TAPSIM_ASSIGN_OR_RETURN(uint32_t current, r.U32());
  TAPSIM_ASSIGN_OR_RETURN(uint32_t tap_in_point, r.U32());
  TAPSIM_ASSIGN_OR_RETURN(run.taps_done_, r.I64());
  if (saved_task != static_cast<uint32_t>(task) || current > run.points_.size()) {
    return absl::InvalidArgumentError("checkpoint: belongs to another task");
  }
  run.current_ = static_cast<int>(current);
  run.tap_in_point_ = static_cast<int>(tap_in_point);
  // Every point takes equilibrate + average taps, so the counters must agree.
  if (tap_in_point >= static_cast<uint32_t>(spec.equilibrate + spec.average) ||
      run.taps_done_ != static_cast<int64_t>(current) * (spec.equilibrate + spec.average) +
                            tap_in_point) {
    return absl::DataLossError("checkpoint: tap counters disagree");
  }
  TAPSIM_ASSIGN_OR_RETURN(uint64_t n, r.U64());
  if (n > static_cast<uint64_t>(SamplesPerPoint(spec)))
    return absl::DataLossError("checkpoint: bad samples");
  for (uint64_t i = 0; i < n; ++i) {
    TAPSIM_ASSIGN_OR_RETURN(Sample s, ReadSample(r));
    run.samples_.push_back(s);
  }
  if (version >= 2) {
    TAPSIM_ASSIGN_OR_RETURN(uint64_t sizes, r.U64());
    for (uint64_t i = 0; i < sizes; ++i) {
      TAPSIM_ASSIGN_OR_RETURN(uint32_t size, r.U32());
      TAPSIM_ASSIGN_OR_RETURN(int64_t count, r.I64());
      if (size < 2 || count < 0) return absl::DataLossError("checkpoint: bad arch sizes");
      run.arch_sizes_[static_cast<int>(size)] = count;
    }
  }
  TAPSIM_ASSIGN_OR_RETURN(std::string model_state, r.Str());
  if (!r.done()) return absl::DataLossError("checkpoint: trailing bytes");
  TAPSIM_RETURN_IF_ERROR(run.model_->RestoreState(model_state));
  return run;
}

std::string TaskRun::Checkpoint() const {
  ByteWriter w;
  w.Header(kTaskTag, kTaskVersion);
  w.U32(static_cast<uint32_t>(task_));
  w.U32(static_cast<uint32_t>(current_));
  w.U32(static_cast<uint32_t>(tap_in_point_));
  w.I64(taps_done_);
  w.U64(samples_.size());
  for (const Sample& s : samples_) WriteSample(w, s);
  w.U64(arch_sizes_.size());
  for (const auto& [size, count] : arch_sizes_) {
    w.U32(static_cast<uint32_t>(size));
    w.I64(count);
  }
  w.Str(model_->SaveState());
  std::string bytes = w.Release();
  bytes += Checksum(bytes);
  return bytes;
}

absl::Status TaskRun::Step(const SweepSink& sink) {
  const int point = points_[current_];
  const PointIntensity in = PointAt(spec_, point);
  TAPSIM_RETURN_IF_ERROR(model_->Tap(in.tap_argument(), static_cast<uint32_t>(taps_done_ + 1)));
  ++taps_done_;
  ++tap_in_point_;
  const int into_average = tap_in_point_ - spec_.equilibrate;
  if (into_average > 0 && into_average % spec_.every == 0 &&
      static_cast<int>(samples_.size()) < SamplesPerPoint(spec_)) {
    const Observation o = model_->Observe();
    Sample s;
    s.point = point;
    s.tap = tap_in_point_;
    s.epsilon = std::isnan(in.epsilon) ? std::sqrt(std::max(0.0, o.expansion - 1.0)) : in.epsilon;
    s.expansion = o.expansion;
    s.phi = o.phi;
    s.phi_half = o.phi_half;
    s.bed_height = o.bed_height;
    s.cm_height = o.cm_height;
    s.arches = o.has_arches ? o.arches : kNaN;
    s.mean_arch_size = o.has_arches ? o.mean_arch_size : kNaN;
    s.in_arches = o.has_arches ? o.in_arches : kNaN;
    s.deposition_sweeps = o.deposition_sweeps;
    s.capped = o.capped;
    if (o.has_arches) {
      for (const auto& [size, count] : o.arch_sizes) arch_sizes_[size] += count;
    }
    samples_.push_back(s);
    if (sink.on_sample) sink.on_sample(s);
  }
  if (tap_in_point_ == spec_.equilibrate + spec_.average) {
    if (sink.on_summary) {
      PointSummary summary = Summarize(spec_, point, samples_);
      summary.arch_sizes = arch_sizes_;
      summary.final_packing =
          FormatExtendedXyz(model_->bed(), model_->supports(),
                            PackingComment(spec_, summary, tap_in_point_, taps_done_));
      sink.on_summary(summary);
    }
    samples_.clear();
    arch_sizes_.clear();
    tap_in_point_ = 0;
    ++current_;
  }
  return absl::OkStatus();
}

absl::Status RunTask(const SweepSpec& spec, int task, const SweepSink& sink,
                     const std::function<void(const TaskRun&)>& on_tap,
                     const std::function<bool()>& cancelled) {
  TAPSIM_ASSIGN_OR_RETURN(TaskRun run, TaskRun::Start(spec, task));
  while (!run.done()) {
    if (cancelled && cancelled()) return absl::CancelledError("cancelled");
    TAPSIM_RETURN_IF_ERROR(run.Step(sink));
    if (on_tap) on_tap(run);
  }
  return absl::OkStatus();
}

}  // namespace tapsim::sim
