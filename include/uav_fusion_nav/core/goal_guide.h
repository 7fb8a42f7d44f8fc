// The goal guide (observation.guide): the state's goal part read along a path instead of the
// straight line. Each decision it adds the returns of the LiDAR scan (the binned ranges the
// policy reads) to an episode-long map of the obstacles seen so far, plans the shortest path to
// the goal on that map (GridPathPlanner, unseen space free, inside the geofence), and gives the
// path's length as the distance and the bearing of the point `lookahead_m` along it as the goal's
// bearing. In the open the path is the straight line and the state is the paper's; behind a wall
// the bearing turns towards the opening seen, and a dead end once seen stays closed. The
// simulator's observation and the decision nodelets each keep one, fed the same scan and pose, so
// a model trained with it reads the same numbers in deployment. It sees only what the policy's
// LiDAR input sees: no privileged layout.
#pragma once

#include "uav_fusion_nav/core/grid_path.h"
#include "uav_fusion_nav/core/lidar_downsampler.h"
#include "uav_fusion_nav/core/observation.h"

namespace uav_fusion_nav {

class GoalGuide {
 public:
  /// Throws ConfigError naming the field (observation.guide.*) when `config` is invalid.
  GoalGuide(const GoalGuideConfig& config, const LidarDownsamplerConfig& bins);

  /// A new episode: forgets the map; `geofence` bounds the planned path (the arena in the
  /// simulator, the nodelet's geofence in deployment).
  void reset(const Region& geofence);
  /// One decision from the planar pose (any fixed world frame, the geofence's): adds the scan's
  /// returns (`bins_m`, num_bins metres in base_link, bin b centred at angle_min + (b + 1/2) x
  /// 2 pi / num_bins; a bin at max range or not finite is no return; null adds nothing), plans to
  /// the goal and writes the state's goal distance (metres along the path) and bearing (radians,
  /// positive to the left). Disabled, before reset(), or with no path on the map (the goal within
  /// the clearance of a return or outside the geofence): the straight line, as goalGeometry().
  void update(const float* bins_m, double x_m, double y_m, double yaw_rad, double goal_x_m,
              double goal_y_m, double* d_m, double* theta_diff_rad);

  /// Whether the last update() read a planned path (false: the straight line).
  bool guided() const { return guided_; }
  /// The last update()'s path (world frame, the UAV's position first); empty unless guided().
  const GridPath& path() const { return path_; }
  const GoalGuideConfig& config() const { return config_; }

 private:
  GoalGuideConfig config_;
  LidarDownsamplerConfig bins_;
  GridPathPlanner planner_;
  GridPath path_;
  bool mapped_ = false, guided_ = false;
};

}  // namespace uav_fusion_nav
