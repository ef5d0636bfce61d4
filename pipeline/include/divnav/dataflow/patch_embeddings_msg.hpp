#pragma once
/// @file patch_embeddings_msg.hpp
/// The patch grid an encoder produced for one observation (header.source_seq = the observation's).

#include <vector>

#include "divnav/core/patch_grid.hpp"
#include "divnav/core/status.hpp"
#include "divnav/dataflow/msg_header.hpp"

namespace divnav::dataflow {

struct PatchEmbeddingsMsg {
  MsgHeader header;
  int rows = 0;
  int cols = 0;
  int dim = 0;
  std::vector<float> data;  ///< rows x cols x dim, row-major, dim contiguous.

  PatchGridView view() const noexcept;
  /// Positive sizes that agree with data.size(), finite values.
  Status validate() const;
};

}  // namespace divnav::dataflow
