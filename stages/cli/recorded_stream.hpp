#pragma once
// The input of `divnav bench latency --replay FILE`: the frames of an MCAP recording (divnav
// record, divnav demo --record) instead of the synthetic stream, so two runs see the same input.
// A frame is the observation, patch embeddings and pose of one source frame (matched by
// source_seq); frames missing one of the three are left out.
#include <memory>
#include <string>
#include <vector>

#include "divnav/core/status.hpp"
#include "divnav/dataflow/observation_msg.hpp"
#include "divnav/dataflow/patch_embeddings_msg.hpp"
#include "divnav/dataflow/pose_msg.hpp"

namespace divnav::cli {

struct RecordedFrame {
  dataflow::ObservationMsg observation;
  dataflow::PatchEmbeddingsMsg patches;
  dataflow::PoseMsg pose;
};

/// Up to `max_frames` frames, in source order. Each sample is decoded as a bridge decodes it
/// (dds::deserializeSample, then the topic's codec: the same checks as a live sample); one that
/// fails is an error naming the frame. kInvalidArgument if the file has no whole frame.
/// `cyclone_xml`: the Cyclone config of the private domain the decoding topics are made in.
Expected<std::vector<RecordedFrame>> loadRecordedFrames(const std::string& path,
                                                        const std::string& cyclone_xml,
                                                        int max_frames);

}  // namespace divnav::cli
