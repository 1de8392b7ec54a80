#include "client/commands/watch.h"

#include <sys/ioctl.h>
#include <unistd.h>

#include <algorithm>
#include <csignal>
#include <thread>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "absl/strings/str_split.h"
#include "absl/synchronization/mutex.h"
#include "absl/time/clock.h"
#include "client/commands/status.h"
#include "client/output/progress.h"
#include "client/output/run_format.h"
#include "client/output/watch_view.h"
#include "wire/status_mapping.h"

namespace tapsim::client {
namespace {

namespace v1 = ::tapsim::v1;

constexpr absl::Duration kPollInterval = absl::Milliseconds(40);

// A stream that broke rather than was refused: the server went away or was
// restarted (a server shutting down cancels its streams), the connection
// dropped. Refusals (NOT_FOUND, PERMISSION_DENIED, ...) are final.
bool Retryable(absl::StatusCode code) {
  switch (code) {
    case absl::StatusCode::kUnavailable:
    case absl::StatusCode::kCancelled:  // not by us: an interrupt is checked first
    case absl::StatusCode::kAborted:
    case absl::StatusCode::kInternal:  // e.g. a stream reset by the peer
    case absl::StatusCode::kUnknown:
    case absl::StatusCode::kDeadlineExceeded:
      return true;
    default:
      return false;
  }
}

// One watch: the calling thread reads the stream and folds events into the
// view; a ticker thread draws the view and turns an interrupt into a
// cancelled stream. Both hold mu_ for everything they share.
class Watcher {
 public:
  Watcher(v1::TapSim::StubInterface& stub, std::string name, const WatchViewOptions& options)
      : stub_(stub), name_(std::move(name)), o_(options), view_(name_) {
    view_.set_points_when_final(options.points_when_final);
  }

  absl::StatusOr<v1::Run> Watch() {
    std::thread ticker([this] { Tick(); });
    absl::StatusOr<v1::Run> result = Loop();
    {
      absl::MutexLock lock(&mu_);
      stop_ = true;
    }
    ticker.join();
    absl::MutexLock lock(&mu_);
    view_.SetNotice("");
    Render();
    return result;
  }

 private:
  bool FinalLocked() const ABSL_EXCLUSIVE_LOCKS_REQUIRED(mu_) {
    return view_.has_run() && IsFinal(view_.run().state());
  }

  struct Received {
    bool any = false;    // the stream delivered events
    bool fresh = false;  // some of them were new (not repeats of a resumed stream)
  };

  absl::StatusOr<v1::Run> Loop() {
    bool ever = false;
    absl::Duration backoff = o_.initial_backoff;
    absl::Time last_event = absl::Now();
    for (;;) {
      Received got;
      const grpc::Status st = Stream(&got);
      ever |= got.any;
      if (got.fresh) {
        backoff = o_.initial_backoff;
        last_event = absl::Now();
      }
      {
        absl::MutexLock lock(&mu_);
        if (interrupted_) return absl::CancelledError("interrupted");
        if (FinalLocked()) return view_.run();
      }
      if (st.ok()) {
        // The stream ended, the run did not (as far as we heard): ask the run itself.
        auto run = GetRun(stub_, name_, o_.call);
        if (run.ok() && IsFinal(run->state())) {
          v1::WatchRunEvent event;
          *event.mutable_run() = *run;
          absl::MutexLock lock(&mu_);
          view_.Apply(event, absl::Now());
          return *run;
        }
        if (!got.any) return absl::UnknownError("the watch stream ended without any event");
      }
      const absl::Status status =
          st.ok() ? absl::UnavailableError("the watch stream ended before the run did")
                  : wire::FromGrpcStatus(st);
      // Only a server we have heard from is worth waiting for.
      if (!Retryable(status.code()) || !ever) return status;
      if (absl::Now() - last_event > o_.give_up_after) return status;
      absl::MutexLock lock(&mu_);
      const std::string notice =
          absl::StrFormat("%s: connection lost (%s); reconnecting in %s", name_, status.message(),
                          absl::FormatDuration(backoff));
      if (o_.tty) {
        view_.SetNotice(notice);
      } else if (!o_.quiet) {
        absl::FPrintF(o_.out, "%s\n", notice);
        std::fflush(o_.out);
      }
      mu_.AwaitWithTimeout(absl::Condition(&interrupted_), backoff);
      view_.SetNotice("");
      if (interrupted_) return absl::CancelledError("interrupted");
      backoff = std::min(backoff * 2, o_.max_backoff);
    }
  }

  // One WatchRun stream, from after_seq_ on, until it ends or the run does.
  // Events a resumed stream repeats (seq <= the resume point) are dropped,
  // except snapshots and run states, which are applied again (idempotent).
  grpc::Status Stream(Received* got) {
    std::unique_ptr<grpc::ClientContext> context = NewStreamContext(o_.call);
    v1::WatchRunRequest request;
    int64_t resume = 0;
    {
      absl::MutexLock lock(&mu_);
      if (interrupted_) return grpc::Status(grpc::StatusCode::CANCELLED, "interrupted");
      context_ = context.get();
      resume = after_seq_;
      request.set_name(name_);
      request.set_after_seq(resume);
    }
    auto reader = stub_.WatchRun(context.get(), request);
    v1::WatchRunEvent event;
    while (reader->Read(&event)) {
      got->any = true;
      const bool repeat = !event.has_snapshot() && !event.has_run() && event.seq() <= resume;
      if (repeat && resume > 0) continue;
      got->fresh = true;
      absl::MutexLock lock(&mu_);
      after_seq_ = std::max(after_seq_, event.seq());
      view_.Apply(event, absl::Now());
      if (FinalLocked()) {
        context->TryCancel();  // the server ends the stream itself; do not depend on it
        break;
      }
    }
    const grpc::Status st = reader->Finish();
    absl::MutexLock lock(&mu_);
    context_ = nullptr;
    return st;
  }

