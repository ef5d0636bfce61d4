#include "divnav/mapping/mapper.hpp"

namespace divnav {

Expected<Mapper> Mapper::create(const MapperConfig& config) {
  if (!(config.alpha >= 0.0f && config.alpha <= 1.0f)) {
    return Status(ErrorCode::kInvalidArgument, "mapper: alpha must be in [0, 1]");
  }
  if (!(config.footprint_bonus >= 0.0f) || !(config.footprint_half_size_m >= 0.0)) {
    return Status(ErrorCode::kInvalidArgument, "mapper: the footprint bonus and size must be >= 0");
  }
  auto map = BeliefMap::create(config.map);
  if (!map) return map.status();
  return Mapper(config, std::move(*map));
}

Mapper::Mapper(const MapperConfig& config, BeliefMap map)
    : config_(config),
      map_(std::move(map)),
      integrator_(config.map.grid, config.map.feature_dim, config.integration),
      similarity_(config.map, config.alpha) {}

Status Mapper::integrateFrame(const FrameInput& frame) {
  if (Status s = integrator_.integrate(frame, measurements_); !s) return s;
  return fuse(measurements_);
}

Status Mapper::fuse(const CellMeasurements& m) {
  if (Status s = map_.integrate(m); !s) return s;
  if (frames_fused_ == 0 && config_.footprint_bonus > 0.0f) {
    (void)map_.addFootprintBonus(m.camera_x_m, m.camera_y_m, config_.footprint_half_size_m,
                                 config_.footprint_bonus);
  }
  ++frames_fused_;
  return Status::ok();
}

}  // namespace divnav
