#include "divnav/nav/consensus_filter.hpp"

#include <algorithm>
#include <cmath>
#include <functional>

namespace divnav::nav {

Expected<std::optional<float>> topPercentThreshold(std::span<const float> s_comb,
                                                   std::span<const std::uint8_t> observed,
                                                   double top_percent,
                                                   std::vector<float>& scratch) {
  if (s_comb.size() != observed.size()) {
    return Status{ErrorCode::kSizeMismatch, "s_comb has " + std::to_string(s_comb.size()) +
                                                " cells but observed has " +
                                                std::to_string(observed.size())};
  }
  if (!(top_percent > 0.0 && top_percent <= 100.0)) {
    return Status{ErrorCode::kInvalidArgument, "top_percent must be in (0, 100]"};
  }
  scratch.clear();
  for (std::size_t i = 0; i < s_comb.size(); ++i) {
    if (!observed[i]) continue;
    if (!std::isfinite(s_comb[i])) {
      return Status{ErrorCode::kNonFinite, "s_comb is not finite at an observed cell"};
    }
    scratch.push_back(s_comb[i]);
  }
  if (scratch.empty()) return std::optional<float>{};
  const auto n = static_cast<double>(scratch.size());
  const auto k =
      std::max<std::size_t>(1, static_cast<std::size_t>(std::ceil(n * top_percent / 100.0 - 1e-9)));
  auto kth = scratch.begin() + static_cast<std::ptrdiff_t>(std::min(k, scratch.size()) - 1);
  std::nth_element(scratch.begin(), kth, scratch.end(), std::greater<float>());
  return std::optional<float>{*kth};
}

bool passesConsensus(bool detector_fired, CellIndex cell, const GridGeometry& grid,
                     std::span<const float> s_comb, std::span<const std::uint8_t> observed,
                     std::optional<float> threshold) noexcept {
  if (!detector_fired || !threshold || !grid.contains(cell)) return false;
  const auto cells = static_cast<std::size_t>(grid.cellCount());
  if (s_comb.size() != cells || observed.size() != cells) return false;
  const auto i = static_cast<std::size_t>(grid.linear(cell));
  return observed[i] != 0 && s_comb[i] >= *threshold;
}

ConsensusFilter::ConsensusFilter(double top_percent, std::size_t reserve_cells)
    : top_percent_(top_percent > 0.0 && top_percent <= 100.0 ? top_percent : 5.0) {
  scratch_.reserve(reserve_cells);
}

Status ConsensusFilter::update(std::span<const float> s_comb,
                               std::span<const std::uint8_t> observed) {
  auto t = topPercentThreshold(s_comb, observed, top_percent_, scratch_);
  if (!t) return t.status();
  threshold_ = *t;
  return Status::ok();
}

}  // namespace divnav::nav