  void Tick() {
    absl::Time last_render = absl::InfinitePast();
    absl::MutexLock lock(&mu_);
    while (!stop_) {
      mu_.AwaitWithTimeout(absl::Condition(&stop_), kPollInterval);
      if (stop_) break;
      if (o_.interrupted != nullptr && o_.interrupted->load() && !interrupted_) {
        interrupted_ = true;
        if (context_ != nullptr) context_->TryCancel();
      }
      const absl::Time now = absl::Now();
      if (now - last_render >= o_.redraw_interval) {
        Render();
        last_render = now;
      }
    }
  }

  void Render() ABSL_EXCLUSIVE_LOCKS_REQUIRED(mu_) {
    if (o_.quiet) return;
    const absl::Time now = absl::Now();
    std::string text;
    if (o_.tty) {
      // Up to the frame's first line, then every line cleared and redrawn.
      if (frame_lines_ > 0) text = absl::StrFormat("\r\x1b[%dA", frame_lines_);
      frame_lines_ = 0;
      for (absl::string_view line :
           absl::StrSplit(view_.Frame(now, o_.columns, o_.rows), '\n', absl::SkipEmpty())) {
        absl::StrAppend(&text, "\x1b[2K", line, "\n");
        ++frame_lines_;
      }
      absl::StrAppend(&text, "\x1b[J");
    } else {
      for (const std::string& line : view_.TakeLogLines(now, o_.log_interval)) {
        absl::StrAppend(&text, line, "\n");
      }
    }
    if (text.empty()) return;
    std::fputs(text.c_str(), o_.out);
    std::fflush(o_.out);
  }

  v1::TapSim::StubInterface& stub_;
  const std::string name_;
  const WatchViewOptions& o_;
  absl::Mutex mu_;
  WatchView view_ ABSL_GUARDED_BY(mu_);
  grpc::ClientContext* context_ ABSL_GUARDED_BY(mu_) = nullptr;
  bool interrupted_ ABSL_GUARDED_BY(mu_) = false;
  bool stop_ ABSL_GUARDED_BY(mu_) = false;
  int64_t after_seq_ ABSL_GUARDED_BY(mu_) = 0;
  int frame_lines_ ABSL_GUARDED_BY(mu_) = 0;
};

std::atomic<bool> g_interrupted{false};
void OnInterrupt(int) { g_interrupted = true; }

}  // namespace

absl::StatusOr<v1::Run> WatchUntilDone(v1::TapSim::StubInterface& stub, const std::string& run_name,
                                       const WatchViewOptions& options) {
  Watcher watcher(stub, run_name, options);
  return watcher.Watch();
}

int FinalRunExitCode(const v1::Run& run, absl::string_view command) {
  switch (run.state()) {
    case v1::Run::SUCCEEDED:
      return 0;
    case v1::Run::FAILED:
      absl::FPrintF(stderr, "tapsim %s: %s FAILED: %s\n", command, run.name(),
                    run.error().empty() ? "(the server gave no reason)" : run.error());
      return 1;
    case v1::Run::CANCELLED:
      absl::FPrintF(stderr, "tapsim %s: %s was CANCELLED\n", command, run.name());
      return 1;
    default:
      absl::FPrintF(stderr, "tapsim %s: %s ended in state %s\n", command, run.name(),
                    StateName(run.state()));
      return 1;
  }
}

WatchViewOptions TerminalWatchView(const CallOptions& call, bool quiet) {
  WatchViewOptions view;
  view.call = call;
  view.quiet = quiet;
  view.tty = isatty(STDERR_FILENO) != 0 || isatty(STDOUT_FILENO) != 0;
  view.out = isatty(STDERR_FILENO) != 0 || !view.tty ? stderr : stdout;
  if (winsize ws{}; view.tty && ioctl(fileno(view.out), TIOCGWINSZ, &ws) == 0 && ws.ws_col > 0) {
    view.columns = ws.ws_col - 1;  // a full line would leave the cursor pending a wrap
    view.rows = std::max<int>(ws.ws_row - 1, 4);
  }
  return view;
}

int WatchCommand(const WatchOptions& o, v1::TapSim::StubInterface& stub) {
  if (absl::Status st = CheckCallOptions(o.call); !st.ok()) {
    return ReportBadInput("watch", st.message());
  }
  auto name = RunName(o.run);
  if (!name.ok()) return ReportBadInput("watch", name.status().message());
  WatchViewOptions view = TerminalWatchView(o.call, o.quiet);
  g_interrupted = false;
  view.interrupted = &g_interrupted;
  auto previous = std::signal(SIGINT, OnInterrupt);
  absl::StatusOr<v1::Run> run = WatchUntilDone(stub, *name, view);
  std::signal(SIGINT, previous);
  if (!run.ok() && run.status().code() == absl::StatusCode::kCancelled && g_interrupted) {
    absl::FPrintF(stderr,
                  "tapsim watch: stopped watching; %s goes on (tapsim cancel %s stops it)\n", *name,
                  *name);
    return kExitInterrupted;
  }
  if (!run.ok()) return ReportError("watch", run.status(), o.call);
  return FinalRunExitCode(*run, "watch");
}

int WatchCommand(const WatchOptions& o) {
  auto stub = v1::TapSim::NewStub(MakeChannel(o.call));
  return WatchCommand(o, *stub);
}

}  // namespace tapsim::client
