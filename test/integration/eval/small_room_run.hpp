#pragma once
// SIMULATION ONLY. The run settings of the end-to-end tests on the 6 x 4 m test room: a 128 x 128
// map of 64-dim features, 256 px images, the real-world protocol and a noise-free validator (the
// tests are about the method, not the validator's error rates).
#include "divnav/eval/episode_runner.hpp"

namespace divnav::eval::testing {

inline EpisodeRunConfig smallRoomRun(graph::MissionMethod method, std::uint64_t noise_seed,
                                     int step_budget) {
  EpisodeRunConfig c;
  c.method = method;
  c.protocol = Protocol::kRealWorld;
  c.map.grid.size_x = 128;
  c.map.grid.size_y = 128;
  c.map.feature_dim = 64;
  c.image_px = 256;
  c.step_budget = step_budget;
  c.validator_false_reject = 0.0;
  c.validator_false_accept = 0.0;
  c.noise_seed = noise_seed;  // detector and encoder noise
  return c;
}

}  // namespace divnav::eval::testing
