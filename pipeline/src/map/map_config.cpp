#include "divnav/map/map_config.hpp"

#include <sstream>

namespace divnav {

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
