#include "uav_fusion_nav/core/apf_planner.h"

#include <algorithm>
#include <cmath>

#include "uav_fusion_nav/core/config_error.h"
#include "uav_fusion_nav/core/yaml_reader.h"

namespace uav_fusion_nav {

void ApfConfig::validate() const { validateFields(kApfFields, *this, ""); }

ApfConfig parseApfConfig(const YAML::Node& node, const std::string& source) {
  ApfConfig c;
  YamlReader r(node, source, "apf");
  readFields(kApfFields, r, c);
  r.finish();
  validateFrom(c, source);
  return c;
}

ApfPlanner::ApfPlanner(const ApfConfig& config, const UavConfig& uav) : config_(config), uav_(uav) {
  config_.validate();
  uav_.validate();
}

VelocityCommand ApfPlanner::plan(const PlannerInput& in) {
  const ApfConfig& c = config_;
  points_.reserve(in.num_bins);
  obstaclePoints(in, &points_);
  const double gx = std::cos(in.goal_bearing_rad), gy = std::sin(in.goal_bearing_rad);
  double rx = 0.0, ry = 0.0;  // repulsion
  double front_clearance = c.slow_distance_m;
  auto repulsion = [&c](double r) {
    const double cl = std::max(r - c.safety_distance_m, c.min_clearance_m);
    return c.k_rep * (1.0 / cl - 1.0 / c.influence_m) / (cl * cl);
  };
  for (const Point2& p : points_) {
    const double r = std::hypot(p.x, p.y);
    const double clearance = r - c.safety_distance_m;
    if (std::abs(std::atan2(p.y, p.x)) <= c.front_half_angle_rad) {
      front_clearance = std::min(front_clearance, clearance);
    }
    if (clearance >= c.influence_m || r <= 0.0) continue;
    const double mag = repulsion(r);
    rx -= mag * p.x / r;
    ry -= mag * p.y / r;
  }
  // Tangential escape: each return's tangent that leads toward the goal (so the UAV slides around
  // an obstacle, and through a gap between two); a return almost on the goal line (tangent within
  // tie_angle_rad of square to the goal) takes one shared sense instead, the side the repulsion
  // already pushes to (the right on an exact tie), so that symmetric returns do not cancel.
  const double shared = gx * ry - gy * rx <= 0.0 ? 1.0 : -1.0;
  const double tie = std::sin(c.tie_angle_rad);
  double tx = 0.0, ty = 0.0;
  for (const Point2& p : points_) {
    const double r = std::hypot(p.x, p.y);
    if (r - c.safety_distance_m >= c.influence_m || r <= 0.0) continue;
    const double mag = repulsion(r);
    double ex = p.y / r, ey = -p.x / r;  // away-vector (-x, -y) / r turned +90 deg
    const double along = ex * gx + ey * gy;
    const double sense = std::abs(along) < tie ? shared : (along >= 0.0 ? 1.0 : -1.0);
    tx += sense * mag * ex;
    ty += sense * mag * ey;
  }
  const double fx = c.k_att * gx + rx + c.k_tan * tx;
  const double fy = c.k_att * gy + ry + c.k_tan * ty;
  VelocityCommand cmd;
  if (!(std::isfinite(fx) && std::isfinite(fy)) || (fx == 0.0 && fy == 0.0)) return cmd;
  const double err = std::atan2(fy, fx);
  cmd.w_radps = std::clamp(c.k_w * err, -uav_.w_max_radps, uav_.w_max_radps);
  const double ramp = std::clamp(front_clearance / c.slow_distance_m, 0.0, 1.0);
  cmd.v_mps = uav_.v_max_mps * std::max(0.0, std::cos(err)) * ramp;
  return cmd;
}

}  // namespace uav_fusion_nav
