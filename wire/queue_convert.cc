#include "wire/queue_convert.h"

#include "wire/result_convert.h"

namespace tapsim::wire {
namespace {

namespace pb = ::tapsim::v1;

}  // namespace

tapsim::v1::PointFinished PointFinishedToProto(const sim::PointSummary& summary) {
  pb::PointFinished proto;
  *proto.mutable_summary() = ToProto(summary);
  proto.set_final_packing_xyz(summary.final_packing);
  return proto;
}

sim::PointSummary FromProto(const tapsim::v1::PointFinished& proto) {
  sim::PointSummary summary = FromProto(proto.summary());
  summary.final_packing = proto.final_packing_xyz();
  return summary;
}

}  // namespace tapsim::wire
