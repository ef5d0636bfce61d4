#pragma once
/// @file sample.hpp
/// Owned samples (caller storage for copying takes) and loaned samples (zero-copy takes).

#include <dds/dds.h>

#include <array>
#include <cstddef>
#include <cstring>
#include <utility>

#include "divnav/dds/topic.hpp"

namespace divnav::dds {

/// One sample of T owned by the caller, zero-initialised. Buffers Cyclone allocates into it when a
/// reader copies a sample in (sequences, strings) are reused by later takes of the same or smaller
/// size, and freed with dds_sample_free(DDS_FREE_CONTENTS) on destruction. Sequences you point at
/// your own memory must have _release = false (see lend() in sequence.hpp) so they are not
/// freed. Move-only. NOT thread safe.
template <typename T>
class Sample {
 public:
  Sample() noexcept { std::memset(&value_, 0, sizeof(T)); }
  ~Sample() { dds_sample_free(&value_, TopicTraits<T>::descriptor(), DDS_FREE_CONTENTS); }
  Sample(const Sample&) = delete;
  Sample& operator=(const Sample&) = delete;
  Sample(Sample&& other) noexcept : value_(other.value_) {
    std::memset(&other.value_, 0, sizeof(T));
  }
  Sample& operator=(Sample&& other) noexcept {
    if (this != &other) {
      dds_sample_free(&value_, TopicTraits<T>::descriptor(), DDS_FREE_CONTENTS);
      value_ = other.value_;
      std::memset(&other.value_, 0, sizeof(T));
    }
    return *this;
  }

  T& get() noexcept { return value_; }
  const T& get() const noexcept { return value_; }
  T* operator->() noexcept { return &value_; }
  const T* operator->() const noexcept { return &value_; }
  T* ptr() noexcept { return &value_; }

 private:
  T value_;
};

/// Up to kMaxLoanedSamples samples loaned from a reader's cache by take/read with a null buffer:
/// no copy. Returned to the reader on destruction. Move-only. NOT thread safe.
inline constexpr std::size_t kMaxLoanedSamples = 16;

template <typename T>
class LoanedSamples {
 public:
  LoanedSamples() = default;
  ~LoanedSamples() { returnLoan(); }
  LoanedSamples(const LoanedSamples&) = delete;
  LoanedSamples& operator=(const LoanedSamples&) = delete;
  LoanedSamples(LoanedSamples&& other) noexcept
      : reader_(std::exchange(other.reader_, 0)),
        count_(std::exchange(other.count_, 0)),
        samples_(other.samples_),
        infos_(other.infos_) {}
  LoanedSamples& operator=(LoanedSamples&& other) noexcept {
    if (this != &other) {
      returnLoan();
      reader_ = std::exchange(other.reader_, 0);
      count_ = std::exchange(other.count_, 0);
      samples_ = other.samples_;
      infos_ = other.infos_;
    }
    return *this;
  }

  std::size_t size() const noexcept { return count_; }
  bool empty() const noexcept { return count_ == 0; }
  const T& operator[](std::size_t i) const noexcept { return *static_cast<const T*>(samples_[i]); }
  const dds_sample_info_t& info(std::size_t i) const noexcept { return infos_[i]; }
  /// Whether sample i carries data (false for instance-state-only notifications).
  bool validData(std::size_t i) const noexcept { return infos_[i].valid_data; }

  /// For Reader only: the raw arrays that dds_take fills, then adopt() with the count it returned.
  /// Only on an empty object (a fresh one): the arrays must not hold another loan.
  void** rawSamples() noexcept { return samples_.data(); }
  dds_sample_info_t* rawInfos() noexcept { return infos_.data(); }
  void adopt(dds_entity_t reader, std::size_t count) noexcept {
    reader_ = reader;
    count_ = count;
  }

 private:
  void returnLoan() noexcept {
    if (reader_ > 0 && count_ > 0) {
      (void)dds_return_loan(reader_, samples_.data(), static_cast<int32_t>(count_));
    }
    reader_ = 0;
    count_ = 0;
    samples_.fill(nullptr);
  }

  dds_entity_t reader_ = 0;
  std::size_t count_ = 0;
  std::array<void*, kMaxLoanedSamples> samples_{};
  std::array<dds_sample_info_t, kMaxLoanedSamples> infos_{};
};

}  // namespace divnav::dds
