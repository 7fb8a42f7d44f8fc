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
  arena_ = ep.arena;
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
  return pursue(s, 0.0, 1.0, &progress_);
}

size_t OraclePlanner::closestAhead(const UavState& s, size_t from, double* distance) const {
  // Closest path point, searched forward from `from` (a few metres ahead), so the tracker never
  // jumps to a later stretch of a path that folds back near itself.
  const double step = config_.resolution_m;
  const size_t window = static_cast<size_t>(std::ceil(3.0 / step));
  size_t best = from;
  double best_d = 1e18;
  for (size_t i = from; i < dense_.size() && i <= from + window; ++i) {
    const double d = std::hypot(dense_[i].x - s.x_m, dense_[i].y - s.y_m);
    if (d < best_d) {
      best_d = d;
      best = i;
    }
  }
  if (distance) *distance = best_d;
  return best;
}

VelocityCommand OraclePlanner::pursue(const UavState& s, double offset_m, double speed_scale,
                                      size_t* progress) const {
  const double step = config_.resolution_m;
  const size_t best = closestAhead(s, *progress, nullptr);
  *progress = best;
  const size_t ahead = std::min(dense_.size() - 1,
                                best + static_cast<size_t>(std::ceil(config_.lookahead_m / step)));
  Point2 target = dense_[ahead];
  if (offset_m != 0.0) {  // the path shifted sideways (left of its direction for offset > 0)
    const Point2 a = dense_[ahead > 0 ? ahead - 1 : 0],
                 b = dense_[std::min(ahead + 1, dense_.size() - 1)];
    const double len = std::max(1e-9, std::hypot(b.x - a.x, b.y - a.y));
    target.x -= offset_m * (b.y - a.y) / len;
    target.y += offset_m * (b.x - a.x) / len;
  }
  const double err = wrapAngle(std::atan2(target.y - s.y_m, target.x - s.x_m) - s.yaw_rad);
  const UavConfig& u = uav_;
  VelocityCommand cmd;
  cmd.w_radps = std::clamp(config_.heading_gain * err, -u.w_max_radps, u.w_max_radps);
  cmd.v_mps = u.v_max_mps * std::clamp(1.0 - std::abs(err) / config_.stop_heading_rad, 0.0, 1.0);
  if (speed_scale != 1.0) cmd.v_mps *= speed_scale;
  return cmd;
}

double OraclePlanner::clearanceAt(const UavState& s, double t_s) const {
  double least = std::numeric_limits<double>::infinity();
  for (const ObstacleMotion& m : motions_) {
    Obstacle o = moving_[m.obstacle()];
    const MotionState st = m.at(t_s);
    o.x_m = st.x_m;
    o.y_m = st.y_m;
    // moving obstacles must keep the margin; static ones only d_coll (the path keeps more)
    least = std::min(least, o.signedDistance(s.x_m, s.y_m) - config_.dynamic_margin_m);
  }
  for (const Obstacle& o : static_) {
    if (o.height_m > flown_over_below_m_) least = std::min(least, o.signedDistance(s.x_m, s.y_m));
  }
  // the arena's edges count as an obstacle d_coll - boundary_margin_m beyond them
  const double edge = std::min(
      {s.x_m - arena_.x_min, arena_.x_max - s.x_m, s.y_m - arena_.y_min, arena_.y_max - s.y_m});
  return std::min(least, edge - config_.boundary_margin_m + d_coll_m_);
}

OraclePlanner::Candidate OraclePlanner::rollout(const UavState& s0, double t_s, double offset_m,
                                                double speed_scale,
                                                const VelocityCommand* held) const {
  // Closed loop: the shifted path is tracked, one command per decision, as the oracle would.
  const int steps = static_cast<int>(std::ceil(config_.horizon_s / uav_.dt_s));
  Candidate c;
  c.clearance_m = std::numeric_limits<double>::infinity();
  c.safe_s = config_.horizon_s;
  size_t progress = progress_;
  UavState s = s0;
  VelocityCommand cmd;
  for (int k = 0; k < steps; ++k) {
    if (k % uav_.steps_per_decision == 0) {
      cmd = held ? *held : pursue(s, offset_m, speed_scale, &progress);
      if (k == 0) c.first = cmd;
    }
    s = predictStep(uav_, s, cmd.v_mps, cmd.w_radps);
    c.clearance_m = std::min(c.clearance_m, clearanceAt(s, t_s + (k + 1) * uav_.dt_s));
    if (c.clearance_m < d_coll_m_ && c.safe_s >= config_.horizon_s) c.safe_s = k * uav_.dt_s;
  }
  double off_path = 0.0;
  const size_t at = closestAhead(s, progress, &off_path);
  // metres still to fly along the path, plus a little for being off it (passing a slow
  // obstacle beside the path beats following it)
  c.cost_m = (dense_.size() - 1 - at) * config_.resolution_m + 0.3 * off_path;
  return c;
}

VelocityCommand OraclePlanner::command(const UavState& s, double t_s) {
  if (motions_.empty() || dense_.empty()) return command(s);
  // The path's own tracking first; if it comes too close to a moving obstacle within the
  // horizon, the safe variant (the path shifted sideways, slower, stopped, backing off) that
  // ends farthest along it; if none is safe, the one whose closest approach is farthest.
  const Candidate nominal = rollout(s, t_s, 0.0, 1.0);
  Candidate best, safest = nominal;
  best.cost_m = std::numeric_limits<double>::infinity();
  if (nominal.clearance_m >= d_coll_m_) best = nominal;
  // the unsafe: the one that stays clear longest, then the one with the larger closest approach
  auto safer = [](const Candidate& a, const Candidate& b) {
    return a.safe_s > b.safe_s || (a.safe_s == b.safe_s && a.clearance_m > b.clearance_m);
  };
  if (!std::isfinite(best.cost_m)) {
    for (double offset : {0.0, -0.8, 0.8, -1.6, 1.6, -2.4, 2.4}) {
      for (double scale : {1.0, 0.5, 0.0, -0.5}) {
        const Candidate c = rollout(s, t_s, offset, scale);
        if (safer(c, safest)) safest = c;
        if (c.clearance_m >= d_coll_m_ && c.cost_m < best.cost_m) best = c;
      }
    }
    // and evasive manoeuvres: constant commands held for the horizon
    const UavConfig& u = uav_;
    for (double fv : {1.0, 0.5, 0.0, -0.5}) {
      for (double fw : {-1.0, -0.5, 0.0, 0.5, 1.0}) {
        const VelocityCommand held{fv * u.v_max_mps, fw * u.w_max_radps};
        const Candidate c = rollout(s, t_s, 0.0, 1.0, &held);
        if (safer(c, safest)) safest = c;
        if (c.clearance_m >= d_coll_m_ && c.cost_m < best.cost_m) best = c;
      }
    }
  }
  const Candidate& chosen = std::isfinite(best.cost_m) ? best : safest;
  progress_ = closestAhead(s, progress_, nullptr);
  return chosen.first;
}

}  // namespace uav_fusion_nav
