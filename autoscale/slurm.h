// The Slurm commands tapsim-autoscale runs: sbatch to submit the project's
// job script, squeue to count the jobs it (or anyone, by the same job name
// and user) has pending or running. Each runs as a child process with its
// argv (no shell) and a deadline; the child is killed by its PID if it
// overruns.
#ifndef TAPSIM_AUTOSCALE_SLURM_H_
#define TAPSIM_AUTOSCALE_SLURM_H_

#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "absl/strings/string_view.h"
#include "absl/time/time.h"

namespace tapsim::autoscale {

// Runs argv[0] (looked up on PATH) and returns its standard output; its
// standard error goes to ours. UNAVAILABLE if it exits non-zero or is killed
// at the deadline, naming the command.
absl::StatusOr<std::string> RunCommand(const std::vector<std::string>& argv,
                                       absl::Duration deadline = absl::Seconds(60));

struct SlurmJobs {
  int pending = 0;  // PENDING (and CONFIGURING)
  int active = 0;   // every state squeue still lists: pending, running, completing
};

// Parses `squeue -h -o %T` output: one state a line.
SlurmJobs ParseSqueueStates(absl::string_view output);
// Parses `sbatch --parsable` output ("123" or "123;cluster"): the job id, or
// INVALID_ARGUMENT.
absl::StatusOr<std::string> ParseSbatchJobId(absl::string_view output);

class Slurm {
 public:
  // `job_name`: the --job-name every job gets (and squeue counts by);
  // `sbatch_args`: extra arguments before the script (--cpus-per-task=4, ...).
  Slurm(std::string job_name, std::string script, std::vector<std::string> sbatch_args)
      : job_name_(std::move(job_name)),
        script_(std::move(script)),
        sbatch_args_(std::move(sbatch_args)) {}

  // Our user's jobs of this name that Slurm still lists.
  absl::StatusOr<SlurmJobs> CountJobs() const;
  // sbatch the script; the new job's id.
  absl::StatusOr<std::string> Submit() const;

 private:
  const std::string job_name_;
  const std::string script_;
  const std::vector<std::string> sbatch_args_;
};

}  // namespace tapsim::autoscale

#endif  // TAPSIM_AUTOSCALE_SLURM_H_
