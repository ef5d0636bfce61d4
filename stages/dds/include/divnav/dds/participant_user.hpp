#pragma once
/// @file participant_user.hpp
/// A stage that talks DDS itself, beyond its bridged topics (e.g. the ROS 2 ingest, which reads
/// the robot's own ROS 2 topics): the process host hands it the process's participant after
/// connect() and before start(). A stage without DDS (dds: {enabled: false}) never gets one, and
/// its start() should say it needs DDS.

#include "divnav/core/status.hpp"
#include "divnav/dds/participant.hpp"

namespace divnav::dds {

class ParticipantUser {
 public:
  virtual ~ParticipantUser() = default;
  /// Set-up thread; `participant` outlives the stage's last tick.
  virtual Status useParticipant(const Participant& participant) = 0;
};

}  // namespace divnav::dds
