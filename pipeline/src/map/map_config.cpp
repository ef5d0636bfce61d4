#include "divnav/map/map_config.hpp"

#include <cmath>
#include <sstream>
#include <string>

namespace divnav {

Status BeliefMapConfig::validate() const {
  const auto& g = grid;
  if (g.size_x <= 0 || g.size_y <= 0 || !(g.cell_size_m > 0.0) || !std::isfinite(g.cell_size_m)) {
    return Status{ErrorCode::kInvalidArgument,
                  "map grid must have positive size and cell size (got " +
                      std::to_string(g.size_x) + "x" + std::to_string(g.size_y) + " @ " +
                      std::to_string(g.cell_size_m) + " m)"};
  }
  if (g.cellCount() > (std::int64_t{1} << 30)) {
    return Status{ErrorCode::kInvalidArgument, "map grid is too large (> 2^30 cells)"};
  }
  if (feature_dim <= 0) {
    return Status{ErrorCode::kInvalidArgument,
                  "feature_dim must be positive: set it to the patch encoder's dimension"};
  }
  if (tile_size_cells <= 0 || tile_size_cells > 256) {
    return Status{ErrorCode::kInvalidArgument, "tile_size_cells must be in [1, 256]"};
  }
  return Status::ok();
}

BeliefMapConfig BeliefMapConfig::simulation() { return BeliefMapConfig{}; }

BeliefMapConfig BeliefMapConfig::realRobot() {
  BeliefMapConfig c;
  c.grid.size_x = 300;
  c.grid.size_y = 300;
  c.grid.cell_size_m = 0.2;
  c.occupied_threshold = 0.5;
  c.agent_radius_m = 0.32;
  return c;
}

std::string BeliefMapConfig::describe() const {
  std::ostringstream s;
  s << "grid " << grid.size_x << "x" << grid.size_y << " @ " << grid.cell_size_m
    << " m, f=" << feature_dim << ", tiles " << tile_size_cells << "x" << tile_size_cells
    << ", storage " << (storage == FeatureStorage::kFloat16 ? "float16" : "float32")
    << ", occupied > " << occupied_threshold << ", explored/checked variance < "
    << explored_variance << "/" << checked_variance << ", agent radius " << agent_radius_m << " m";
  return s.str();
}

}  // namespace divnav
