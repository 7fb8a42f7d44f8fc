// scan_128 + depth_features + odom + goal -> cmd_vel_raw: the TorchScript SAC-P actor
// (core::Policy) on the observation the core normalises exactly as in training. For a model with
// observation.lidar_frames K > 1 the LiDAR input is the K scans it decided on, oldest first, in
// the core's LidarHistory (the simulator's observation keeps its history in one too), started
// over on Decision::restart. Synchronisation, the goal's frame, the watchdog and the stats are
// the shared DecisionNodelet's.
#include <algorithm>
#include <memory>
#include <pluginlib/class_list_macros.hpp>
#include <vector>

#include "uav_fusion_nav/core/lidar_downsampler.h"
#include "uav_fusion_nav/core/observation.h"
#include "uav_fusion_nav/core/torch_model.h"
#include "uav_fusion_nav/ros/decision_nodelet.h"
#include "uav_fusion_nav/ros/params.h"

namespace uav_fusion_nav {

class PolicyNodelet : public DecisionNodelet {
 private:
  Inputs initDecider(ros::NodeHandle& pnh) override {
    policy_ = ros_params::loadPolicy(pnh, "policy");
    const ModelManifest& m = policy_->manifest();
    lidar_ = std::make_unique<LidarDownsampler>(m.lidar);
    lidar_norm_.assign(m.lidar.num_bins, 1.f);
    history_ = std::make_unique<LidarHistory>(m.lidar.num_bins, m.lidar_frames);
    lidar_in_.assign(m.lidarSize(), 1.f);
    Inputs in;
    in.num_bins = m.lidar.num_bins;
    in.bin0_start_rad = m.lidar.angle_min_rad;
    in.lidar = m.sensors != "depth";
    in.depth = m.sensors != "lidar";
    in.feature_dim = m.feature_dim;
    in.model_id = m.model_id;
    in.planner = m.algo;
    in.decision_period_s = m.decision_period_s;
    return in;
  }

  VelocityCommand decide(const Decision& d) override {
    if (d.restart) history_->reset();
    if (d.scan) {
      lidar_->normalize(d.scan->ranges.data(), lidar_norm_.data());
      history_->push(lidar_norm_.data());
      history_->write(lidar_in_.data());
    }
    float state[kStateSize];
    normalizeState(policy_->manifest().state, d.goal_distance_m, d.goal_bearing_rad, d.v_mps,
                   d.w_radps, state);
    return policy_->act(lidar_in_.data(), d.features, state);
  }

  std::string describe() const override {
    const ModelManifest& m = policy_->manifest();
    char buf[256];
    std::snprintf(buf, sizeof(buf),
                  "model '%s' (%s, %s, %d LiDAR frame(s)), v_max %.2f m/s, w_max %.2f rad/s",
                  m.model_id.c_str(), m.algo.c_str(), m.sensors.c_str(), m.lidar_frames,
                  m.state.v_max_mps, m.state.w_max_radps);
    return buf;
  }

  std::unique_ptr<Policy> policy_;
  std::unique_ptr<LidarDownsampler> lidar_;
  std::unique_ptr<LidarHistory> history_;
  std::vector<float> lidar_norm_, lidar_in_;  // the latest scan; the actor's LiDAR input
};

}  // namespace uav_fusion_nav

PLUGINLIB_EXPORT_CLASS(uav_fusion_nav::PolicyNodelet, nodelet::Nodelet)
