#include "wire/result_convert.h"

namespace tapsim::wire {
namespace {

namespace pb = ::tapsim::v1;

}  // namespace

tapsim::v1::Estimate ToProto(const sim::Estimate& estimate) {
  pb::Estimate proto;
  proto.set_mean(estimate.mean);
  proto.set_err(estimate.err);
  proto.set_n(estimate.n);
  proto.set_blocks(estimate.blocks);
  proto.set_converged(estimate.converged);
  return proto;
}

sim::Estimate FromProto(const tapsim::v1::Estimate& proto) {
  return sim::Estimate{proto.mean(), proto.err(), proto.n(), proto.blocks(), proto.converged()};
}

tapsim::v1::Sample ToProto(const sim::Sample& sample) {
  pb::Sample proto;
  proto.set_point(sample.point);
  proto.set_tap(sample.tap);
  proto.set_epsilon(sample.epsilon);
  proto.set_expansion(sample.expansion);
  proto.set_phi(sample.phi);
  proto.set_phi_half(sample.phi_half);
  proto.set_bed_height(sample.bed_height);
  proto.set_cm_height(sample.cm_height);
  proto.set_arches(sample.arches);
  proto.set_mean_arch_size(sample.mean_arch_size);
  proto.set_in_arches(sample.in_arches);
  proto.set_deposition_sweeps(sample.deposition_sweeps);
  proto.set_capped(sample.capped);
  return proto;
}

sim::Sample FromProto(const tapsim::v1::Sample& proto) {
  sim::Sample sample;
  sample.point = proto.point();
  sample.tap = proto.tap();
  sample.epsilon = proto.epsilon();
  sample.expansion = proto.expansion();
  sample.phi = proto.phi();
  sample.phi_half = proto.phi_half();
  sample.bed_height = proto.bed_height();
  sample.cm_height = proto.cm_height();
  sample.arches = proto.arches();
  sample.mean_arch_size = proto.mean_arch_size();
  sample.in_arches = proto.in_arches();
  sample.deposition_sweeps = proto.deposition_sweeps();
  sample.capped = proto.capped();
  return sample;
}

tapsim::v1::PointSummary ToProto(const sim::PointSummary& summary) {
  pb::PointSummary proto;
  proto.set_point(summary.point);
  *proto.mutable_epsilon() = ToProto(summary.epsilon);
  proto.set_expansion(summary.expansion);
  proto.set_gamma(summary.gamma);
  *proto.mutable_phi() = ToProto(summary.phi);
  *proto.mutable_phi_half() = ToProto(summary.phi_half);
  *proto.mutable_arches() = ToProto(summary.arches);
  *proto.mutable_mean_arch_size() = ToProto(summary.mean_arch_size);
  *proto.mutable_in_arches() = ToProto(summary.in_arches);
  proto.set_samples(summary.samples);
  proto.set_capped_taps(summary.capped_taps);
  for (const auto& [size, count] : summary.arch_sizes) {
    (*proto.mutable_arch_size_distribution())[size] = count;
  }
  return proto;
}

sim::PointSummary FromProto(const tapsim::v1::PointSummary& proto) {
  sim::PointSummary summary;
  summary.point = proto.point();
  summary.epsilon = FromProto(proto.epsilon());
  summary.expansion = proto.expansion();
  summary.gamma = proto.gamma();
  summary.phi = FromProto(proto.phi());
  summary.phi_half = FromProto(proto.phi_half());
  summary.arches = FromProto(proto.arches());
  summary.mean_arch_size = FromProto(proto.mean_arch_size());
  summary.in_arches = FromProto(proto.in_arches());
  summary.samples = proto.samples();
  summary.capped_taps = proto.capped_taps();
  for (const auto& [size, count] : proto.arch_size_distribution()) summary.arch_sizes[size] = count;
  return summary;
}

google::protobuf::Timestamp ToProtoTime(absl::Time t) {
  google::protobuf::Timestamp out;
  const int64_t s = absl::ToUnixSeconds(t);
  out.set_seconds(s);
  out.set_nanos(static_cast<int32_t>(absl::ToInt64Nanoseconds(t - absl::FromUnixSeconds(s))));
  return out;
}

absl::Time FromProtoTime(const google::protobuf::Timestamp& t) {
  return absl::FromUnixSeconds(t.seconds()) + absl::Nanoseconds(t.nanos());
}

google::protobuf::Duration ToProtoDuration(absl::Duration d) {
  google::protobuf::Duration out;
  const int64_t s = absl::IDivDuration(d, absl::Seconds(1), &d);
  out.set_seconds(s);
  out.set_nanos(static_cast<int32_t>(absl::ToInt64Nanoseconds(d)));
  return out;
}

absl::Duration FromProtoDuration(const google::protobuf::Duration& d) {
  return absl::Seconds(d.seconds()) + absl::Nanoseconds(d.nanos());
}

}  // namespace tapsim::wire
