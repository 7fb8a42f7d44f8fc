// The ROS shell every decision maker shares (the TorchScript policy, APF, DWA): scan_128 (+
// depth_features for models that use depth) + odom + goal -> cmd_vel_raw and decision_stats.
// It decides once per set of inputs whose stamps agree within sync_tolerance_s (decision_mode
// sync, behind the lockstep sim) or every trained decision period on the latest inputs
// (decision_mode timer, sensors at rates of their own), turns the goal into
// the odom frame through tf2 (never blocking), sends zero velocity when inputs go stale
// (stale_timeout_s) and never publishes a non-finite command. Every input passes its validator
// (InputGuard) or is dropped; its status on /diagnostics (Health) adds the model id and the
// decision time to the inputs'; time running backwards by more than 1 s (a looping bag) resets the
// inputs, as at start-up. With episode_sync (behind the lockstep sim, which stamps an EpisodeStatus
// with every state and the goal of each episode with its first state) a decision in sync mode also
// waits for the status of its stamp and for a goal stamped at or after that episode's start: the
// goal topic and the sensors are separate connections, so the first state of an episode may
// otherwise be decided on the previous episode's goal. In timer mode episode_sync restarts the
// observation at each episode's start once every input is of the new episode (the sim's free
// mode: each episode a new world). Each decision's inputs become the decider's Observation (core
// ObservationAssembler: normalised, with the LiDAR history, track memory and goal guide it reads)
// and the core Decider maps it to the command; a subclass only loads its decider (loadDecider).
#pragma once

#include <geometry_msgs/PoseStamped.h>
#include <geometry_msgs/Twist.h>
#include <nav_msgs/Odometry.h>
#include <nodelet/nodelet.h>
#include <ros/ros.h>
#include <sensor_msgs/LaserScan.h>
#include <tf2_ros/buffer.h>
#include <tf2_ros/transform_listener.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <memory>
#include <string>

#include "uav_fusion_nav/DepthFeatures.h"
#include "uav_fusion_nav/EpisodeStatus.h"
#include "uav_fusion_nav/core/decider.h"
#include "uav_fusion_nav/core/geometry.h"
#include "uav_fusion_nav/ros/health.h"
#include "uav_fusion_nav/ros/input_guard.h"
#include "uav_fusion_nav/ros/nodelet_params.h"

namespace uav_fusion_nav {

class DecisionNodelet : public nodelet::Nodelet {
 protected:
  /// Loads the decider (core makeDecider) from the private parameters; throws (after
  /// NODELET_FATAL) to refuse to start.
  virtual std::unique_ptr<Decider> loadDecider(ros::NodeHandle& pnh) = 0;

 private:
  using Clock = std::chrono::steady_clock;
  /// What the decider reads: its subscriptions, validators, timer period and labels.
  const DeciderInfo& info() const { return decider_->info(); }

