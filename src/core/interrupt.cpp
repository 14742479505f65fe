#include "graspkit/core/interrupt.h"

#include <signal.h>

#include <csignal>

namespace graspkit {
namespace {
volatile std::sig_atomic_t g_interrupted = 0;
struct sigaction g_previous {};
bool g_installed = false;
extern "C" void OnInterrupt(int) { g_interrupted = 1; }
}  // namespace

ScopedInterruptFlag::ScopedInterruptFlag() {
  g_interrupted = 0;
  struct sigaction sa {};
  sa.sa_handler = OnInterrupt;
  sigemptyset(&sa.sa_mask);
  sa.sa_flags = SA_RESETHAND | SA_RESTART;
  g_installed = ::sigaction(SIGINT, &sa, &g_previous) == 0;
}

ScopedInterruptFlag::~ScopedInterruptFlag() {
  if (g_installed) ::sigaction(SIGINT, &g_previous, nullptr);
  g_installed = false;
}

bool ScopedInterruptFlag::raised() const { return g_interrupted != 0; }

}  // namespace graspkit
