#include "server/record_convert.h"

#include "util/status_macros.h"

namespace tapsim::server {
namespace pb = ::tapsim::v1;

absl::StatusOr<pb::Run> RunToProto(ServiceCore& core, const store::RunRecord& run) {
  pb::Run out;
  out.set_name(RunName(run.id));
  TAPSIM_ASSIGN_OR_RETURN(wire::SubmittedSpec spec, core.SpecOf(run));
  *out.mutable_spec() = wire::ToProto(spec);
  out.set_spec_hash(run.spec_hash);
  out.set_owner(run.owner);
  out.set_label(run.label);
  for (const std::string& tag : run.tags) out.add_tags(tag);
  *out.mutable_create_time() = wire::ToProtoTime(run.created);
  if (run.started) *out.mutable_start_time() = wire::ToProtoTime(*run.started);
  if (run.finished) *out.mutable_finish_time() = wire::ToProtoTime(*run.finished);
  out.set_state(static_cast<pb::Run::State>(run.state));  // numbers match records.h
  out.set_code_version(run.code_version);
  out.set_taps_done(run.taps_done);
  out.set_taps_total(run.taps_total);
  out.set_error(run.error);
  return out;
}

pb::TaskProgress TaskProgressToProto(int64_t run_id, const TaskProgressInfo& info) {
  pb::TaskProgress out;
  out.set_task(TaskName(run_id, info.task.task_index));
  for (int p : info.points) out.add_points(p);
  out.set_current_point(info.current_point);
  out.set_state(static_cast<pb::Task::State>(info.task.state));
  out.set_taps_done(info.task.taps_done);
  out.set_taps_total(info.task.taps_total);
  out.set_taps_per_second(info.taps_per_second);
  out.set_worker(info.task.lease_owner);
  if (info.task.last_heartbeat && info.task.state == store::TaskState::kLeased) {
    *out.mutable_last_heartbeat_time() = wire::ToProtoTime(*info.task.last_heartbeat);
  }
  out.set_attempt(info.task.attempt);
  out.set_error(info.task.error);
  out.set_failures(info.task.failures);
  out.set_lease_losses(info.task.lease_losses);
  return out;
}

absl::StatusOr<pb::WatchRunEvent> WatchUpdateToProto(ServiceCore& core, int64_t run_id,
                                                     const WatchUpdate& u) {
  pb::WatchRunEvent out;
  out.set_seq(u.seq);
  *out.mutable_time() = wire::ToProtoTime(u.time);
  switch (u.kind) {
    case WatchUpdate::Kind::kSnapshot: {
      pb::RunSnapshot* snap = out.mutable_snapshot();
      TAPSIM_ASSIGN_OR_RETURN(*snap->mutable_run(), RunToProto(core, u.snapshot.run));
      for (const TaskProgressInfo& t : u.snapshot.tasks) {
        *snap->add_tasks() = TaskProgressToProto(run_id, t);
      }
      for (const sim::PointSummary& s : u.snapshot.summaries) *snap->add_summaries() = wire::ToProto(s);
      break;
    }
    case WatchUpdate::Kind::kProgress:
      *out.mutable_progress() = TaskProgressToProto(run_id, u.progress);
      break;
    case WatchUpdate::Kind::kSamples:
      for (const sim::Sample& s : u.samples) *out.mutable_samples()->add_samples() = wire::ToProto(s);
      break;
    case WatchUpdate::Kind::kSummary:
      *out.mutable_summary() = wire::ToProto(u.summary);
      break;
    case WatchUpdate::Kind::kRun: {
      TAPSIM_ASSIGN_OR_RETURN(*out.mutable_run(), RunToProto(core, u.run));
      break;
    }
  }
  return out;
}

pb::Lease LeaseToProto(const LeaseGrant& grant) {
  pb::Lease out;
  const store::LeaseToken& t = grant.lease.token;
  out.set_task(TaskName(t.run_id, t.task_index));
  out.set_run(RunName(t.run_id));
  out.set_index(t.task_index);
  out.set_attempt(t.attempt);
  out.set_lease_secret(t.secret);  // to the lease's holder only
  *out.mutable_spec() = wire::ToProto(grant.spec);
  for (int p : grant.points) out.add_points(p);
  *out.mutable_expire_time() = wire::ToProtoTime(grant.lease.expires);
  *out.mutable_heartbeat_interval() = wire::ToProtoDuration(grant.heartbeat_interval);
  if (!grant.lease.checkpoint.empty()) {
    pb::Checkpoint* c = out.mutable_checkpoint();
    c->set_task(out.task());
    c->set_taps_done(grant.lease.checkpoint_taps_done);
    c->set_state(grant.lease.checkpoint);
    // The attempt that wrote it is not kept; 0 means "an earlier attempt".
  }
  return out;
}

pb::Packing PackingToProto(int64_t run_id, const store::PackingRecord& packing) {
  pb::Packing out;
  out.set_run(RunName(run_id));
  out.set_point(packing.point);
  out.set_format(packing.format);
  out.set_data(packing.data);
  return out;
}

}  // namespace tapsim::server
