// A program started in the background for a test (a server, a worker), with
// its output going to files, stopped by its pid (never by name). The
// destructor kills (SIGKILL) and reaps it if it still runs, so a failing
// test leaves nothing behind.
//
//   auto server = ChildProcess::Start({kServer, "--db", db, "--listen", "127.0.0.1:0",
//                                      "--port-file", dir + "/port"}, dir + "/server");
//   std::string port = WaitForFile(dir + "/port", 20);
//   ...
//   server->Signal(SIGTERM);
//   EXPECT_EQ(server->Wait(30), 0);
#ifndef TAPSIM_TESTS_TESTING_CHILD_PROCESS_H_
#define TAPSIM_TESTS_TESTING_CHILD_PROCESS_H_

#include <sys/types.h>

#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace tapsim::testing {

class ChildProcess {
 public:
  // Runs argv[0] with argv[1..]; stdin /dev/null, stdout to log_prefix + ".out",
  // stderr to log_prefix + ".err". Null if it could not be started.
  static std::unique_ptr<ChildProcess> Start(const std::vector<std::string>& argv,
                                             const std::string& log_prefix);
  ChildProcess(const ChildProcess&) = delete;
  ChildProcess& operator=(const ChildProcess&) = delete;
  ~ChildProcess();

  pid_t pid() const { return pid_; }
  bool Signal(int sig);
  // The exit code once it exits within timeout_seconds (-1 if a signal ended
  // it), nullopt if it is still running then.
  std::optional<int> Wait(double timeout_seconds);
  bool running();
  std::string out() const;
  std::string err() const;

 private:
  ChildProcess(pid_t pid, std::string prefix) : pid_(pid), prefix_(std::move(prefix)) {}
  pid_t pid_;
  std::string prefix_;
  std::optional<int> exit_code_;
};

// The contents of `path` once it exists and is non-empty (written whole by
// rename), or "" after timeout_seconds.
std::string WaitForFile(const std::string& path, double timeout_seconds);

}  // namespace tapsim::testing

#endif  // TAPSIM_TESTS_TESTING_CHILD_PROCESS_H_
