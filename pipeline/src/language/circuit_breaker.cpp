#include "divnav/language/circuit_breaker.hpp"

#include <utility>

namespace divnav {

CircuitBreaker::CircuitBreaker(Config config, Clock clock)
    : config_(config), clock_(std::move(clock)) {
  if (!clock_) clock_ = [] { return std::chrono::steady_clock::now(); };
  if (config_.failure_threshold < 1) config_.failure_threshold = 1;
}

bool CircuitBreaker::allowRequest() {
  std::lock_guard<std::mutex> lock(mutex_);
  switch (state_) {
    case State::kClosed:
      return true;
    case State::kOpen:
      if (clock_() - opened_at_ >= config_.cooldown) {
        state_ = State::kHalfOpen;  // this caller makes the one trial request
        return true;
      }
      return false;
    case State::kHalfOpen:
      return false;  // a trial is in flight
  }
  return false;
}

void CircuitBreaker::recordSuccess() {
  std::lock_guard<std::mutex> lock(mutex_);
  state_ = State::kClosed;
  failures_ = 0;
}

void CircuitBreaker::recordFailure() {
  std::lock_guard<std::mutex> lock(mutex_);
  ++failures_;
  if (state_ == State::kHalfOpen || failures_ >= config_.failure_threshold) {
    state_ = State::kOpen;
    opened_at_ = clock_();
  }
}

CircuitBreaker::State CircuitBreaker::state() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return state_;
}

int CircuitBreaker::consecutiveFailures() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return failures_;
}

const char* circuitStateName(CircuitBreaker::State state) noexcept {
  switch (state) {
    case CircuitBreaker::State::kClosed:
      return "closed";
    case CircuitBreaker::State::kOpen:
      return "open";
    case CircuitBreaker::State::kHalfOpen:
      return "half-open";
  }
  return "closed";
}

}  // namespace divnav
