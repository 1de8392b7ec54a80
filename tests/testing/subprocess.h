// Runs a program as a child process and captures what it prints: for tests
// that drive the real binaries (the CLI, later the server and workers).
#ifndef TAPSIM_TESTS_TESTING_SUBPROCESS_H_
#define TAPSIM_TESTS_TESTING_SUBPROCESS_H_

#include <string>
#include <vector>

namespace tapsim::testing {

struct ProcessResult {
  int exit_code = -1;  // -1: killed by a signal or could not start
  std::string out, err;
};

// Runs argv[0] with the arguments argv[1..], stdin from /dev/null, and waits
// for it. Kills it (by its pid) if it runs longer than timeout_seconds.
ProcessResult RunProcess(const std::vector<std::string>& argv, int timeout_seconds = 300);

// A fresh empty directory under the test's temporary directory.
std::string MakeTempDir(const std::string& name);

// A fresh directory (MakeTempDir(name)), removed with all it holds when the
// object goes, unless the running test has failed by then: a failed test's
// files (logs, databases) are kept, and their path is printed.
class ScopedTempDir {
 public:
  explicit ScopedTempDir(const std::string& name) : path_(MakeTempDir(name)) {}
  ScopedTempDir(const ScopedTempDir&) = delete;
  ScopedTempDir& operator=(const ScopedTempDir&) = delete;
  ~ScopedTempDir() { RemoveUnlessFailed(path_); }
  const std::string& path() const { return path_; }

  // What the destructor does, for fixtures that hold the path themselves.
  static void RemoveUnlessFailed(const std::string& path);

 private:
  std::string path_;
};

std::string ReadFileOrEmpty(const std::string& path);

}  // namespace tapsim::testing

#endif  // TAPSIM_TESTS_TESTING_SUBPROCESS_H_
