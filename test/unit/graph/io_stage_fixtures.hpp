#pragma once
// SIMULATION ONLY: header-only helpers for the sim / encode / detect / decompose / validate stage
// tests (test_graph globs *_test.cpp only, so this has no .cpp).

#include <memory>
#include <span>
#include <string>
#include <vector>

#include "divnav/dataflow/bus.hpp"
#include "divnav/dataflow/query_set_msg.hpp"
#include "divnav/dataflow/topics.hpp"
#include "divnav/perception/text_encoder.hpp"
#include "divnav/sim/scene.hpp"
#include "sim_test_scenes.hpp"

namespace divnav::graph::testing {

/// The simulator tests' room with a remote on a table (id 6) and one on a sofa (id 7)
/// (test/support/sim_test_scenes.hpp), shared as the stages take it.
inline std::shared_ptr<const sim::Scene> makeTwoRemotesRoom() {
  return std::make_shared<const sim::Scene>(sim::testing::makeTwoRemotesRoom());
}

/// Fills a query set message with `texts` embedded by `encoder`.
inline void fillQuerySet(dataflow::QuerySetMsg& msg, std::uint64_t query_id,
                         const std::vector<std::string>& texts, TextEncoder& encoder) {
  msg.query_id = query_id;
  msg.texts = texts;
  msg.embedding_dim = encoder.dim();
  msg.embeddings.assign(texts.size() * static_cast<std::size_t>(encoder.dim()), 0.0f);
  for (std::size_t i = 0; i < texts.size(); ++i) {
    (void)encoder.encode(texts[i], std::span<float>(msg.embeddings.data() + i * encoder.dim(),
                                                    static_cast<std::size_t>(encoder.dim())));
  }
  msg.decomposition.primary = texts.front();
  msg.decomposition.query_set = texts;
}

}  // namespace divnav::graph::testing
