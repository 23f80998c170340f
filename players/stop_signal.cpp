#include "players/stop_signal.h"

#include <csignal>
#include <cstdlib>
#include <cstring>

namespace uavarena {
namespace {

volatile std::sig_atomic_t g_stop_signal = 0;

extern "C" void request_stop(int signal) {
  g_stop_signal = signal;
  std::signal(signal, SIG_DFL);  // the second one kills
}

}  // namespace

struct StopSignalScope::Saved {
  struct sigaction term, interrupt;
};

StopSignalScope::StopSignalScope() : saved_(new Saved) {
  g_stop_signal = 0;
  struct sigaction action;
  std::memset(&action, 0, sizeof action);
  action.sa_handler = request_stop;
  sigemptyset(&action.sa_mask);
  sigaction(SIGTERM, &action, &saved_->term);
  sigaction(SIGINT, &action, &saved_->interrupt);
}

StopSignalScope::~StopSignalScope() {
  sigaction(SIGTERM, &saved_->term, nullptr);
  sigaction(SIGINT, &saved_->interrupt, nullptr);
}

int stop_signal() {
  return g_stop_signal;
}

std::string signal_name(int signal) {
  if (signal == SIGTERM) return "SIGTERM";
  if (signal == SIGINT) return "SIGINT";
  return "signal " + std::to_string(signal);
}

void test_signal_point(long long step) {
  static const char* spec = std::getenv("UAVARENA_TEST_SIGNAL");
  static bool raised = false;
  if (spec == nullptr || *spec == '\0' || raised) return;
  const char* colon = std::strchr(spec, ':');
  if (colon == nullptr || step < std::atoll(colon + 1)) return;
  raised = true;
  std::raise(std::strncmp(spec, "INT:", 4) == 0 ? SIGINT : SIGTERM);
}

}  // namespace uavarena
