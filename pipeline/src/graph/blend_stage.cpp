#include "divnav/graph/blend_stage.hpp"

#include <algorithm>

#include "divnav/dataflow/topics.hpp"

namespace divnav::graph {

using namespace dataflow;

BlendStage::BlendStage(std::string name, const BlendStageConfig& config)
    : Stage(std::move(name)), config_(config) {}

Status BlendStage::connect(Bus& bus) {
  if (Status s = bus.subscribe(similarity_, topics::kSimilarity, Delivery::kQueue); !s) return s;
  return bus.advertise(out_, topics::kCombined, name());
}

void BlendStage::tick(const TickContext& ctx) {
  const std::uint64_t lost_before = similarity_.dropped();
  int x0 = 0, y0 = 0, x1 = 0, y1 = 0;
  bool any = false;
  bool full = false;
  MsgHeader header;
  while (auto m = similarity_.take()) {
    if (Status st = m->validate(); !st) {
      reject("similarity window", st);
      continue;
    }
    const bool other_query = m->query_id != query_id_ || m->layers != layers_ ||
                             m->grid_size_x != size_x_ || m->grid_size_y != size_y_;
    if (other_query) {
      if (!m->full) continue;  // a new query (or a late start) begins with a full window
      query_id_ = m->query_id;
      layers_ = m->layers;
      size_x_ = m->grid_size_x;
      size_y_ = m->grid_size_y;
      dense_.assign(static_cast<std::size_t>(layers_) * size_x_ * size_y_, 0.0f);
      combined_.assign(static_cast<std::size_t>(size_x_) * size_y_, 0.0f);
      complete_ = true;
      any = false;  // earlier windows of this tick belonged to the old query
    }
    header = m->header;
    const CellWindow& w = m->window;
    if (w.cells() == 0) {  // a frame without changes: passed on as an empty window
      if (!any) x0 = y0 = x1 = y1 = 0;
      any = true;
      continue;
    }
    applyWindow(*m, dense_);
    if (!any || x1 == x0 || y1 == y0) {
      x0 = w.x_begin, y0 = w.y_begin, x1 = w.x_begin + w.size_x, y1 = w.y_begin + w.size_y;
      full = false;
    } else {
      x0 = std::min(x0, w.x_begin), y0 = std::min(y0, w.y_begin);
      x1 = std::max(x1, w.x_begin + w.size_x), y1 = std::max(y1, w.y_begin + w.size_y);
    }
    full = full || m->full;
    any = true;
  }
  lost("similarity windows", similarity_.dropped() - lost_before);
  if (!any || !complete_) return;
  (void)noteInputAge(header, ctx.now_ns, "similarity window");

  // S_comb over the window, row by row (the kernel blends contiguous runs), kept even when no
  // buffer is free to publish it: the dense S_comb never goes stale.
  const std::size_t cells = static_cast<std::size_t>(size_x_) * size_y_;
  const std::size_t width = static_cast<std::size_t>(x1 - x0);
  row_ptrs_.resize(layers_);
  for (int iy = y0; iy < y1; ++iy) {
    const std::size_t offset = static_cast<std::size_t>(iy) * size_x_ + x0;
    for (int l = 0; l < layers_; ++l) row_ptrs_[l] = dense_.data() + l * cells + offset;
    blendMinMax(row_ptrs_.data(), layers_, width, config_.alpha, combined_.data() + offset);
  }
  Loan<MapWindowMsg> msg = out_.loan();
  if (!msg) {
    lost("combined-map buffers (pool exhausted)", 1);
    return;
  }
  msg->header = header;
  msg->query_id = query_id_;
  msg->grid_size_x = size_x_;
  msg->grid_size_y = size_y_;
  msg->window = CellWindow{x0, y0, x1 - x0, y1 - y0};
  msg->layers = 1;
  msg->alpha = config_.alpha;
  msg->full = full;
  msg->values.resize(static_cast<std::size_t>(msg->window.cells()));
  (void)copyWindowOut(combined_.data(), size_x_, msg->window, msg->values.data());
  health().setLastSourceSeq(header.source_seq);
  out_.publish(std::move(msg));
}

}  // namespace divnav::graph
