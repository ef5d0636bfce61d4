#pragma once
/// Straightforward reference of FeatureIntegrator::integrate: per pixel it materialises the
/// bilinearly interpolated feature (what OneMap does on the GPU), accumulates per cell in double,
/// then applies the range-dependent blur densely. Slow; for tests only.

#include "divnav/integrators/feature_integrator.hpp"

namespace divnav::testing {

CellMeasurements integrateReference(const FrameInput& frame, const GridGeometry& grid,
                                    int feature_dim, const IntegrationConfig& config);

}  // namespace divnav::testing
