#include "divnav/runtime/shutdown.hpp"

#include <csignal>

namespace divnav::runtime {

namespace {
// Lock-free atomics are the only shared state a signal handler may touch (besides sig_atomic_t).
std::atomic<bool> g_shutdown{false};
std::atomic<int> g_signal{0};
static_assert(std::atomic<bool>::is_always_lock_free && std::atomic<int>::is_always_lock_free,
              "signal handlers need lock-free atomics");

extern "C" void onShutdownSignal(int signal_number) {
  // relaxed for the number: it is read only after the flag is seen.
  g_signal.store(signal_number, std::memory_order_relaxed);
  // release: pairs with acquire loads in shutdownRequested()/shutdownSignal(), so a reader that
  // sees the flag also sees the signal number.
  g_shutdown.store(true, std::memory_order_release);
}
}  // namespace

bool installShutdownHandlers() {
  struct sigaction action {};
  action.sa_handler = onShutdownSignal;
  sigemptyset(&action.sa_mask);
  action.sa_flags = SA_RESTART;
  return sigaction(SIGINT, &action, nullptr) == 0 && sigaction(SIGTERM, &action, nullptr) == 0;
}

const std::atomic<bool>& shutdownFlag() noexcept { return g_shutdown; }

bool shutdownRequested() noexcept { return g_shutdown.load(std::memory_order_acquire); }

void requestShutdown() noexcept { g_shutdown.store(true, std::memory_order_release); }

int shutdownSignal() noexcept {
  // acquire: see onShutdownSignal.
  if (!g_shutdown.load(std::memory_order_acquire)) return 0;
  return g_signal.load(std::memory_order_relaxed);
}

void resetShutdownForTesting() noexcept {
  g_signal.store(0, std::memory_order_relaxed);
  g_shutdown.store(false, std::memory_order_release);
}

}  // namespace divnav::runtime
