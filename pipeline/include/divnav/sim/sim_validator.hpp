#pragma once
/// @file sim_validator.hpp
/// SIMULATION ONLY. A simulated validator standing in for the LVLM (paper section III-E, step V).
///
/// Ground truth: (1) primary_present = an instance of the primary target's category (with the
/// fine-grained name, when the primary is one: "mantel clock" is not any clock) covers at least
/// min_pixels of the label image inside the request box (grown by box_margin on each side);
/// (2) constraint_holds = for one such instance its colour/material/size match the primary's
/// attribute words and every constraint the instruction states (statedConstraints(): explicit
/// targets with a relation, proximity or not: "on", "in", "not in", ...) holds in the scene's
/// recorded relations (scene_relations.hpp); true when there is no constraint. Inferred places
/// and implied objects are not constraints (they only steer the search). Constraints the
/// simulator does not understand are skipped and named in the reason.
/// Then noise: a true confirmation is turned into a rejection with false_reject_rate, a rejection
/// into a confirmation with false_accept_rate (seeded).

#include <cstdint>

#include "divnav/language/validator.hpp"
#include "divnav/sim/scene.hpp"
#include "divnav/sim/sim_random.hpp"

namespace divnav::sim {

struct SimValidatorConfig {
  double false_reject_rate = 0.1;
  double false_accept_rate = 0.05;
  int min_pixels = 20;
  double box_margin = 0.1;  ///< Fraction of the box size added on each side.
  std::uint64_t seed = 11;

  Status validate() const;
};

class SimValidator final : public Validator {
 public:
  /// The scene must outlive the validator.
  static Expected<SimValidator> create(const Scene& scene, const SimValidatorConfig& config);

  /// Noisy answer. kInvalidArgument without labels, with an empty box or one outside the image.
  /// NOT thread safe (random stream).
  Expected<ValidationResult> validate(const ValidationRequest& request) override;

  /// The noise-free answer (same checks). Thread safe.
  Expected<ValidationResult> groundTruth(const ValidationRequest& request) const;

 private:
  SimValidator(const Scene& scene, const SimValidatorConfig& config);
  const Scene* scene_;
  SimValidatorConfig config_;
  SimRandom rng_;
};

}  // namespace divnav::sim
