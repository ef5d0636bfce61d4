#include "divnav/graph/query_inbox.hpp"

#include <algorithm>

namespace divnav::graph {

void QueryInbox::collect(dataflow::Subscription<dataflow::QuerySetMsg>& in) {
  while (auto q = in.take()) {
    const std::uint64_t id = q->query_id;
    newest_received_ = std::max(newest_received_, id);
    if (id <= applied_id_) continue;  // stale or repeated
    if (!pending_.empty() && pending_.back()->query_id >= id) {
      // Out of order (cannot happen on one topic; be safe): keep the list ascending.
      auto it = std::find_if(pending_.begin(), pending_.end(),
                             [&](const auto& p) { return p->query_id >= id; });
      if ((*it)->query_id == id) continue;
      if (pending_.size() < kMaxPending) pending_.insert(it, std::move(q));
      continue;
    }
    if (pending_.size() == kMaxPending) pending_.erase(pending_.begin());
    pending_.push_back(std::move(q));
  }
}

const dataflow::QuerySetMsg* QueryInbox::next(std::uint64_t epoch, bool by_input) {
  if (pending_.empty()) return nullptr;
  std::size_t n = pending_.size();  // the sets that apply: a prefix of the ascending list
  if (by_input && epoch != 0) {     // epoch 0: not known (a robot's camera): the newest applies
    n = 0;
    while (n < pending_.size() && pending_[n]->query_id <= epoch) ++n;
    if (n == 0) return nullptr;
  }
  applied_ = std::move(pending_[n - 1]);
  applied_id_ = applied_->query_id;
  pending_.erase(pending_.begin(), pending_.begin() + static_cast<std::ptrdiff_t>(n));
  return applied_.get();
}

}  // namespace divnav::graph