  void onInit() override;
  void onScan(const sensor_msgs::LaserScanConstPtr& msg);
  void onFeatures(const DepthFeaturesConstPtr& msg);
  void onOdom(const nav_msgs::OdometryConstPtr& msg);
  void onGoal(const geometry_msgs::PoseStampedConstPtr& msg);
  void onEpisode(const EpisodeStatusConstPtr& msg);
  /// episode_sync: the status of `stamp` has arrived and the goal belongs to its episode.
  bool episodeReady(const ros::Time& stamp) const;
  /// Sync mode: inputs stamped `oldest` .. `newest` are one set (within sync_tolerance_s), newer
  /// than the last decision's, and (episode_sync) their episode is known.
  bool isNewSyncedSet(const ros::Time& newest, const ros::Time& oldest) const;
  /// Resets the inputs when `stamp` shows time went backwards.
  void noteStamp(const ros::Time& stamp);
  void resetInputs(double back_s);
  /// Sync mode: decides when the latest inputs form a new synchronized set; sends the last
  /// command again when they are the last decision's inputs once more (isRepeatOfLastDecision);
  /// else tryPrepareAhead().
  void tryDecide();
  /// Sync mode: the inputs of the last decision's stamp came again as new messages (the depth
  /// features, or the scan for a model without depth): the lockstep sim republishes a state
  /// nobody answered, e.g. when a command was lost while a subscriber downstream was still
  /// connecting. The decision stands; only its command is sent again, so the loop goes on.
  bool isRepeatOfLastDecision(const ros::Time& newest, const ros::Time& oldest) const;
  /// Sync mode, a model with depth features: once the scan, the odometry, the goal and
  /// (episode_sync) the status of their stamp are in, the coming decision's work on them while
  /// the depth CNN still runs, so that it leaves the command's critical path: the goal guide's
  /// update (ObservationAssembler::prepareGuide) and the actor's LiDAR branch
  /// (Decider::prepareLidar, a fusion model that splits it off). Once per scan and odometry.
  void tryPrepareAhead();
  /// Starts the observation over at start-up, after a time jump and at a new episode
  /// (episode_sync), and the goal guide's map alone when the goal leaves a box of our own.
  void startOverIfDue(double x_m, double y_m, double gx_m, double gy_m);
  /// Timer mode: decides on the latest inputs if each is at most stale_timeout_s old.
  void onDecisionTimer(const ros::TimerEvent&);
  void decide(const ros::Time& newest, const ros::Time& oldest);
  bool haveInputs() const;
  /// The newest and oldest stamps of the latest inputs (haveInputs()).
  void inputSpan(ros::Time* newest, ros::Time* oldest) const;
  void onWatchdog(const ros::TimerEvent&);
  void publish(const VelocityCommand& c, const ros::Time& stamp, bool stale, double age_s,
               double pre_ms, double inf_ms, Clock::time_point t0);

  InputGuard guard_;  // before the subscribers, which call into it
  TimeJumpDetector time_;
  std::unique_ptr<Decider> decider_;
  std::unique_ptr<ObservationAssembler> assembler_;  // the decider's observation, LiDAR history
  bool have_goal_ = false;
  /// The goal guide's geofence (~geofence, odom frame), or the sim's arena of the episode
  /// (episode_sync); without either, a box this far around the UAV and the goal at each restart.
  static constexpr double kGuideBoxMarginM = 20.0;
  Region geofence_, episode_arena_, guide_fence_;  // guide_fence_: the one in use
  bool have_geofence_ = false, have_episode_arena_ = false;
  std::atomic<unsigned long> guide_decisions_{0}, guide_straight_{0}, guide_ahead_{0},
      decisions_on_features_{0}, lidar_ahead_{0};  // for /diagnostics
  DecisionNodeParams params_;                      // stale_timeout_s, sync_tolerance_s
  bool timer_mode_ = false, episode_sync_ = false;
  std::string odom_frame_ = "odom";
  sensor_msgs::LaserScanConstPtr scan_;
  DepthFeaturesConstPtr feat_;
  nav_msgs::OdometryConstPtr odom_;
  sensor_msgs::LaserScanConstPtr prepared_scan_;  // tryPrepareAhead()'s inputs, once each
  nav_msgs::OdometryConstPtr prepared_odom_;
  geometry_msgs::PoseStamped goal_;
  ros::Time last_decision_stamp_;
  // the last decision's triggering input (features, or the scan without depth) and its command
  DepthFeaturesConstPtr decided_feat_;
  sensor_msgs::LaserScanConstPtr decided_scan_;
  geometry_msgs::Twist last_cmd_;
  std::atomic<unsigned long> repeats_{0};  // commands sent again (for /diagnostics)
  // The next decision starts the observation's history over (start-up, a time jump; with
  // episode_sync each episode's first decision too). Without episode_sync (a real robot) episodes
  // are not seen: only start-up and time jumps.
  bool restart_pending_ = true;
  ros::Time decided_episode_start_;  // episode_sync: the start of the last decision's episode
  ros::Time status_stamp_,
      episode_start_stamp_;  // episode_sync: latest status, its episode's start
  uint64_t decisions_ = 0;
  tf2_ros::Buffer tf_buffer_;
  std::unique_ptr<tf2_ros::TransformListener> tf_listener_;
  ros::Publisher cmd_pub_, stats_pub_;
  ros::Subscriber scan_sub_, feat_sub_, odom_sub_, goal_sub_, episode_sub_;
  ros::Timer watchdog_, decision_timer_;
  DecisionMonitor monitor_;
  std::unique_ptr<Health> health_;  // last: its timer reads the guard and the monitor
};

}  // namespace uav_fusion_nav
