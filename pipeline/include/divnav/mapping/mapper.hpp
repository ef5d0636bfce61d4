#pragma once
/// @file mapper.hpp
/// The map in one object, in the manner of nvblox's Mapper: the layers (the belief map), the
/// integrator that turns a posed RGB-D frame into cell measurements (stateless apart from its
/// scratch), and the similarity over the map (S_i, S_int, S_comb for the current query set).
/// For code that holds the whole map in one place: the map-rgbd job, the tests' reference
/// computation, the map benchmarks.
///
/// The dataflow graph runs the same three parts as stages, so that each can be its own process
/// (docs/architecture.md): integrate (the integrator), update (the belief map, with the same
/// first-frame footprint rule), query (the similarity over a replica of the map's tiles, S_comb
/// blended there once). Mapper and the graph give bitwise equal maps on the same frames
/// (test/unit/graph/core_stages_test.cpp).

#include <cstdint>
#include <span>

#include "divnav/core/status.hpp"
#include "divnav/integrators/feature_integrator.hpp"
#include "divnav/integrators/integration_config.hpp"
#include "divnav/map/belief_map.hpp"
#include "divnav/map/cell_measurements.hpp"
#include "divnav/map/map_config.hpp"
#include "divnav/query/blend.hpp"
#include "divnav/query/similarity_engine.hpp"

namespace divnav {

struct MapperConfig {
  BeliefMapConfig map = BeliefMapConfig::simulation();
  IntegrationConfig integration = IntegrationConfig::simulation();
  float alpha = kDefaultBlendAlpha;  ///< S_comb = alpha min_i S_i + (1 - alpha) max_i S_i.
  /// OneMap's first-frame footprint bonus (BeliefMap::addFootprintBonus) on the first frame
  /// fused; footprint_bonus 0: none (a recorded sequence that does not start at the robot).
  double footprint_half_size_m = 1.0;
  float footprint_bonus = 10.0f;
};

/// NOT thread safe: one owner.
class Mapper {
 public:
  /// kInvalidArgument on a bad map config or alpha outside [0, 1].
  static Expected<Mapper> create(const MapperConfig& config);

  /// One posed frame: integrated into cell measurements and fused. A frame the integrator or
  /// the map refuses changes nothing and gives its error.
  Status integrateFrame(const FrameInput& frame);
  /// Measurements made elsewhere (an integrate stage): fused, the first with the footprint
  /// bonus.
  Status fuse(const CellMeasurements& measurements);
  /// A new query: the searched map C starts empty (as the update stage does).
  void resetChecked() { map_.resetChecked(); }

  /// The query set (SimilarityEngine::setQueries); the next updateSimilarity() is a full pass.
  Status setQueries(std::span<const float> embeddings, int count) {
    return similarity_.setQueries(embeddings, count);
  }
  /// S_i and S_comb brought up to date with the cells fused since the last call.
  SimilarityUpdateStats updateSimilarity() { return similarity_.update(map_); }

  const MapperConfig& config() const noexcept { return config_; }
  const BeliefMap& map() const noexcept { return map_; }
  BeliefMap& map() noexcept { return map_; }  ///< For loading a checkpoint into it.
  const SimilarityEngine& similarity() const noexcept { return similarity_; }
  const FeatureIntegrator& integrator() const noexcept { return integrator_; }
  /// The measurements of the last frame integrateFrame() took.
  const CellMeasurements& lastMeasurements() const noexcept { return measurements_; }
  std::uint64_t framesFused() const noexcept { return frames_fused_; }

 private:
  Mapper(const MapperConfig& config, BeliefMap map);

  MapperConfig config_;
  BeliefMap map_;
  FeatureIntegrator integrator_;
  SimilarityEngine similarity_;
  CellMeasurements measurements_;
  std::uint64_t frames_fused_ = 0;
};

}  // namespace divnav
