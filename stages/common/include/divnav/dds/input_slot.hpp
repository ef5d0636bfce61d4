#pragma once
/// @file input_slot.hpp
/// Latest-value input of a fixed-rate stage. Cyclone's listener thread takes each new sample into
/// the writer side of a triple buffer; the stage's worker picks up the newest one at its tick.
/// No mutex between the two sides, no allocation once the sample buffers have grown to size.

#include <dds/dds.h>

#include <atomic>
#include <memory>

#include "divnav/core/status.hpp"
#include "divnav/dds/dds_status.hpp"
#include "divnav/dds/listener.hpp"
#include "divnav/dds/participant.hpp"
#include "divnav/dds/reader.hpp"
#include "divnav/dds/sample.hpp"
#include "divnav/dds/topic.hpp"
#include "divnav/runtime/stage_health.hpp"
#include "divnav/runtime/triple_buffer.hpp"

namespace divnav::dds {

/// One input topic of a stage. The listener (data_available) is the single producer of the triple
/// buffer: Cyclone runs the listener callbacks of one reader one at a time (remote data: its
/// receive thread; a writer in this process: inside that dds_write). A second concurrent callback
/// would break the single-producer rule; it is detected and counted (concurrentCallbacks()), and
/// its samples are left in the reader cache for the next callback instead of being touched.
///
/// Counters go to `health`: inputs overwritten before the worker took them -> dropped; inputs the
/// validator refused -> rejected. Pinned in memory (the listener holds its address): create()
/// returns a unique_ptr.
template <typename T>
class InputSlot {
 public:
  /// Content check run on the listener thread for each sample (e.g. sizes agree); a non-ok Status
  /// rejects the sample. A plain function pointer: no allocation, no captures.
  using Validator = Status (*)(const T& sample);

  /// `health` may be null; `validate` may be null (accept everything).
  static Expected<std::unique_ptr<InputSlot>> create(const Participant& participant,
                                                     const Topic<T>& topic, const dds_qos_t* qos,
                                                     runtime::StageHealth* health,
                                                     Validator validate = nullptr) {
    std::unique_ptr<InputSlot> slot(new InputSlot(health, validate));
    Listener listener(slot.get());
    listener.onDataAvailable(&InputSlot::onDataAvailable);
    // The listener is passed at creation: one set later misses pending data in 0.10.2.
    auto reader = Reader<T>::create(participant, topic, qos, listener.get());
    if (!reader) return reader.status();
    slot->reader_ = std::move(*reader);
    return slot;
  }

  InputSlot(const InputSlot&) = delete;
  InputSlot& operator=(const InputSlot&) = delete;
  ~InputSlot() { reader_.reset(); }  // stop callbacks before the buffers go

  /// Worker thread only: the newest accepted sample published since the previous call, or nullptr
  /// if none arrived. The pointer stays valid until the next call.
  const T* takeLatest() noexcept {
    if (!buffer_.update()) return nullptr;
    have_current_ = true;
    return &buffer_.readBuffer().get();
  }

  /// Worker thread only: the sample returned by the last successful takeLatest (stale or not);
  /// nullptr before the first one.
  const T* current() const noexcept {
    return have_current_ ? &buffer_.readBuffer().get() : nullptr;
  }

  const Reader<T>& reader() const noexcept { return reader_; }
  /// Accepted samples so far (listener-side count; relaxed, statistics only).
  std::uint64_t accepted() const noexcept { return accepted_.load(std::memory_order_relaxed); }
  std::uint64_t concurrentCallbacks() const noexcept {
    return concurrent_.load(std::memory_order_relaxed);
  }

 private:
  InputSlot(runtime::StageHealth* health, Validator validate)
      : health_(health), validate_(validate) {}

  static void onDataAvailable(dds_entity_t reader, void* arg) {
    auto* self = static_cast<InputSlot*>(arg);
    // acquire/release on the guard: a callback that finds it free also sees everything the
    // previous callback wrote to the producer-side state (back buffer index, counters).
    if (self->in_callback_.exchange(true, std::memory_order_acquire)) {
      self->concurrent_.fetch_add(1, std::memory_order_relaxed);
      return;
    }
    for (;;) {
      Sample<T>& back = self->buffer_.writeBuffer();
      void* buf[1] = {back.ptr()};
      dds_sample_info_t info{};
      const dds_return_t n = dds_take(reader, buf, &info, 1, 1);
      if (n <= 0) break;
      if (!info.valid_data) continue;  // writer gone / disposed: a state change, no data
      if (self->validate_ != nullptr && !self->validate_(back.get()).isOk()) {
        if (self->health_ != nullptr) self->health_->addRejected(1);
        continue;  // the back buffer is simply overwritten by the next sample
      }
      self->accepted_.fetch_add(1, std::memory_order_relaxed);
      if (self->buffer_.publish() && self->health_ != nullptr) self->health_->addDropped(1);
    }
    self->in_callback_.store(false, std::memory_order_release);
  }

  runtime::TripleBuffer<Sample<T>> buffer_;
  runtime::StageHealth* health_;
  Validator validate_;
  std::atomic<bool> in_callback_{false};
  std::atomic<std::uint64_t> accepted_{0};
  std::atomic<std::uint64_t> concurrent_{0};
  bool have_current_ = false;
  Reader<T> reader_;  // last member: destroyed (callbacks stopped) first
};

}  // namespace divnav::dds
