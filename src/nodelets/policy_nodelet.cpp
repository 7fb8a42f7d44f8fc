// scan_128 + depth_features + odom + goal -> cmd_vel_raw: a thin shell over core::Policy (the
// TorchScript SAC-P actor) and the core's observation normalisation. Decides once per set of
// inputs that share a time stamp (within sync_tolerance_s); a watchdog sends zero velocity when
// inputs go stale, and a non-finite action is never published.
#include <geometry_msgs/PoseStamped.h>
#include <geometry_msgs/Twist.h>
#include <nav_msgs/Odometry.h>
#include <nodelet/nodelet.h>
#include <pluginlib/class_list_macros.hpp>
#include <ros/ros.h>
#include <sensor_msgs/LaserScan.h>
#include <tf2/utils.h>
#include <tf2_geometry_msgs/tf2_geometry_msgs.h>
#include <tf2_ros/buffer.h>
#include <tf2_ros/transform_listener.h>

#include <algorithm>
#include <chrono>
#include <memory>
#include <vector>

#include "uav_fusion_nav/DecisionStats.h"
#include "uav_fusion_nav/DepthFeatures.h"
#include "uav_fusion_nav/core/torch_model.h"
#include "uav_fusion_nav/ros/params.h"

namespace uav_fusion_nav {

class PolicyNodelet : public nodelet::Nodelet {
 private:
  using Clock = std::chrono::steady_clock;

  void onInit() override {
    ros::NodeHandle& nh = getNodeHandle();
    ros::NodeHandle& pnh = getPrivateNodeHandle();
    ros_params::get(pnh, "stale_timeout_s", stale_timeout_s_);
    ros_params::get(pnh, "sync_tolerance_s", sync_tolerance_s_);
    ros_params::get(pnh, "odom_frame", odom_frame_);
    if (!(stale_timeout_s_ > 0.0) || !(sync_tolerance_s_ >= 0.0)) {
      NODELET_FATAL("policy refuses to start: '%s' must be > 0 and '%s' >= 0",
                    pnh.resolveName("stale_timeout_s").c_str(), pnh.resolveName("sync_tolerance_s").c_str());
      throw std::invalid_argument("invalid policy parameters");
    }
    policy_ = ros_params::loadPolicy(pnh, "policy");
    const ModelManifest& m = policy_->manifest();
    lidar_ = std::make_unique<LidarDownsampler>(m.lidar);
    needs_lidar_ = m.sensors != "depth";
    needs_depth_ = m.sensors != "lidar";
    lidar_norm_.assign(m.lidar.num_bins, 1.f);
    features_.assign(m.feature_dim, 0.f);
    tf_listener_ = std::make_unique<tf2_ros::TransformListener>(tf_buffer_);

    cmd_pub_ = nh.advertise<geometry_msgs::Twist>("cmd_vel_raw", 1);
    stats_pub_ = nh.advertise<DecisionStats>("decision_stats", 10);
    if (needs_lidar_) scan_sub_ = nh.subscribe("scan_128", 2, &PolicyNodelet::onScan, this);
    if (needs_depth_) feat_sub_ = nh.subscribe("depth_features", 2, &PolicyNodelet::onFeatures, this);
    odom_sub_ = nh.subscribe("odom", 10, &PolicyNodelet::onOdom, this);
    goal_sub_ = nh.subscribe("goal", 1, &PolicyNodelet::onGoal, this);
    watchdog_ = nh.createTimer(ros::Duration(stale_timeout_s_ / 2), &PolicyNodelet::onWatchdog, this);
    NODELET_INFO("policy: model '%s' (%s, %s), v_max %.2f m/s, w_max %.2f rad/s, stale after %.2f s",
                 m.model_id.c_str(), m.algo.c_str(), m.sensors.c_str(), m.state.v_max_mps,
                 m.state.w_max_radps, stale_timeout_s_);
  }

  void onScan(const sensor_msgs::LaserScanConstPtr& msg) {
    if (static_cast<int>(msg->ranges.size()) != lidar_->config().num_bins) {
      NODELET_ERROR_THROTTLE(5.0, "policy: dropped scan with %zu beams; the model expects %d",
                             msg->ranges.size(), lidar_->config().num_bins);
      return;
    }
    scan_ = msg;
    tryDecide();
  }
  void onFeatures(const DepthFeaturesConstPtr& msg) {
    if (static_cast<int>(msg->features.size()) != policy_->manifest().feature_dim ||
        msg->model_id != policy_->manifest().model_id) {
      NODELET_ERROR_THROTTLE(5.0, "policy: dropped depth features of model '%s' (%zu values); "
                             "expected '%s' (%d)", msg->model_id.c_str(), msg->features.size(),
                             policy_->manifest().model_id.c_str(), policy_->manifest().feature_dim);
      return;
    }
    feat_ = msg;
    tryDecide();
  }
  void onOdom(const nav_msgs::OdometryConstPtr& msg) {
    odom_ = msg;
    tryDecide();
  }
  void onGoal(const geometry_msgs::PoseStampedConstPtr& msg) {
    geometry_msgs::PoseStamped g = *msg;
    if (msg->header.frame_id != odom_frame_) {
      try {
        g = tf_buffer_.transform(*msg, odom_frame_);  // never block: sim time may stand still
      } catch (const tf2::TransformException& e) {
        NODELET_WARN_THROTTLE(5.0, "policy: cannot transform the goal into '%s': %s", odom_frame_.c_str(), e.what());
        return;
      }
    }
    goal_ = g;
    have_goal_ = true;
    tryDecide();
  }

