#pragma once
/// @file shutdown.hpp
/// Process-wide graceful-shutdown flag set by SIGINT/SIGTERM.

#include <atomic>

namespace divnav::runtime {

/// Installs handlers for SIGINT and SIGTERM that only store to a lock-free atomic
/// (async-signal-safe) and record the signal number. Idempotent. Not thread safe against concurrent
/// sigaction calls. Returns false if sigaction failed.
bool installShutdownHandlers();

/// The flag itself, for loops and Clock::sleepUntilNs. Thread safe.
const std::atomic<bool>& shutdownFlag() noexcept;
bool shutdownRequested() noexcept;
/// Sets the flag from normal code (e.g. a fatal error in a stage). Thread safe, async-signal-safe.
void requestShutdown() noexcept;
/// The signal that requested shutdown, 0 if none (or requested from code).
int shutdownSignal() noexcept;
/// Clears the flag (tests that raise signals several times). Thread safe.
void resetShutdownForTesting() noexcept;

}  // namespace divnav::runtime
