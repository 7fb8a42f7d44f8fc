#include "uav_fusion_nav/core/dwa_planner.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "uav_fusion_nav/core/config_error.h"
#include "uav_fusion_nav/core/yaml_reader.h"

namespace uav_fusion_nav {

namespace {
constexpr double kPi = 3.14159265358979323846;

/// Squared distance from (x, y) to the nearest point (+inf when there are none).
double nearest2(const std::vector<Point2>& points, double x, double y) {
  double best = std::numeric_limits<double>::infinity();
  for (const Point2& p : points)
    best = std::min(best, (p.x - x) * (p.x - x) + (p.y - y) * (p.y - y));
  return best;
}
}  // namespace

void DwaConfig::validate() const {
  validateFields(kDwaIntFields, *this, "");
  validateFields(kDwaFields, *this, "");
  if (!std::isfinite(v_min_mps)) throw ConfigError("v_min_mps", "must be finite");
}

DwaConfig parseDwaConfig(const YAML::Node& node, const std::string& source) {
  DwaConfig c;
  YamlReader r(node, source, "dwa");
  readFields(kDwaIntFields, r, c);
  readFields(kDwaFields, r, c);
  r.get("v_min_mps", c.v_min_mps);
  r.finish();
  validateFrom(c, source);
  return c;
}

DwaPlanner::DwaPlanner(const DwaConfig& config, const UavConfig& uav) : config_(config), uav_(uav) {
  config_.validate();
  uav_.validate();
  if (config_.v_min_mps >= uav_.v_max_mps) {
    throw ConfigError("v_min_mps", "must be below uav.v_max_mps");
  }
  candidates_.reserve(static_cast<size_t>(config_.v_samples) * config_.w_samples);
  poses_.reserve(static_cast<size_t>(std::ceil(config_.horizon_s / uav_.dt_s)) + 1);
}

void DwaPlanner::rollout(double v, double w, double v_cmd, double w_cmd,
                         std::vector<UavState>* poses) const {
  poses->clear();
  UavState s;
  s.v_mps = v;
  s.w_radps = w;
  const int steps = std::max(1, static_cast<int>(std::lround(config_.horizon_s / uav_.dt_s)));
  for (int k = 0; k < steps; ++k) {
    s = predictStep(uav_, s, v_cmd, w_cmd);
    poses->push_back(s);
  }
}

double DwaPlanner::arcDistance(double v, double w) const {
  const double safe2 = config_.safety_distance_m * config_.safety_distance_m;
  if (nearest2(points_, 0.0, 0.0) <= safe2) return 0.0;
  if (v <= 1e-6)
    return config_.clearance_cap_m;  // turning in place: the UAV stays where it is clear
  const double kappa = w / v;
  for (double s = config_.arc_step_m; s <= config_.clearance_cap_m + 1e-9;
       s += config_.arc_step_m) {
    double x, y;
    if (std::abs(kappa) < 1e-6) {
      x = s;
      y = 0.0;
    } else {
      x = std::sin(kappa * s) / kappa;
      y = (1.0 - std::cos(kappa * s)) / kappa;
    }
    if (nearest2(points_, x, y) <= safe2) return s - config_.arc_step_m;
  }
  return config_.clearance_cap_m;
}

VelocityCommand DwaPlanner::plan(const PlannerInput& in) {
  const DwaConfig& c = config_;
  points_.reserve(in.num_bins);
  obstaclePoints(in, &points_);
  const double period = uav_.decisionPeriod();
  const double v0 = std::isfinite(in.v_mps) ? in.v_mps : 0.0;
  const double w0 = std::isfinite(in.w_radps) ? in.w_radps : 0.0;
  const double v_lo = std::max(c.v_min_mps, v0 - uav_.accel_max_mps2 * period);
  const double v_hi = std::max(v_lo, std::min(uav_.v_max_mps, v0 + uav_.accel_max_mps2 * period));
  const double w_lo = std::max(-uav_.w_max_radps, w0 - uav_.yaw_accel_max_radps2 * period);
  const double w_hi = std::min(uav_.w_max_radps, w0 + uav_.yaw_accel_max_radps2 * period);
  const double gx = in.goal_distance_m * std::cos(in.goal_bearing_rad);
  const double gy = in.goal_distance_m * std::sin(in.goal_bearing_rad);

  candidates_.clear();
  const DwaCandidate* best = nullptr;
  const DwaCandidate* most_open = nullptr;
  for (int i = 0; i < c.v_samples; ++i) {
    const double v = v_lo + (v_hi - v_lo) * i / (c.v_samples - 1);
    for (int j = 0; j < c.w_samples; ++j) {
      const double w = w_lo + (w_hi - w_lo) * j / (c.w_samples - 1);
      rollout(v0, w0, v, w, &poses_);
      double min_d2 = std::numeric_limits<double>::infinity();
      for (const UavState& s : poses_) min_d2 = std::min(min_d2, nearest2(points_, s.x_m, s.y_m));
      DwaCandidate k;
      k.v_mps = v;
      k.w_radps = w;
      k.clearance_m =
          std::isfinite(min_d2) ? std::sqrt(min_d2) - c.safety_distance_m : in.max_range_m;
      k.dist_m = arcDistance(v, w);
      const UavState& e = poses_.back();
      k.end_bearing_rad = wrapAngle(std::atan2(gy - e.y_m, gx - e.x_m) - e.yaw_rad);
      k.admissible = k.clearance_m > 0.0 && v <= std::sqrt(2.0 * k.dist_m * uav_.accel_max_mps2);
      k.score = c.heading_weight * (1.0 - std::abs(k.end_bearing_rad) / kPi) +
                c.clearance_weight * k.dist_m / c.clearance_cap_m +
                c.velocity_weight * v / uav_.v_max_mps;
      candidates_.push_back(k);
      const DwaCandidate* ptr = &candidates_.back();
      if (k.admissible && (!best || k.score > best->score)) best = ptr;
      if (!most_open || k.dist_m + k.clearance_m > most_open->dist_m + most_open->clearance_m) {
        most_open = ptr;
      }
    }
  }
  if (best) return {best->v_mps, best->w_radps};
  return {v_lo, most_open ? most_open->w_radps : 0.0};  // brake, turn to the most open side
}

}  // namespace uav_fusion_nav