  /// Decides when every input of the model is present and their stamps agree.
  void tryDecide() {
    if (!odom_ || !have_goal_ || (needs_lidar_ && !scan_) || (needs_depth_ && !feat_)) return;
    ros::Time newest = odom_->header.stamp, oldest = newest;
    auto widen = [&](const ros::Time& t) {
      newest = std::max(newest, t);
      oldest = std::min(oldest, t);
    };
    if (needs_lidar_) widen(scan_->header.stamp);
    if (needs_depth_) widen(feat_->header.stamp);
    if ((newest - oldest).toSec() > sync_tolerance_s_ || newest <= last_decision_stamp_) return;
    const auto t0 = Clock::now();
    if (needs_lidar_) lidar_->normalize(scan_->ranges.data(), lidar_norm_.data());
    if (needs_depth_) std::copy(feat_->features.begin(), feat_->features.end(), features_.begin());
    double d, theta;
    const auto& p = odom_->pose.pose;
    goalGeometry(p.position.x, p.position.y, tf2::getYaw(p.orientation), goal_.pose.position.x,
                 goal_.pose.position.y, &d, &theta);
    float state[kStateSize];
    normalizeState(policy_->manifest().state, d, theta, odom_->twist.twist.linear.x,
                   odom_->twist.twist.angular.z, state);
    const auto t1 = Clock::now();
    VelocityCommand c;
    bool ok = true;
    try {
      c = policy_->act(lidar_norm_.data(), features_.data(), state);
    } catch (const std::exception& e) {
      NODELET_ERROR_THROTTLE(2.0, "policy: %s; sending zero velocity", e.what());
      ok = false;
    }
    const auto t2 = Clock::now();
    last_decision_stamp_ = newest;
    publish(ok ? c : VelocityCommand{}, newest, false, (ros::Time::now() - oldest).toSec(),
            ms(t0, t1), ms(t1, t2), t0);
  }

  void onWatchdog(const ros::TimerEvent&) {
    if (last_decision_stamp_.isZero()) return;
    const double age = (ros::Time::now() - last_decision_stamp_).toSec();
    if (age <= stale_timeout_s_) return;
    NODELET_WARN_THROTTLE(5.0, "policy: inputs stale for %.2f s (> %.2f s); sending zero velocity",
                          age, stale_timeout_s_);
    publish({}, ros::Time::now(), true, age, 0.0, 0.0, Clock::now());
  }

  void publish(const VelocityCommand& c, const ros::Time& stamp, bool stale, double age_s,
               double pre_ms, double inf_ms, Clock::time_point t0) {
    geometry_msgs::Twist cmd;
    cmd.linear.x = c.v_mps;
    cmd.angular.z = c.w_radps;
    cmd_pub_.publish(cmd);
    DecisionStats s;
    s.header.stamp = stamp;
    s.planner = policy_->manifest().algo;
    s.decision_index = decisions_++;
    s.preprocess_ms = static_cast<float>(pre_ms);
    s.inference_ms = static_cast<float>(inf_ms);
    s.total_ms = static_cast<float>(ms(t0, Clock::now()));
    s.max_input_age_ms = static_cast<float>(1e3 * age_s);
    s.stale = stale;
    s.command = cmd;
    stats_pub_.publish(s);
  }

  static double ms(Clock::time_point a, Clock::time_point b) {
    return std::chrono::duration<double, std::milli>(b - a).count();
  }

  std::unique_ptr<Policy> policy_;
  std::unique_ptr<LidarDownsampler> lidar_;
  bool needs_lidar_ = true, needs_depth_ = true, have_goal_ = false;
  double stale_timeout_s_ = 1.0, sync_tolerance_s_ = 0.05;
  std::string odom_frame_ = "odom";
  std::vector<float> lidar_norm_, features_;
  sensor_msgs::LaserScanConstPtr scan_;
  DepthFeaturesConstPtr feat_;
  nav_msgs::OdometryConstPtr odom_;
  geometry_msgs::PoseStamped goal_;
  ros::Time last_decision_stamp_;
  uint64_t decisions_ = 0;
  tf2_ros::Buffer tf_buffer_;
  std::unique_ptr<tf2_ros::TransformListener> tf_listener_;
  ros::Publisher cmd_pub_, stats_pub_;
  ros::Subscriber scan_sub_, feat_sub_, odom_sub_, goal_sub_;
  ros::Timer watchdog_;
};

}  // namespace uav_fusion_nav

PLUGINLIB_EXPORT_CLASS(uav_fusion_nav::PolicyNodelet, nodelet::Nodelet)
