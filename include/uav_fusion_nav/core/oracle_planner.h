// The feasibility oracle: a privileged planner that sees the episode's true layout, plans the
// shortest path that keeps d_coll plus a margin from every obstacle (GridPathPlanner, with a cost
// for flying close), and tracks it with pure pursuit under the simulator's own limits, one command
// per 0.4 s decision. Its success rate is the ceiling that every results table shows: an episode
// the oracle cannot fly is not held against a learned policy, and one it flies is feasible.
// Among moving obstacles it also knows their future: each decision, variants of its path tracking
// (shifted sideways, slower, stopped, reversing) are rolled out over a horizon against the
// obstacles' true trajectories, and the safe one that ends farthest along the path is flown.
#pragma once

#include <vector>

#include "uav_fusion_nav/core/grid_path.h"
#include "uav_fusion_nav/core/simulator.h"

namespace uav_fusion_nav {

struct OracleConfig {
  double margin_m = 0.15;              //!< metres over d_coll: the planned path's hard clearance
  double preferred_clearance_m = 1.4;  //!< metres: closer than this costs extra (stays mid-gap)
  double clearance_weight = 1.0;       //!< path-cost weight of a clearance shortfall
  double resolution_m = 0.1;           //!< metres per planning cell
  double boundary_margin_m = 0.4;      //!< metres the body centre keeps inside the arena
  double lookahead_m = 1.0;            //!< metres ahead along the path that pure pursuit steers to
  double heading_gain = 2.5;           //!< rad/s of yaw rate per radian of heading error
  double stop_heading_rad = 1.2;       //!< radians of heading error at which forward speed is 0
  double horizon_s = 3.0;              //!< s: moving obstacles: how far ahead a command is checked
  double dynamic_margin_m = 0.25;      //!< metres over d_coll kept from moving obstacles
  void validate() const;               //!< throws ConfigError naming the field (prefix "oracle.")
};

class OraclePlanner {
 public:
  /// Limits, altitude band and d_coll come from the simulator config.
  explicit OraclePlanner(const SimConfig& sim, const OracleConfig& config = {});

  /// Plans the episode (start to goal in its arena); false if no path exists.
  bool reset(const Episode& episode);
  /// The command for the current state; (0, 0) if reset() found no path.
  VelocityCommand command(const UavState& state);
  /// The same at `t_s` seconds into the episode among its moving obstacles (reset()'s): the
  /// path's command if tracking the path over the horizon keeps d_coll + dynamic_margin_m from
  /// every moving obstacle's true future position (and d_coll from the static ones); else, of
  /// the path's variants (shifted up to 2.4 m sideways; full, half, zero or reverse speed) and
  /// the constant commands held for the horizon that do, the first command of the one ending
  /// farthest along the path; else the one that stays clear longest.
  VelocityCommand command(const UavState& state, double t_s);

  const GridPath& path() const { return path_; }
  const OracleConfig& config() const { return config_; }

 private:
  struct Candidate {
    VelocityCommand first;  // its command now
    double clearance_m;     // least over the horizon (moving obstacles' less dynamic_margin_m)
    double cost_m;          // metres along the path still to fly at the horizon, plus off it
    double safe_s;          // seconds before it first comes within d_coll (horizon_s: never)
  };
  /// Pure pursuit of the path shifted sideways by `offset_m` (left positive), forward speed
  /// scaled by `speed_scale`, from the path index `progress` (advanced to the closest point).
  VelocityCommand pursue(const UavState& s, double offset_m, double speed_scale,
                         size_t* progress) const;
  /// The path index closest to `s` within a few metres ahead of `from`, and its distance.
  size_t closestAhead(const UavState& s, size_t from, double* distance) const;
  /// Clearance at `s` at episode time `t_s` (moving obstacles less the margin).
  double clearanceAt(const UavState& s, double t_s) const;
  /// Tracking the shifted, scaled path over the horizon from `s` at `t_s`, closed loop; or,
  /// with `held`, that command held for the horizon.
  Candidate rollout(const UavState& s, double t_s, double offset_m, double speed_scale,
                    const VelocityCommand* held = nullptr) const;

  UavConfig uav_;  // the limits the commands respect
  double d_coll_m_, flown_over_below_m_;
  std::vector<Obstacle> static_, moving_;  // the episode's (moving: as at t = 0)
  std::vector<ObstacleMotion> motions_;
  Region arena_;
  OracleConfig config_;
  GridPathPlanner planner_;
  GridPath path_;
  std::vector<Point2> dense_;  // the path resampled every resolution_m
  size_t progress_ = 0;        // index into dense_ of the closest point so far
};

}  // namespace uav_fusion_nav
