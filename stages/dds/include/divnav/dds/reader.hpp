#pragma once
/// @file reader.hpp
/// Typed data reader: copying takes into caller storage, loaned takes, status getters.

#include <dds/dds.h>

#include <cstddef>
#include <cstdint>

#include "divnav/core/status.hpp"
#include "divnav/dds/dds_status.hpp"
#include "divnav/dds/entity.hpp"
#include "divnav/dds/participant.hpp"
#include "divnav/dds/sample.hpp"
#include "divnav/dds/topic.hpp"

namespace divnav::dds {

/// A reader of T. Takes are thread safe in Cyclone, but one Reader object is meant to be used by
/// one thread (its worker). Pass the listener at creation: one set later with dds_set_listener
/// misses events already pending in 0.10.2 (dds-notes.md sec. 1).
template <typename T>
class Reader : public Entity {
 public:
  Reader() = default;

  static Expected<Reader> create(const Participant& participant, const Topic<T>& topic,
                                 const dds_qos_t* qos = nullptr,
                                 const dds_listener_t* listener = nullptr) {
    if (Status s = requireValid(participant, "participant"); !s) return s;
    if (Status s = requireValid(topic, "topic"); !s) return s;
    const dds_entity_t handle =
        dds_create_reader(participant.handle(), topic.handle(), qos, listener);
    if (handle < 0) return statusFromDds(handle, "dds_create_reader('" + topic.name() + "')");
    return Reader(handle);
  }

  /// Takes the next sample that carries data into `out` (a copy; buffers in `out` are reused),
  /// skipping instance-state-only notifications (writer gone, disposed). true if one was taken,
  /// false if the cache holds no data. `info` receives the sample's info when one was taken.
  Expected<bool> takeNext(Sample<T>& out, dds_sample_info_t& info) const {
    for (;;) {
      void* buffer[1] = {out.ptr()};
      const dds_return_t n = dds_take(handle_, buffer, &info, 1, 1);
      if (n < 0) return statusFromDds(n, "dds_take");
      if (n == 0) return false;
      if (info.valid_data) return true;
    }
  }

  /// Takes everything in the cache and keeps the newest valid sample in `out` (latest-value input).
  /// Returns how many valid samples were taken; with 0, `out` holds no new data (a state-only
  /// notification may still have rewritten its key fields). `dropped_out` grows by the number of
  /// older valid samples discarded. "Newest" means newest of a single-instance topic or of a
  /// KEEP_LAST 1 reader's cache.
  Expected<std::size_t> takeLatest(Sample<T>& out, dds_sample_info_t& info,
                                   std::uint64_t& dropped_out) const {
    std::size_t taken = 0;
    for (;;) {
      Expected<bool> got = takeNext(out, info);
      if (!got) return got.status();
      if (!*got) break;
      ++taken;
    }
    if (taken > 1) dropped_out += taken - 1;
    return taken;
  }

  /// Zero-copy take of up to `max_samples` (<= kMaxLoanedSamples) samples, loaned from the cache.
  Expected<LoanedSamples<T>> takeLoaned(std::size_t max_samples = kMaxLoanedSamples) const {
    return loanedOp(max_samples, false);
  }
  /// Like takeLoaned but leaves the samples in the cache (marked read).
  Expected<LoanedSamples<T>> readLoaned(std::size_t max_samples = kMaxLoanedSamples) const {
    return loanedOp(max_samples, true);
  }

  Expected<dds_subscription_matched_status_t> subscriptionMatched() const {
    dds_subscription_matched_status_t s{};
    if (Status st = statusFromDds(dds_get_subscription_matched_status(handle_, &s),
                                  "dds_get_subscription_matched_status");
        !st)
      return st;
    return s;
  }
  Expected<dds_requested_deadline_missed_status_t> requestedDeadlineMissed() const {
    dds_requested_deadline_missed_status_t s{};
    if (Status st = statusFromDds(dds_get_requested_deadline_missed_status(handle_, &s),
                                  "dds_get_requested_deadline_missed_status");
        !st)
      return st;
    return s;
  }
  Expected<dds_liveliness_changed_status_t> livelinessChanged() const {
    dds_liveliness_changed_status_t s{};
    if (Status st = statusFromDds(dds_get_liveliness_changed_status(handle_, &s),
                                  "dds_get_liveliness_changed_status");
        !st)
      return st;
    return s;
  }
  Expected<dds_sample_rejected_status_t> sampleRejected() const {
    dds_sample_rejected_status_t s{};
    if (Status st = statusFromDds(dds_get_sample_rejected_status(handle_, &s),
                                  "dds_get_sample_rejected_status");
        !st)
      return st;
    return s;
  }
  Expected<dds_sample_lost_status_t> sampleLost() const {
    dds_sample_lost_status_t s{};
    if (Status st =
            statusFromDds(dds_get_sample_lost_status(handle_, &s), "dds_get_sample_lost_status");
        !st)
      return st;
    return s;
  }
  Expected<dds_requested_incompatible_qos_status_t> requestedIncompatibleQos() const {
    dds_requested_incompatible_qos_status_t s{};
    if (Status st = statusFromDds(dds_get_requested_incompatible_qos_status(handle_, &s),
                                  "dds_get_requested_incompatible_qos_status");
        !st)
      return st;
    return s;
  }

 private:
  explicit Reader(dds_entity_t handle) : Entity(handle) {}

  Expected<LoanedSamples<T>> loanedOp(std::size_t max_samples, bool keep) const {
    if (max_samples == 0 || max_samples > kMaxLoanedSamples) {
      return Status(ErrorCode::kInvalidArgument, "loaned take of " + std::to_string(max_samples) +
                                                     " samples: must be 1.." +
                                                     std::to_string(kMaxLoanedSamples));
    }
    LoanedSamples<T> loan;
    const auto max = static_cast<std::uint32_t>(max_samples);
    const dds_return_t n =
        keep ? dds_read(handle_, loan.rawSamples(), loan.rawInfos(), max_samples, max)
             : dds_take(handle_, loan.rawSamples(), loan.rawInfos(), max_samples, max);
    if (n < 0) return statusFromDds(n, keep ? "dds_read (loan)" : "dds_take (loan)");
    loan.adopt(handle_, static_cast<std::size_t>(n));
    return loan;
  }
};

}  // namespace divnav::dds
