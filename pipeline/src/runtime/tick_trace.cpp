#include "divnav/runtime/tick_trace.hpp"

namespace divnav::runtime {

std::vector<TickTrace::Entry> TickTrace::entries() const {
  std::vector<Entry> out;
  const std::uint64_t first = count_ > kCapacity ? count_ - kCapacity : 0;
  out.reserve(static_cast<std::size_t>(count_ - first));
  for (std::uint64_t i = first; i < count_; ++i) out.push_back(entries_[i % kCapacity]);
  return out;
}

const TickTrace::Entry* TickTrace::find(std::uint64_t source_seq) const noexcept {
  const std::uint64_t first = count_ > kCapacity ? count_ - kCapacity : 0;
  for (std::uint64_t i = first; i < count_; ++i) {
    if (entries_[i % kCapacity].source_seq == source_seq) return &entries_[i % kCapacity];
  }
  return nullptr;
}

}  // namespace divnav::runtime
