#pragma once
// SIMULATION ONLY: hand-made scenes for the simulator's tests.

#include "divnav/sim/scene.hpp"

namespace divnav::sim::testing {

/// One 6 x 4 m living room, x in [0, 6], y in [0, 4], walls 0.05 m thick inside the rectangle,
/// floor and ceiling (2.5 m). Ids: 1 floor, 2 ceiling, 3 wall.
Scene makeEmptyRoom();

/// makeEmptyRoom() plus a table (id 4, top at z = 0.75 over [1, 2] x [1.5, 2.5]), a sofa (id 5,
/// seat top z = 0.45 over [4, 5.5] x [1.5, 2.4]), a remote on the table (id 6) and a remote on the
/// sofa (id 7), with their relations.
Scene makeTwoRemotesRoom();

/// Appends a one-box instance and returns its id.
std::uint32_t addBox(Scene& scene, const std::string& category, InstanceKind kind,
                     const Eigen::Vector3d& min_m, const Eigen::Vector3d& max_m, int room = 0);

}  // namespace divnav::sim::testing
