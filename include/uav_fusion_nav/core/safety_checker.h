// Collision checking of velocity commands against an OctoMap built from LiDAR clouds: the command
// is rolled out over a horizon with the simulator's own kinematic model (predictStep); if the
// swept body (radius + margin) meets occupied space, the nearest free command of a small candidate
// set is chosen, or the UAV stops.
#pragma once

#include <memory>
#include <vector>

#include "uav_fusion_nav/core/torch_model.h"
#include "uav_fusion_nav/core/uav_world.h"

namespace octomap {
class OcTree;
}

namespace uav_fusion_nav {

struct SafetyConfig {
  bool enabled = true;               //!< false: pass-through (evaluate the raw planner)
  double resolution_m = 0.2;         //!< metres, OctoMap voxel size
  double max_range_m = 8.0;          //!< metres, beams are inserted up to this range
  double band_m = 0.6;               //!< metres, only points within +-band of the flight altitude are mapped
  double prob_hit = 0.7, prob_miss = 0.4;
  double clamping_min = 0.12, clamping_max = 0.97;
  double horizon_s = 1.2;            //!< seconds of rollout per command
  double margin_m = 0.2;             //!< metres added to the body radius
  std::vector<double> speed_scales{1.0, 0.5, 0.25, 0.0};  //!< candidate v = scale * requested v
  std::vector<double> yaw_offsets_radps{0.0, 0.35, -0.35, 0.7, -0.7, 1.0, -1.0};  //!< w = requested + offset
  void validate() const;
};

enum class SafetyAction : uint8_t { kPassed = 0, kModified = 1, kStopped = 2, kStale = 3, kBypass = 4 };

struct SafetyResult {
  SafetyAction action = SafetyAction::kPassed;
  VelocityCommand applied;
  double min_clearance_m = 0.0;  //!< along the applied command's rollout (inf when nothing is mapped nearby)
  int candidates_checked = 0;
};

class SafetyChecker {
 public:
  SafetyChecker(const SafetyConfig& config, const UavConfig& uav);
  ~SafetyChecker();

  /// Inserts points (world/odom frame, xyz triples) seen from `origin` by ray casting.
  void insertCloud(const float* xyz, size_t num_points, double ox, double oy, double oz);
  /// Checks `requested` from `state` at `altitude_m`.
  SafetyResult check(const UavState& state, double altitude_m, const VelocityCommand& requested) const;
  /// Smallest horizontal clearance (surface distance minus nothing) from the rollout of `cmd`.
  double rolloutClearance(const UavState& state, double altitude_m, const VelocityCommand& cmd) const;
  size_t occupiedVoxels() const;
  const SafetyConfig& config() const { return config_; }

 private:
  double clearanceAt(double x, double y, double z, double radius) const;
  SafetyConfig config_;
  UavConfig uav_;
  std::unique_ptr<octomap::OcTree> tree_;
};

}  // namespace uav_fusion_nav
