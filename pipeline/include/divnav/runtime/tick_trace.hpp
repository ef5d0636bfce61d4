#pragma once
/// @file tick_trace.hpp
/// Per-frame tick times of one stage, for a timeline of where one frame's time goes (the
/// latency harness's Gantt chart, `divnav bench latency`). The stage's thread records, for every
/// tick after which the stage's last source frame changed, that frame's sequence number and the
/// tick's start and end (CLOCK_MONOTONIC, the clock of the frames' stamps). Fixed capacity: the
/// newest kCapacity entries are kept; record() never allocates.
///
/// One writer (the stage's thread). entries() is for after that thread stopped (the harness
/// reads it once the run is over); a reader racing the writer is not supported.

#include <array>
#include <cstdint>
#include <vector>

namespace divnav::runtime {

class TickTrace {
 public:
  static constexpr std::size_t kCapacity = 4096;

  struct Entry {
    std::uint64_t source_seq = 0;
    std::int64_t start_ns = 0;
    std::int64_t end_ns = 0;
  };

  void record(std::uint64_t source_seq, std::int64_t start_ns, std::int64_t end_ns) noexcept {
    entries_[count_ % kCapacity] = Entry{source_seq, start_ns, end_ns};
    ++count_;
  }
  /// The kept entries, oldest first.
  std::vector<Entry> entries() const;
  /// The first kept entry of `source_seq` (nullptr if none).
  const Entry* find(std::uint64_t source_seq) const noexcept;
  std::uint64_t recorded() const noexcept { return count_; }

 private:
  std::array<Entry, kCapacity> entries_{};
  std::uint64_t count_ = 0;
};

}  // namespace divnav::runtime
