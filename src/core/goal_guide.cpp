#include "uav_fusion_nav/core/goal_guide.h"

#include <cmath>

namespace uav_fusion_nav {
namespace {

GridPathConfig plannerConfig(const GoalGuideConfig& g) {
  g.validate();  // names observation.guide.* before the grid's own checks could
  GridPathConfig c;
  c.resolution_m = g.resolution_m;
  c.clearance_m = g.clearance_m;
  c.boundary_margin_m = g.boundary_margin_m;
  c.min_height_m = 0.0;  // only returns enter the map
  c.preferred_clearance_m = g.preferred_clearance_m;
  c.clearance_weight = g.clearance_weight;
  return c;
}

}  // namespace

GoalGuide::GoalGuide(const GoalGuideConfig& config, const LidarDownsamplerConfig& bins)
    : config_(config), bins_(bins), planner_(plannerConfig(config)) {}

void GoalGuide::reset(const Region& geofence) {
  if (!config_.enabled) return;
  planner_.clearMap(geofence);
  mapped_ = true;
}

void GoalGuide::update(const float* bins_m, double x_m, double y_m, double yaw_rad, double goal_x_m,
                       double goal_y_m, double* d_m, double* theta_diff_rad) {
  guided_ = false;
  path_.found = false;
  path_.waypoints.clear();
  goalGeometry(x_m, y_m, yaw_rad, goal_x_m, goal_y_m, d_m, theta_diff_rad);
  if (!config_.enabled || !mapped_) return;
  if (bins_m) {
    const double width = 2.0 * PlannerInput::kPi / bins_.num_bins;
    const float empty = static_cast<float>(bins_.max_range_m * (1.0 - 1e-6));
    for (int b = 0; b < bins_.num_bins; ++b) {
      const float r = bins_m[b];
      if (!(r < empty)) continue;  // no return in this bin (NaN included)
      const double a = yaw_rad + bins_.angle_min_rad + (b + 0.5) * width;
      planner_.addObstaclePoint(x_m + r * std::cos(a), y_m + r * std::sin(a));
    }
  }
  planner_.replan(x_m, y_m, goal_x_m, goal_y_m, /*relax_start=*/true, &path_);
  if (!path_.found) return;
  // The point lookahead_m along the polyline (the goal when the path is shorter).
  const auto& w = path_.waypoints;
  double left = config_.lookahead_m;
  Point2 carrot = w.back();
  for (size_t k = 1; k < w.size(); ++k) {
    const double seg = std::hypot(w[k].x - w[k - 1].x, w[k].y - w[k - 1].y);
    if (seg >= left) {
      const double t = left / seg;
      carrot = {w[k - 1].x + t * (w[k].x - w[k - 1].x), w[k - 1].y + t * (w[k].y - w[k - 1].y)};
      break;
    }
    left -= seg;
  }
  double carrot_d = 0;
  goalGeometry(x_m, y_m, yaw_rad, carrot.x, carrot.y, &carrot_d, theta_diff_rad);
  *d_m = path_.length_m;
  guided_ = true;
}

}  // namespace uav_fusion_nav
