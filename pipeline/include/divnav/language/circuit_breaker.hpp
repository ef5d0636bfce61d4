#pragma once
/// @file circuit_breaker.hpp
/// Stops calling a failing service: opens after K consecutive failures, lets one trial request
/// through (half-open) after a cool-down, closes again on a success.

#include <chrono>
#include <functional>
#include <mutex>

namespace divnav {

struct CircuitBreakerConfig {
  int failure_threshold = 3;                  ///< K consecutive failures open the breaker.
  std::chrono::milliseconds cooldown{10000};  ///< Open time before a trial request.
};

class CircuitBreaker {
 public:
  using Config = CircuitBreakerConfig;
  using Clock = std::function<std::chrono::steady_clock::time_point()>;
  enum class State { kClosed, kOpen, kHalfOpen };

  /// `clock` is injectable so that tests need not wait; default std::chrono::steady_clock.
  explicit CircuitBreaker(Config config = {}, Clock clock = {});

  /// May a request be made now? Closed: yes. Open: no, unless the cool-down has passed, which
  /// moves to half-open and lets this one trial through. Half-open with a trial in flight: no.
  /// Thread safe.
  bool allowRequest();
  /// Outcome of an allowed request. Thread safe.
  void recordSuccess();
  void recordFailure();

  State state() const;              ///< Thread safe.
  int consecutiveFailures() const;  ///< Thread safe.

 private:
  Config config_;
  Clock clock_;
  mutable std::mutex mutex_;
  State state_ = State::kClosed;
  int failures_ = 0;
  std::chrono::steady_clock::time_point opened_at_{};
};

const char* circuitStateName(CircuitBreaker::State state) noexcept;

}  // namespace divnav
