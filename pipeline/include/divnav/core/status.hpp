#pragma once
/// @file status.hpp
/// The project's error type: a code plus a message that says what was wrong and how to fix it.
/// Hot-path functions return Status / Expected<T> instead of throwing (house style, errors tier 2).

#include <string>
#include <utility>
#include <variant>

namespace divnav {

enum class ErrorCode {
  kOk = 0,
  kInvalidArgument,  ///< A caller-supplied value is outside its documented domain.
  kSizeMismatch,     ///< Array sizes disagree with each other or with the configuration.
  kNonFinite,        ///< NaN or infinity where a finite number is required.
  kBadPose,          ///< A pose that is not a rigid transform.
  kOutOfRange,       ///< An index or coordinate outside the map or a bounded container.
  kIo,               ///< A file or socket could not be read or written.
  kParse,            ///< Text or bytes that do not follow the expected format.
  kUnavailable,      ///< A service or resource is not there (yet).
  kTimeout,          ///< An operation did not finish in time.
  kInternal,         ///< A bug: an invariant of this code broke.
};

/// Name of an error code, for logs ("size_mismatch").
const char* errorCodeName(ErrorCode code) noexcept;

/// Result of an operation that returns no value. Cheap to copy when ok (no allocation).
class [[nodiscard]] Status {
 public:
  Status() = default;
  Status(ErrorCode code, std::string message) : code_(code), message_(std::move(message)) {}

  static Status ok() { return {}; }
  bool isOk() const noexcept { return code_ == ErrorCode::kOk; }
  explicit operator bool() const noexcept { return isOk(); }
  ErrorCode code() const noexcept { return code_; }
  const std::string& message() const noexcept { return message_; }
  /// "size_mismatch: depth is 640x480 but the intrinsics say 320x240".
  std::string toString() const;

 private:
  ErrorCode code_ = ErrorCode::kOk;
  std::string message_;
};

/// A value or an error Status (C++20 has no std::expected).
template <typename T>
class [[nodiscard]] Expected {
 public:
  Expected(T value) : storage_(std::move(value)) {}       // NOLINT(google-explicit-constructor)
  Expected(Status error) : storage_(std::move(error)) {}  // NOLINT(google-explicit-constructor)

  bool hasValue() const noexcept { return std::holds_alternative<T>(storage_); }
  explicit operator bool() const noexcept { return hasValue(); }
  T& value() & { return std::get<T>(storage_); }
  const T& value() const& { return std::get<T>(storage_); }
  T&& value() && { return std::get<T>(std::move(storage_)); }
  T* operator->() { return &value(); }
  const T* operator->() const { return &value(); }
  T& operator*() & { return value(); }
  const T& operator*() const& { return value(); }
  T&& operator*() && { return std::move(*this).value(); }
  /// The error; Status::ok() when a value is held.
  Status status() const { return hasValue() ? Status::ok() : std::get<Status>(storage_); }

 private:
  std::variant<T, Status> storage_;
};

}  // namespace divnav
