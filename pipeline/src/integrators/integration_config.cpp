#include "divnav/integrators/integration_config.hpp"

#include <sstream>

namespace divnav {

IntegrationConfig IntegrationConfig::simulation() { return IntegrationConfig{}; }

IntegrationConfig IntegrationConfig::oneMapReleased() {
  IntegrationConfig c;
  c.blur_radius_m = 0.05;
  return c;
}

IntegrationConfig IntegrationConfig::realRobot() {
  IntegrationConfig c;
  c.gradient_factor = 0.1;
  c.optimal_distance_m = 2.0;
  c.optimal_factor_m = 2.5;
  c.max_depth_m = 6.0;
  c.blur_radius_m = 0.4;
  c.hole_depth_m = 0.1;
  return c;
}

std::string IntegrationConfig::describe() const {
  std::ostringstream s;
  s << "max depth " << max_depth_m << " m, pool " << pool_window_px << " px, gradient factor "
    << gradient_factor << ", d_opt " << optimal_distance_m << " m, f_opt " << optimal_factor_m
    << " m, blur radius " << blur_radius_m << " m, depth factor " << depth_factor
    << ", obstacle band " << obstacle_min_height_m << "-" << obstacle_max_height_m
    << " m above floor z " << floor_z_m << ", hole depth " << hole_depth_m << " m, backend "
    << (backend == SparseBackend::kCholmod ? "cholmod" : "csr");
  return s.str();
}

}  // namespace divnav
