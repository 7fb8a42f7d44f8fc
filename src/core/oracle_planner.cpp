#include "uav_fusion_nav/core/oracle_planner.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "uav_fusion_nav/core/config_error.h"

namespace uav_fusion_nav {

void OracleConfig::validate() const {
  requireInRange("oracle.margin_m", margin_m, 0.0, 5.0);
  requireInRange("oracle.preferred_clearance_m", preferred_clearance_m, 0.0, 20.0);
  requireInRange("oracle.clearance_weight", clearance_weight, 0.0, 1000.0);
  requireInRange("oracle.resolution_m", resolution_m, 0.01, 1.0);
  requireInRange("oracle.boundary_margin_m", boundary_margin_m, 0.0, 10.0);
  requireInRange("oracle.lookahead_m", lookahead_m, 0.05, 10.0);
  requireInRange("oracle.heading_gain", heading_gain, 0.01, 100.0);
  requireInRange("oracle.stop_heading_rad", stop_heading_rad, 0.05, 3.15);
  requireInRange("oracle.horizon_s", horizon_s, 0.1, 30.0);
  requireInRange("oracle.dynamic_margin_m", dynamic_margin_m, 0.0, 5.0);
}

namespace {
/// The planner's settings under `sim`: clearance d_coll + margin, and obstacles lower than the
/// LiDAR band's floor and the UAV's underside are flown over (a return in the band below d_coll
/// is a collision, and so is touching the UAV's sphere).
GridPathConfig trackingGrid(const SimConfig& sim, const OracleConfig& c) {
  c.validate();
  GridPathConfig g;
  g.resolution_m = c.resolution_m;
  g.clearance_m = sim.episode.d_coll_m + c.margin_m;
  g.boundary_margin_m = c.boundary_margin_m;
  g.min_height_m = sim.flownOverBelowM();
  g.preferred_clearance_m = c.preferred_clearance_m;
  g.clearance_weight = c.clearance_weight;
  return g;
}
}  // namespace

OraclePlanner::OraclePlanner(const SimConfig& sim, const OracleConfig& config)
    : uav_(sim.uav),
      d_coll_m_(sim.episode.d_coll_m),
      flown_over_below_m_(sim.flownOverBelowM()),
      config_(config),
      planner_(trackingGrid(sim, config)) {}

bool OraclePlanner::reset(const Episode& ep) {
  static_ = ep.obstacles;
  moving_ = ep.moving_obstacles;
  motions_ = ep.motions;
  path_ =
      planner_.plan(ep.obstacles, ep.arena, ep.start_x_m, ep.start_y_m, ep.goal_x_m, ep.goal_y_m);
  dense_.clear();
  progress_ = 0;
  if (!path_.found) return false;
  const double step = config_.resolution_m;
  for (size_t k = 0; k + 1 < path_.waypoints.size(); ++k) {
    const Point2 a = path_.waypoints[k], b = path_.waypoints[k + 1];
    const double len = std::hypot(b.x - a.x, b.y - a.y);
    const int n = std::max(1, static_cast<int>(std::ceil(len / step)));
    for (int i = 0; i < n; ++i) {
      const double t = static_cast<double>(i) / n;
      dense_.push_back({a.x + t * (b.x - a.x), a.y + t * (b.y - a.y)});
    }
  }
  dense_.push_back(path_.waypoints.back());
  return true;
}

VelocityCommand OraclePlanner::command(const UavState& s) {
  if (dense_.empty()) return {};
  // Closest path point, searched forward from the progress so far (a few metres ahead), so the
  // tracker never jumps to a later stretch of a path that folds back near itself.
  const double step = config_.resolution_m;
  const size_t window = static_cast<size_t>(std::ceil(3.0 / step));
  size_t best = progress_;
  double best_d = 1e18;
  for (size_t i = progress_; i < dense_.size() && i <= progress_ + window; ++i) {
    const double d = std::hypot(dense_[i].x - s.x_m, dense_[i].y - s.y_m);
    if (d < best_d) {
      best_d = d;
      best = i;
    }
  }
  progress_ = best;
  const size_t ahead = std::min(dense_.size() - 1,
                                best + static_cast<size_t>(std::ceil(config_.lookahead_m / step)));
  const Point2 target = dense_[ahead];
  const double err = wrapAngle(std::atan2(target.y - s.y_m, target.x - s.x_m) - s.yaw_rad);
  const UavConfig& u = uav_;
  VelocityCommand cmd;
  cmd.w_radps = std::clamp(config_.heading_gain * err, -u.w_max_radps, u.w_max_radps);
  cmd.v_mps = u.v_max_mps * std::clamp(1.0 - std::abs(err) / config_.stop_heading_rad, 0.0, 1.0);
  return cmd;
}

double OraclePlanner::rollout(const UavState& s0, double t_s, const VelocityCommand& cmd,
                              UavState* end) const {
  const int steps = static_cast<int>(std::ceil(config_.horizon_s / uav_.dt_s));
  double least = std::numeric_limits<double>::infinity();
  UavState s = s0;
  for (int k = 1; k <= steps; ++k) {
    s = predictStep(uav_, s, cmd.v_mps, cmd.w_radps);
    const double t = t_s + k * uav_.dt_s;
    for (const ObstacleMotion& m : motions_) {
      Obstacle o = moving_[m.obstacle()];
      const MotionState st = m.at(t);
      o.x_m = st.x_m;
      o.y_m = st.y_m;
      // moving obstacles must keep the margin; static ones only d_coll (the path keeps more)
      least = std::min(least, o.signedDistance(s.x_m, s.y_m) - config_.dynamic_margin_m);
    }
    for (const Obstacle& o : static_) {
      if (o.height_m > flown_over_below_m_) least = std::min(least, o.signedDistance(s.x_m, s.y_m));
    }
  }
  *end = s;
  return least;
}

double OraclePlanner::pathCost(const UavState& s) const {
  // metres still to fly along the path from the point nearest `s` (searched ahead of the
  // progress so far), plus the distance off the path
  const double step = config_.resolution_m;
  const size_t window = static_cast<size_t>(std::ceil((3.0 + config_.horizon_s) / step));
  size_t best = progress_;
  double best_d = std::numeric_limits<double>::infinity();
  for (size_t i = progress_; i < dense_.size() && i <= progress_ + window; ++i) {
    const double d = std::hypot(dense_[i].x - s.x_m, dense_[i].y - s.y_m);
    if (d < best_d) {
      best_d = d;
      best = i;
    }
  }
  return (dense_.size() - 1 - best) * step + best_d;
}

VelocityCommand OraclePlanner::command(const UavState& s, double t_s) {
  const VelocityCommand nominal = command(s);
  if (motions_.empty() || dense_.empty()) return nominal;
  UavState end;
  if (rollout(s, t_s, nominal, &end) >= d_coll_m_) return nominal;
  // The path's command would come too close: of the commands that keep clear over the horizon,
  // the one that ends farthest along the path; if none, the one whose closest approach is
  // farthest.
  const UavConfig& u = uav_;
  VelocityCommand best = nominal, safest = nominal;
  double best_cost = std::numeric_limits<double>::infinity(), safest_clearance = -1e18;
  for (double fv : {1.0, 0.66, 0.33, 0.0, -0.5}) {
    for (double fw : {-1.0, -0.6, -0.3, 0.0, 0.3, 0.6, 1.0}) {
      const VelocityCommand c{fv * u.v_max_mps, fw * u.w_max_radps};
      const double clearance = rollout(s, t_s, c, &end);
      if (clearance > safest_clearance) {
        safest_clearance = clearance;
        safest = c;
      }
      if (clearance < d_coll_m_) continue;
      const double cost = pathCost(end);
      if (cost < best_cost) {
        best_cost = cost;
        best = c;
      }
    }
  }
  return std::isfinite(best_cost) ? best : safest;
}

}  // namespace uav_fusion_nav
