#pragma once
/// @file triple_buffer.hpp
/// Latest-value channel between one writer thread and one reader thread (no queue, no lock).

#include <array>
#include <atomic>
#include <cstdint>

namespace divnav::runtime {

/// Three buffers of T: the writer fills its back buffer and publishes it; the reader takes the most
/// recently published one. Values the reader never took are overwritten (latest-value semantics,
/// counted by the writer as overwritten). Neither side ever waits for the other.
///
/// State: the writer owns `back_`, the reader owns `front_`, and the third index plus a "fresh" bit
/// live in ONE atomic byte `middle_` that both sides exchange. Buffers are allocated in the object
/// (three T's): nothing is allocated after construction.
///
/// Thread safety: writeBuffer/publish/overwrittenCount from the writer only; update/readBuffer from
/// the reader only.
template <typename T>
class TripleBuffer {
 public:
  TripleBuffer() = default;
  /// All three buffers start as copies of `initial` (e.g. pre-sized vectors).
  explicit TripleBuffer(const T& initial) : buffers_{initial, initial, initial} {}
  TripleBuffer(const TripleBuffer&) = delete;
  TripleBuffer& operator=(const TripleBuffer&) = delete;

  /// Writer only: the buffer to fill next. Its content is whatever was in it before (a value
  /// published some time ago), so the writer must write every field it publishes.
  T& writeBuffer() noexcept { return buffers_[back_]; }

  /// Writer only: publishes writeBuffer(). Returns true if this replaced a value the reader had not
  /// taken yet (that value is dropped).
  bool publish() noexcept {
    // acq_rel exchange:
    //  release - our writes into buffers_[back_] happen-before the reader's acquire of this value
    //            (in update()), so the reader sees the complete buffer;
    //  acquire - the index we get back may be the reader's former front buffer, released by its
    //            exchange in update(): its reads of that buffer happen-before our next writes.
    const std::uint8_t previous =
        middle_.exchange(static_cast<std::uint8_t>(back_ | kFreshBit), std::memory_order_acq_rel);
    back_ = previous & kIndexMask;
    const bool overwritten = (previous & kFreshBit) != 0;
    if (overwritten) ++overwritten_;
    return overwritten;
  }

  /// Writer only: how many published values were overwritten before the reader took them.
  /// (Single-writer counter: a plain integer, never touched by the reader.)
  std::uint64_t overwrittenCount() const noexcept { return overwritten_; }

  /// Reader only: makes the newest published value current. false if nothing new was published
  /// since the last update (readBuffer() is unchanged).
  bool update() noexcept {
    // relaxed: only a hint to avoid a needless exchange; the exchange below is what synchronises.
    if ((middle_.load(std::memory_order_relaxed) & kFreshBit) == 0) return false;
    // acq_rel exchange:
    //  acquire - pairs with the writer's release in publish(): its writes of that buffer
    //            happen-before our reads via readBuffer();
    //  release - our reads of the old front buffer happen-before the writer's acquire when it gets
    //            this index back and starts overwriting it.
    const std::uint8_t previous = middle_.exchange(front_, std::memory_order_acq_rel);
    front_ = previous & kIndexMask;
    return true;
  }

  /// Reader only: the value made current by the last successful update() (initial value before).
  const T& readBuffer() const noexcept { return buffers_[front_]; }
  T& readBuffer() noexcept { return buffers_[front_]; }

 private:
  static constexpr std::uint8_t kIndexMask = 0x03;
  static constexpr std::uint8_t kFreshBit = 0x04;
  static_assert(std::atomic<std::uint8_t>::is_always_lock_free);

  std::array<T, 3> buffers_{};
  alignas(64) std::atomic<std::uint8_t> middle_{1};  // index 1, not fresh
  alignas(64) std::uint8_t back_ = 0;                // writer-private
  std::uint64_t overwritten_ = 0;                    // writer-private
  alignas(64) std::uint8_t front_ = 2;               // reader-private
};

}  // namespace divnav::runtime
