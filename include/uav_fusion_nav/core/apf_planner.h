// Artificial potential field planner (Khatib 1986) on the LiDAR bins, with a tangential escape
// term against the classic local minimum of a goal straight behind an obstacle.
//
// Force in the body frame: attraction k_att * (unit vector to the goal) plus, for every return
// with clearance c = range - safety_distance_m below influence_m, Khatib's repulsion
// k_rep (1/c - 1/influence_m) / c^2 away from it, and k_tan times that magnitude along the
// tangent that leads toward the goal; returns almost on the goal line share one sense (the side
// the total repulsion pushes to, the right on an exact tie) so that symmetric returns never cancel.
// The heading error of the force sets the yaw rate, w = k_w * error; the speed is v_max scaled by
// max(0, cos(error)) and by the clearance ahead (linearly to zero at safety_distance_m + 0 from
// safety_distance_m + slow_distance_m).
#pragma once

#include <yaml-cpp/yaml.h>

#include <string>
#include <vector>

#include "uav_fusion_nav/core/config_fields.h"
#include "uav_fusion_nav/core/planner.h"
#include "uav_fusion_nav/core/uav_world.h"

namespace uav_fusion_nav {

/// Defaults: config/planners.yaml (tuned on the training distribution, docs/baselines.md).
struct ApfConfig {
  double k_att = 1.0;                 //!< attractive force (dimensionless: a unit pull)
  double k_rep = 0.087;               //!< m^2, repulsive gain
  double k_tan = 2.918;               //!< tangential share of each repulsion (0: plain APF)
  double influence_m = 3.203;         //!< metres of clearance beyond which a return does not repel
  double safety_distance_m = 1.093;   //!< metres from the body centre at which clearance is zero
  double min_clearance_m = 0.05;      //!< metres, floor of c in the repulsion (bounds the force)
  double k_w = 3.432;                 //!< 1/s, yaw rate per radian of heading error
  double slow_distance_m = 1.116;     //!< metres of clearance ahead over which the speed ramps down
  double front_half_angle_rad = 0.8;  //!< radians, the sector "ahead" for the speed ramp
  double tie_angle_rad = 0.3;  //!< radians: tangents this close to square to the goal share a sense
  void validate() const;
};

/// The APF planner's fields, once (the apf section of config/planners.yaml; a ConfigError names the
/// bare key): its validation and parser iterate this table.
inline constexpr NumberField<ApfConfig> kApfFields[] = {
    {"k_att", &ApfConfig::k_att, 0.0, 1e3, "1"},
    {"k_rep", &ApfConfig::k_rep, 0.0, 1e3, "m^2"},
    {"k_tan", &ApfConfig::k_tan, 0.0, 1e3, "1"},
    {"influence_m", &ApfConfig::influence_m, 0.0, kNoUpperBound, "m", Bound::kAbove},
    {"safety_distance_m", &ApfConfig::safety_distance_m, 0.0, 100.0, "m"},
    {"min_clearance_m", &ApfConfig::min_clearance_m, 1e-4, kNoUpperBound, "m", Bound::kClosed,
     nullptr, &ApfConfig::influence_m},
    {"k_w", &ApfConfig::k_w, 0.0, kNoUpperBound, "1/s", Bound::kAbove},
    {"slow_distance_m", &ApfConfig::slow_distance_m, 0.0, kNoUpperBound, "m", Bound::kAbove},
    {"tie_angle_rad", &ApfConfig::tie_angle_rad, 0.0, 1.5707963267948966, "rad"},
    {"front_half_angle_rad", &ApfConfig::front_half_angle_rad, 0.0, 3.14159265358979323846, "rad"},
};

ApfConfig parseApfConfig(const YAML::Node& node, const std::string& source);

class ApfPlanner : public Planner {
 public:
  ApfPlanner(const ApfConfig& config, const UavConfig& uav);
  VelocityCommand plan(const PlannerInput& in) override;
  const char* name() const override { return "apf"; }
  const ApfConfig& config() const { return config_; }

 private:
  ApfConfig config_;
  UavConfig uav_;
  std::vector<Point2> points_;
};

}  // namespace uav_fusion_nav
