#include "uav_fusion_nav/core/planner.h"

#include <cmath>
#include <stdexcept>

#include "uav_fusion_nav/core/apf_planner.h"
#include "uav_fusion_nav/core/dwa_planner.h"

namespace uav_fusion_nav {

void obstaclePoints(const PlannerInput& in, std::vector<Point2>* points) {
  points->clear();
  const float empty = static_cast<float>(in.max_range_m * (1.0 - 1e-6));
  for (int i = 0; i < in.num_bins; ++i) {
    const float r = in.ranges_m[i];
    if (!(r < empty)) continue;  // also skips NaN
    const double a = in.binAngle(i);
    points->push_back({r * std::cos(a), r * std::sin(a)});
  }
}

PlannerInput plannerInputFromObservation(const float* lidar_norm, const float* state_norm,
                                         const LidarDownsamplerConfig& lidar,
                                         const StateNormalization& state, float* ranges_m) {
  for (int i = 0; i < lidar.num_bins; ++i) {
    ranges_m[i] = static_cast<float>(lidar_norm[i] * lidar.max_range_m);
  }
  PlannerInput in;
  in.ranges_m = ranges_m;
  in.num_bins = lidar.num_bins;
  in.angle_min_rad = lidar.angle_min_rad;
  in.max_range_m = lidar.max_range_m;
  // normalizeState: d/d_max; (sin+1)/2; (cos+1)/2; (v/v_max+1)/2; (w/w_max+1)/2
  in.goal_distance_m = state_norm[0] * state.distance_max_m;
  in.goal_bearing_rad = std::atan2(2.0 * state_norm[1] - 1.0, 2.0 * state_norm[2] - 1.0);
  in.v_mps = (2.0 * state_norm[3] - 1.0) * state.v_max_mps;
  in.w_radps = (2.0 * state_norm[4] - 1.0) * state.w_max_radps;
  return in;
}

std::unique_ptr<Planner> makePlanner(const std::string& kind, const YAML::Node& node,
                                     const std::string& source, const UavConfig& uav) {
  if (kind == "apf") return std::make_unique<ApfPlanner>(parseApfConfig(node, source), uav);
  if (kind == "dwa") return std::make_unique<DwaPlanner>(parseDwaConfig(node, source), uav);
  throw std::invalid_argument("unknown planner '" + kind + "' (known: apf, dwa)");
}

}  // namespace uav_fusion_nav
