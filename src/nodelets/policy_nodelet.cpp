// scan_128 + depth_features + odom + goal -> cmd_vel_raw: the TorchScript SAC-P actor as the core
// Decider "policy" (PolicyDecider), on the observation the core normalises exactly as in training
// (for a model with observation.lidar_frames K > 1, the K scans it decided on, oldest first).
// Parameters: ~model_dir, ~num_threads, ~sim (optional: the model must match it); the
// observation, synchronisation, the goal's frame, the watchdog and the stats are the shared
// DecisionNodelet's.
#include <memory>
#include <pluginlib/class_list_macros.hpp>

#include "uav_fusion_nav/core/decider.h"
#include "uav_fusion_nav/ros/decision_nodelet.h"
#include "uav_fusion_nav/ros/params.h"

namespace uav_fusion_nav {

class PolicyNodelet : public DecisionNodelet {
 private:
  std::unique_ptr<Decider> loadDecider(ros::NodeHandle& pnh) override {
    DeciderSpec spec;
    spec.kind = "policy";
    spec.policy = ros_params::loadPolicy(pnh, "policy");  // checked against ~sim
    return makeDecider(spec);
  }
};

}  // namespace uav_fusion_nav

PLUGINLIB_EXPORT_CLASS(uav_fusion_nav::PolicyNodelet, nodelet::Nodelet)
