// SIGTERM and SIGINT during a training. While a StopSignalScope lives (Trainer::run holds one),
// the first of them only asks the training to stop: the trainer polls stop_signal() every
// step, ends the episodes in flight as a checkpoint does, writes its checkpoint and throws
// Interrupted, and the command exits with 128 + the signal's number. The handler then restores
// the default action, so a second signal kills at once (every file is written atomically, so
// that is safe too). Outside a scope the signals keep their default action, so a command that
// does not poll (an evaluation) still stops at once.
#pragma once

#include <memory>
#include <stdexcept>
#include <string>

namespace uavarena {

class StopSignalScope {
 public:
  StopSignalScope();   // installs the handlers and clears an earlier request
  ~StopSignalScope();  // restores the previous handlers
  StopSignalScope(const StopSignalScope&) = delete;
  StopSignalScope& operator=(const StopSignalScope&) = delete;

 private:
  struct Saved;
  std::unique_ptr<Saved> saved_;
};

// The signal that asked to stop (SIGTERM or SIGINT), 0 when none did.
int stop_signal();

// "SIGTERM", "SIGINT", or "signal N".
std::string signal_name(int signal);

// Thrown by a training that stopped on request after writing its checkpoint.
class Interrupted : public std::runtime_error {
 public:
  Interrupted(int signal, const std::string& what) : std::runtime_error(what), signal_(signal) {}
  int signal() const { return signal_; }

 private:
  int signal_;
};

// Test hook: with UAVARENA_TEST_SIGNAL=TERM:N (or INT:N) in the environment, the first call
// with step >= N raises that signal in this process, through the installed handler, so tests
// stop a training at a known step.
void test_signal_point(long long step);

}  // namespace uavarena
