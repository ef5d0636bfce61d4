#pragma once
/// @file listener.hpp
/// Owner of a dds_listener_t. Callbacks run on Cyclone's threads (inside dds_write for a writer in
/// the same process, on the receive thread otherwise): they must only hand the sample over (e.g.
/// into a lock-free ring) and return.

#include <dds/dds.h>

#include <memory>

namespace divnav::dds {

/// Move-only. Configure before passing it to a create() call; NOT thread safe.
class Listener {
 public:
  /// `arg` is passed to every callback.
  explicit Listener(void* arg) : listener_(dds_create_listener(arg)) {}

  Listener& onDataAvailable(dds_on_data_available_fn fn) {
    dds_lset_data_available(listener_.get(), fn);
    return *this;
  }
  Listener& onRequestedDeadlineMissed(dds_on_requested_deadline_missed_fn fn) {
    dds_lset_requested_deadline_missed(listener_.get(), fn);
    return *this;
  }
  Listener& onLivelinessChanged(dds_on_liveliness_changed_fn fn) {
    dds_lset_liveliness_changed(listener_.get(), fn);
    return *this;
  }
  Listener& onSubscriptionMatched(dds_on_subscription_matched_fn fn) {
    dds_lset_subscription_matched(listener_.get(), fn);
    return *this;
  }
  Listener& onSampleRejected(dds_on_sample_rejected_fn fn) {
    dds_lset_sample_rejected(listener_.get(), fn);
    return *this;
  }

  const dds_listener_t* get() const noexcept { return listener_.get(); }

 private:
  struct Deleter {
    void operator()(dds_listener_t* l) const noexcept { dds_delete_listener(l); }
  };
  std::unique_ptr<dds_listener_t, Deleter> listener_;
};

}  // namespace divnav::dds
