#pragma once
/// @file writer.hpp
/// Typed data writer: write, timestamped write, dispose, writer-side loans, status getters.

#include <dds/dds.h>
#include <dds/ddsc/dds_loan_api.h>

#include <cstdint>
#include <utility>

#include "divnav/core/status.hpp"
#include "divnav/dds/dds_status.hpp"
#include "divnav/dds/entity.hpp"
#include "divnav/dds/participant.hpp"
#include "divnav/dds/topic.hpp"

namespace divnav::dds {

template <typename T>
class Writer;

/// A sample buffer loaned from a writer (fixed-size types with shared memory only). Publish it
/// with Writer::writeLoan; if it is dropped unpublished, it is returned to the writer. Move-only.
template <typename T>
class WriterLoan {
 public:
  WriterLoan() = default;
  ~WriterLoan() {
    if (writer_ > 0 && sample_ != nullptr) {
      void* p = sample_;
      (void)dds_return_loan(writer_, &p, 1);
    }
  }
  WriterLoan(const WriterLoan&) = delete;
  WriterLoan& operator=(const WriterLoan&) = delete;
  WriterLoan(WriterLoan&& other) noexcept
      : writer_(std::exchange(other.writer_, 0)), sample_(std::exchange(other.sample_, nullptr)) {}
  WriterLoan& operator=(WriterLoan&&) = delete;

  T* operator->() noexcept { return sample_; }
  T& get() noexcept { return *sample_; }

 private:
  friend class Writer<T>;
  WriterLoan(dds_entity_t writer, T* sample) : writer_(writer), sample_(sample) {}
  dds_entity_t writer_ = 0;
  T* sample_ = nullptr;
};

/// A writer of T. Cyclone's writes are thread safe; a reliable write blocks up to the reliability
/// max_blocking_time when the peers' buffers are full, then returns kTimeout.
template <typename T>
class Writer : public Entity {
 public:
  Writer() = default;

  static Expected<Writer> create(const Participant& participant, const Topic<T>& topic,
                                 const dds_qos_t* qos = nullptr,
                                 const dds_listener_t* listener = nullptr) {
    if (Status s = requireValid(participant, "participant"); !s) return s;
    if (Status s = requireValid(topic, "topic"); !s) return s;
    const dds_entity_t handle =
        dds_create_writer(participant.handle(), topic.handle(), qos, listener);
    if (handle < 0) return statusFromDds(handle, "dds_create_writer('" + topic.name() + "')");
    return Writer(handle);
  }

  /// Serialises and sends. A sequence or string longer than its IDL bound is refused here
  /// (kInvalidArgument) and nothing is sent.
  Status write(const T& sample) const {
    return statusFromDds(dds_write(handle_, &sample), "dds_write");
  }
  /// Same with an explicit source timestamp (replay on a virtual clock), nanoseconds.
  Status writeTimestamped(const T& sample, dds_time_t source_time_ns) const {
    return statusFromDds(dds_write_ts(handle_, &sample, source_time_ns), "dds_write_ts");
  }
  /// Disposes the instance whose key fields `sample` holds.
  Status dispose(const T& sample) const {
    return statusFromDds(dds_dispose(handle_, &sample), "dds_dispose");
  }

  /// Blocks until every matched reliable reader acknowledged all samples written so far, or
  /// timeout_ms passes (kTimeout). Use before a process exits so its last samples are delivered.
  Status waitForAcks(std::int64_t timeout_ms) const {
    return statusFromDds(dds_wait_for_acks(handle_, DDS_MSECS(timeout_ms)), "dds_wait_for_acks");
  }

  /// Whether writer loans work here (Cyclone needs shared memory for them in 0.10.2).
  bool loanAvailable() const noexcept { return dds_is_loan_available(handle_); }
  /// Loans a sample buffer from the writer; kInvalidArgument when loans are unavailable.
  Expected<WriterLoan<T>> loan() const {
    void* p = nullptr;
    if (!loanAvailable()) {
      return Status(ErrorCode::kInvalidArgument,
                    "writer loans need a fixed-size type and shared memory (iceoryx) enabled");
    }
    if (Status s = statusFromDds(dds_loan_sample(handle_, &p), "dds_loan_sample"); !s) return s;
    return WriterLoan<T>(handle_, static_cast<T*>(p));
  }
  /// Publishes a loaned sample; the loan is consumed whether or not the write succeeds.
  Status writeLoan(WriterLoan<T>&& loan) const {
    T* p = std::exchange(loan.sample_, nullptr);
    loan.writer_ = 0;
    return statusFromDds(dds_write(handle_, p), "dds_write (loan)");
  }

  Expected<dds_publication_matched_status_t> publicationMatched() const {
    dds_publication_matched_status_t s{};
    if (Status st = statusFromDds(dds_get_publication_matched_status(handle_, &s),
                                  "dds_get_publication_matched_status");
        !st)
      return st;
    return s;
  }
  Expected<dds_offered_deadline_missed_status_t> offeredDeadlineMissed() const {
    dds_offered_deadline_missed_status_t s{};
    if (Status st = statusFromDds(dds_get_offered_deadline_missed_status(handle_, &s),
                                  "dds_get_offered_deadline_missed_status");
        !st)
      return st;
    return s;
  }
  Expected<dds_liveliness_lost_status_t> livelinessLost() const {
    dds_liveliness_lost_status_t s{};
    if (Status st = statusFromDds(dds_get_liveliness_lost_status(handle_, &s),
                                  "dds_get_liveliness_lost_status");
        !st)
      return st;
    return s;
  }
  Expected<dds_offered_incompatible_qos_status_t> offeredIncompatibleQos() const {
    dds_offered_incompatible_qos_status_t s{};
    if (Status st = statusFromDds(dds_get_offered_incompatible_qos_status(handle_, &s),
                                  "dds_get_offered_incompatible_qos_status");
        !st)
      return st;
    return s;
  }

 private:
  explicit Writer(dds_entity_t handle) : Entity(handle) {}
};

}  // namespace divnav::dds
