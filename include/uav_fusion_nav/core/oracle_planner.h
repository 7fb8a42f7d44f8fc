// The feasibility oracle: a privileged planner that sees the episode's true layout, plans the
// shortest path that keeps d_coll plus a margin from every obstacle (GridPathPlanner, with a cost
// for flying close), and tracks it with pure pursuit under the simulator's own limits, one command
// per 0.4 s decision. Its success rate is the ceiling that every results table shows: an episode
// the oracle cannot fly is not held against a learned policy, and one it flies is feasible.
// Among moving obstacles it also knows their future: each decision, candidate commands are rolled
// out over a horizon against the obstacles' true trajectories and the path's command is replaced
// by the closest safe one.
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
  /// path's command if holding it for the horizon keeps d_coll + dynamic_margin_m from every
  /// moving obstacle's true future position (and d_coll from the static ones), else of the
  /// commands that do the one ending farthest along the path, else the one whose closest
  /// approach is farthest.
  VelocityCommand command(const UavState& state, double t_s);

  const GridPath& path() const { return path_; }
  const OracleConfig& config() const { return config_; }

 private:
  /// The least clearance over the horizon of holding `cmd` from `s` at time t_s (moving
  /// obstacles' less dynamic_margin_m); `end`: the state at the horizon.
  double rollout(const UavState& s, double t_s, const VelocityCommand& cmd, UavState* end) const;
  /// Metres along the path still to fly from the path point nearest `s`, plus its distance off.
  double pathCost(const UavState& s) const;

  UavConfig uav_;  // the limits the commands respect
  double d_coll_m_, flown_over_below_m_;
  std::vector<Obstacle> static_, moving_;  // the episode's (moving: as at t = 0)
  std::vector<ObstacleMotion> motions_;
  OracleConfig config_;
  GridPathPlanner planner_;
  GridPath path_;
  std::vector<Point2> dense_;  // the path resampled every resolution_m
  size_t progress_ = 0;        // index into dense_ of the closest point so far
};

}  // namespace uav_fusion_nav
