#include "autoscale/slurm.h"

#include <poll.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

#include "absl/strings/ascii.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_join.h"
#include "absl/strings/str_split.h"
#include "absl/time/clock.h"

extern char** environ;

namespace tapsim::autoscale {

absl::StatusOr<std::string> RunCommand(const std::vector<std::string>& argv,
                                       absl::Duration deadline) {
  const std::string shown = absl::StrJoin(argv, " ");
  int fds[2];
  if (argv.empty() || pipe(fds) != 0) return absl::InternalError("cannot run " + shown);
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_adddup2(&actions, fds[1], STDOUT_FILENO);
  posix_spawn_file_actions_addclose(&actions, fds[0]);
  posix_spawn_file_actions_addclose(&actions, fds[1]);
  std::vector<char*> args;
  for (const std::string& a : argv) args.push_back(const_cast<char*>(a.c_str()));
  args.push_back(nullptr);
  pid_t pid = 0;
  const int rc = posix_spawnp(&pid, args[0], &actions, nullptr, args.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  close(fds[1]);
  if (rc != 0) {
    close(fds[0]);
    return absl::UnavailableError(absl::StrCat("cannot run ", argv[0], ": ", strerror(rc)));
  }
  std::string out;
  const absl::Time end = absl::Now() + deadline;
  bool timed_out = false;
  while (true) {
    const int64_t ms = absl::ToInt64Milliseconds(end - absl::Now());
    if (ms <= 0) {
      timed_out = true;
      break;
    }
    pollfd p{fds[0], POLLIN, 0};
    const int ready = poll(&p, 1, static_cast<int>(std::min<int64_t>(ms, 1000)));
    if (ready < 0 && errno == EINTR) continue;
    if (ready == 0) continue;
    char buf[4096];
    const ssize_t n = read(fds[0], buf, sizeof(buf));
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) break;
    out.append(buf, static_cast<size_t>(n));
    if (out.size() > (size_t{16} << 20)) break;  // squeue of a huge cluster: enough
  }
  close(fds[0]);
  if (timed_out) kill(pid, SIGKILL);  // our own child, by its PID
  int status = 0;
  while (waitpid(pid, &status, 0) < 0 && errno == EINTR) {
  }
  if (timed_out) {
    return absl::UnavailableError(absl::StrCat(shown, ": no answer in ",
                                               absl::FormatDuration(deadline), "; killed"));
  }
  if (!WIFEXITED(status) || WEXITSTATUS(status) != 0) {
    return absl::UnavailableError(absl::StrCat(
        shown, ": ",
        WIFEXITED(status) ? absl::StrCat("exit status ", WEXITSTATUS(status)) : "killed"));
  }
  return out;
}

SlurmJobs ParseSqueueStates(absl::string_view output) {
  SlurmJobs jobs;
  for (absl::string_view line : absl::StrSplit(output, '\n', absl::SkipWhitespace())) {
    line = absl::StripAsciiWhitespace(line);
    ++jobs.active;
    if (line == "PENDING" || line == "CONFIGURING") ++jobs.pending;
  }
  return jobs;
}

absl::StatusOr<std::string> ParseSbatchJobId(absl::string_view output) {
  absl::string_view id = absl::StripAsciiWhitespace(output);
  id = id.substr(0, id.find(';'));
  if (id.empty() || id.size() > 20) return absl::InvalidArgumentError("sbatch printed no job id");
  for (char c : id) {
    if (!absl::ascii_isdigit(c) && c != '_') {
      return absl::InvalidArgumentError(absl::StrCat("sbatch printed '", id.substr(0, 40),
                                                     "', not a job id"));
    }
  }
  return std::string(id);
}

absl::StatusOr<SlurmJobs> Slurm::CountJobs() const {
  absl::StatusOr<std::string> out =
      RunCommand({"squeue", "-h", "--me", "--name", job_name_, "-o", "%T"});
  if (!out.ok()) return out.status();
  return ParseSqueueStates(*out);
}

absl::StatusOr<std::string> Slurm::Submit() const {
  std::vector<std::string> argv = {"sbatch", "--parsable", "--job-name", job_name_};
  argv.insert(argv.end(), sbatch_args_.begin(), sbatch_args_.end());
  argv.push_back(script_);
  absl::StatusOr<std::string> out = RunCommand(argv);
  if (!out.ok()) return out.status();
  return ParseSbatchJobId(*out);
}

}  // namespace tapsim::autoscale
