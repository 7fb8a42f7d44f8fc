// Dynamic window approach (Fox, Burgard and Thrun 1997) on the LiDAR bins.
//
// The window: the (v, w) the UAV can reach within one decision period from its current speeds
// under the acceleration limits, intersected with [v_min, v_max] x [-w_max, w_max], sampled on a
// v_samples x w_samples grid. For each candidate:
// - dist: Fox's clearance, the distance the UAV can travel along the candidate's circular arc
//   (curvature w / v) before coming within safety_distance_m of a LiDAR return, capped at
//   clearance_cap_m (a turn in place, v = 0, gets the cap when the UAV is clear where it is);
// - heading: the goal bearing from the pose reached by holding the candidate for horizon_s, rolled
//   out with predictStep, the simulator's own kinematic model (accelerations included).
// It is admissible when v <= sqrt(2 * dist * accel_max) (it can still stop before the obstacle) and
// the kinematic rollout stays farther than safety_distance_m from every return. Score
// G = heading_weight * (1 - |bearing| / pi) + clearance_weight * dist / clearance_cap_m
//   + velocity_weight * v / v_max;
// the best admissible candidate wins (ties: the first on the grid). With none admissible the UAV
// brakes as hard as it can and turns toward the candidate with the most room.
#pragma once

#include <yaml-cpp/yaml.h>

#include <string>
#include <vector>

#include "uav_fusion_nav/core/config_fields.h"
#include "uav_fusion_nav/core/planner.h"
#include "uav_fusion_nav/core/uav_world.h"

namespace uav_fusion_nav {

/// Defaults: config/planners.yaml (tuned on the training distribution, docs/baselines.md).
struct DwaConfig {
  int v_samples = 7;         //!< grid points over the window's speeds
  int w_samples = 15;        //!< grid points over the window's yaw rates
  double horizon_s = 2.107;  //!< seconds each candidate is rolled out (heading, safety)
  double v_min_mps = 0.0;    //!< m/s, slowest speed considered (0: no reversing)
  double heading_weight = 0.874;
  double clearance_weight = 1.101;
  double velocity_weight = 0.896;
  double safety_distance_m = 1.091;  //!< metres from the body centre that count as a collision
  double clearance_cap_m = 3.681;    //!< metres of free travel along an arc that score the maximum
  double arc_step_m = 0.1;           //!< metres between the arc samples checked for clearance
  void validate() const;
};

/// The DWA planner's fields, once (the dwa section of config/planners.yaml; a ConfigError names the
/// bare key): its validation and parser iterate the two tables, the counts first; v_min_mps (any
/// finite speed here, below uav.v_max_mps in the planner) is read and checked by hand after them.
inline constexpr NumberField<DwaConfig, int> kDwaIntFields[] = {
    {"v_samples", &DwaConfig::v_samples, 2, 101, "1"},
    {"w_samples", &DwaConfig::w_samples, 3, 201, "1"},
};
inline constexpr NumberField<DwaConfig> kDwaFields[] = {
    {"horizon_s", &DwaConfig::horizon_s, 0.05, 20.0, "s"},
    {"heading_weight", &DwaConfig::heading_weight, 0.0, 1e3, "1"},
    {"clearance_weight", &DwaConfig::clearance_weight, 0.0, 1e3, "1"},
    {"velocity_weight", &DwaConfig::velocity_weight, 0.0, 1e3, "1"},
    {"safety_distance_m", &DwaConfig::safety_distance_m, 0.0, 100.0, "m"},
    {"clearance_cap_m", &DwaConfig::clearance_cap_m, 0.0, kNoUpperBound, "m", Bound::kAbove},
    {"arc_step_m", &DwaConfig::arc_step_m, 1e-3, kNoUpperBound, "m", Bound::kClosed, nullptr,
     &DwaConfig::clearance_cap_m},
};

DwaConfig parseDwaConfig(const YAML::Node& node, const std::string& source);

/// One candidate's evaluation (for tests and diagnostics).
struct DwaCandidate {
  double v_mps = 0, w_radps = 0;
  double dist_m = 0;           //!< free travel along the arc, in [0, clearance_cap_m]
  double clearance_m = 0;      //!< minimum clearance along the kinematic rollout (may be < 0)
  double end_bearing_rad = 0;  //!< goal bearing from the rollout's final pose
  bool admissible = false;
  double score = 0;
};

class DwaPlanner : public Planner {
 public:
  DwaPlanner(const DwaConfig& config, const UavConfig& uav);
  VelocityCommand plan(const PlannerInput& in) override;
  const char* name() const override { return "dwa"; }
  const DwaConfig& config() const { return config_; }
  /// The candidates of the last plan() call.
  const std::vector<DwaCandidate>& candidates() const { return candidates_; }
  /// The poses (x, y, yaw in the body frame at decision time) of holding (v_cmd, w_cmd) for the
  /// horizon from speeds (v, w), one per physics step: the rollout plan() scores.
  void rollout(double v, double w, double v_cmd, double w_cmd, std::vector<UavState>* poses) const;

 private:
  /// Free travel along the arc of (v, w) from the origin through points_, see the file comment.
  double arcDistance(double v, double w) const;

  DwaConfig config_;
  UavConfig uav_;
  std::vector<Point2> points_;
  std::vector<DwaCandidate> candidates_;
  std::vector<UavState> poses_;
};

}  // namespace uav_fusion_nav
