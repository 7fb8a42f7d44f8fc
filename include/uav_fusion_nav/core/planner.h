// The interface every decision maker of the stack shares: the learned policy and the classical
// baselines (APF, DWA) all turn the same observation into a velocity command. The classical
// planners read its metric form, PlannerInput, which is exactly the normalised observation undone
// (plannerInputFromObservation), so they see what the policy sees: the 128 LiDAR bins, the goal's
// distance and bearing, and the UAV's own speeds.
#pragma once

#include <yaml-cpp/yaml.h>

#include <memory>
#include <string>
#include <vector>

#include "uav_fusion_nav/core/geometry.h"
#include "uav_fusion_nav/core/lidar_downsampler.h"
#include "uav_fusion_nav/core/observation.h"
#include "uav_fusion_nav/core/uav_world.h"

namespace uav_fusion_nav {

/// One decision's inputs in physical units (body frame: x forward, y left).
struct PlannerInput {
  const float* ranges_m = nullptr;  //!< metres, minimum range per LiDAR bin (num_bins values)
  int num_bins = 0;
  double angle_min_rad = -3.14159265358979323846;  //!< radians, start of bin 0
  double max_range_m = 10.0;                       //!< metres, an empty bin reads this
  double goal_distance_m = 0.0;                    //!< metres
  double goal_bearing_rad = 0.0;  //!< radians, goal direction relative to the heading
  double v_mps = 0.0;             //!< m/s, current forward speed
  double w_radps = 0.0;           //!< rad/s, current yaw rate

  double binAngle(int i) const { return angle_min_rad + (i + 0.5) * 2.0 * kPi / num_bins; }
  static constexpr double kPi = 3.14159265358979323846;
};

/// A planar point (metres, body frame).
struct Point2 {
  double x = 0.0, y = 0.0;
};

/// The LiDAR returns of `in` as body-frame points (empty bins, at max range, are skipped), into
/// `points` (cleared; no allocation once it has the capacity of num_bins).
void obstaclePoints(const PlannerInput& in, std::vector<Point2>* points);

/// Undoes the observation's normalisation: normalised LiDAR bins (one scan: with lidar_frames > 1
/// pass the newest, the last num_bins values) and state vector -> PlannerInput.
/// `ranges_m` receives the bins in metres and must hold lidar.num_bins values; the result points
/// into it.
PlannerInput plannerInputFromObservation(const float* lidar_norm, const float* state_norm,
                                         const LidarDownsamplerConfig& lidar,
                                         const StateNormalization& state, float* ranges_m);

class Planner {
 public:
  virtual ~Planner() = default;
  /// One decision; the command respects the UAV's limits and is always finite.
  virtual VelocityCommand plan(const PlannerInput& in) = 0;
  virtual const char* name() const = 0;
};

/// A classical planner by name ("apf" or "dwa") with its parameters from `node` (the mapping of
/// that planner's section, e.g. config/planners.yaml's `dwa:`), under the UAV's limits. Throws
/// ConfigError naming the field, std::invalid_argument for an unknown kind.
std::unique_ptr<Planner> makePlanner(const std::string& kind, const YAML::Node& node,
                                     const std::string& source, const UavConfig& uav);

}  // namespace uav_fusion_nav
