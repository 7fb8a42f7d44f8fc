// The feasibility oracle: a privileged planner that sees the episode's true layout, plans the
// shortest path that keeps d_coll plus a margin from every obstacle (GridPathPlanner, with a cost
// for flying close), and tracks it with pure pursuit under the simulator's own limits, one command
// per 0.4 s decision. Its success rate is the ceiling that every results table shows: an episode
// the oracle cannot fly is not held against a learned policy, and one it flies is feasible.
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

  const GridPath& path() const { return path_; }
  const OracleConfig& config() const { return config_; }

 private:
  UavConfig uav_;  // the limits the commands respect
  OracleConfig config_;
  GridPathPlanner planner_;
  GridPath path_;
  std::vector<Point2> dense_;  // the path resampled every resolution_m
  size_t progress_ = 0;        // index into dense_ of the closest point so far
};

}  // namespace uav_fusion_nav
