// cmd_vel_raw + velodyne_points + odom -> cmd_vel: a thin shell over core::SafetyChecker (OctoMap
// built from the clouds, rollouts with the simulator's kinematic model; the check also reads the
// latest cloud's points, which go into the map after the command has gone out). `enabled: false`
// makes it a pass-through so the raw planner can be evaluated; stale inputs stop the UAV. Every
// input goes through its validator (InputGuard): a bad cloud or odom is dropped (and goes stale), a
// bad command is answered with zero. Time running back by more than 1 s resets map and inputs.
#include <geometry_msgs/Twist.h>
#include <nav_msgs/Odometry.h>
#include <nodelet/nodelet.h>
#include <ros/ros.h>
#include <sensor_msgs/PointCloud2.h>
#include <tf2/utils.h>
#include <tf2_geometry_msgs/tf2_geometry_msgs.h>
#include <tf2_ros/buffer.h>
#include <tf2_ros/transform_listener.h>

#include <array>
#include <chrono>
#include <memory>
#include <pluginlib/class_list_macros.hpp>
#include <vector>

#include "uav_fusion_nav/EpisodeStatus.h"
#include "uav_fusion_nav/SafetyStatus.h"
#include "uav_fusion_nav/core/safety_checker.h"
#include "uav_fusion_nav/core/scan_motion.h"
#include "uav_fusion_nav/core/simulator.h"
#include "uav_fusion_nav/ros/conversions.h"
#include "uav_fusion_nav/ros/health.h"
#include "uav_fusion_nav/ros/input_guard.h"
#include "uav_fusion_nav/ros/nodelet_params.h"
#include "uav_fusion_nav/ros/params.h"
#include "uav_fusion_nav/ros/trace.h"

namespace uav_fusion_nav {

class SafetyFilterNodelet : public nodelet::Nodelet {
 private:
  void onInit() override {
    ros::NodeHandle& nh = getNodeHandle();
    ros::NodeHandle& pnh = getPrivateNodeHandle();
    SafetyConfig c;
    UavConfig uav;
    try {
      const SimConfig sim = parseSimConfig(ros_params::getTree(pnh, "sim"), "ROS parameters");
      uav = sim.uav;
      c.min_clearance_m = sim.episode.d_coll_m;       // what the simulator calls a collision
      c.scan_margin_m = 2.0 * sim.lidar.noise_std_m;  // the next scan's returns may fall short
      ros_params::get(pnh, "enabled", c.enabled);
      ros_params::get(pnh, "planar", c.planar);
      ros_params::getFields(pnh, kSafetyFields, c);
      ros_params::getFields(pnh, kSafetyFilterNodeFields, params_);
      ScanMotionConfig motion;
      ros_params::get(pnh, "motion/enabled", motion.enabled);
      ros_params::getFields(pnh, kScanMotionFields, motion, "motion");
      ros_params::validate(pnh, "", motion, "safety.");
      ros_params::get(pnh, "odom_frame", odom_frame_);
      ros_params::validate(pnh, "", c, "safety.");
      ros_params::validate(pnh, "", params_);
      checker_ = std::make_unique<SafetyChecker>(c, uav);
      motion_ = std::make_unique<ScanMotion>(motion);
    } catch (const ConfigError& e) {
      NODELET_FATAL("safety_filter refuses to start: invalid parameter '%s': %s",
                    ros_params::paramName(pnh, "sim", e.field()).c_str(), e.reason().c_str());
      throw;
    } catch (const std::exception& e) {
      NODELET_FATAL("safety_filter refuses to start: %s", e.what());
      throw;
    }
    tf_listener_ = std::make_unique<tf2_ros::TransformListener>(tf_buffer_);
    cmd_pub_ = nh.advertise<geometry_msgs::Twist>("cmd_vel", 1);
    cmd_topic_ = cmd_pub_.getTopic();  // once: getTopic() copies the name, the trace reads it
    status_pub_ = nh.advertise<SafetyStatus>("safety_status", 10);
    guard_.setOwner(getName());
    cmd_sub_ = guard_.subscribe(nh, "cmd_vel_raw", 1, validation::checkTwist,
                                &SafetyFilterNodelet::onCmd, this, &SafetyFilterNodelet::onBadCmd);
    odom_sub_ = guard_.subscribe(
        nh, "odom", 10, [this](const auto& m) { return validation::checkOdometry(m, odom_frame_); },
        &SafetyFilterNodelet::onOdom, this);
    if (c.enabled) {
      cloud_sub_ = guard_.subscribe(nh, "velodyne_points", 2, validation::checkPointCloud,
                                    &SafetyFilterNodelet::onCloud, this);
      // A new episode of the sim is a new world: the map starts empty (as the depth stack does).
      episode_sub_ = guard_.subscribe(nh, "episode", 10, validation::checkEpisode,
                                      &SafetyFilterNodelet::onEpisode, this);
    }
    health_ = std::make_unique<Health>(getName(), "safety filter", nh, pnh, guard_);
    health_->setRole("episode", InputRole::kEvent);
    health_->addReport(
        [this, enabled = c.enabled](double window_s, const HealthConfig& hc, auto& stat) {
          stat.add("enabled", enabled ? "true" : "false");
          monitor_.report(window_s, hc, stat);
        });
    health_->start();
    NODELET_INFO(
        "safety_filter: %s, OctoMap %.2f m, horizon %.1f s, keeps %.2f m from mapped "
        "obstacles (%.3f m more from the latest scan's points); moving obstacles %s",
        c.enabled ? "enabled" : "pass-through", c.resolution_m, c.horizon_s,
        checker_->requiredClearance(), c.scan_margin_m,
        motion_->config().enabled ? "tracked (safety_filter/motion)" : "not tracked");
  }

  void onEpisode(const EpisodeStatusConstPtr& msg) {
    noteStamp(msg->header.stamp);
    if (msg->step != 0 || msg->header.stamp == episode_start_) return;
    episode_start_ = msg->header.stamp;
    checker_->reset();
    // A cloud still waiting for its pose is the last episode's world: not this one's map.
    if (pending_cloud_ && pending_cloud_->header.stamp < episode_start_) pending_cloud_.reset();
    // The episode's first cloud may have been read (or mapped) before this status: it goes into
    // the new map after the next check.
    motion_->reset();  // nothing moved from the last episode's world into this one
    if (!xyz_stamp_.isZero() && xyz_stamp_ >= episode_start_) {
      unmapped_ = true;
      motion_->update(xyz_.data(), xyz_.size() / 3, xyz_origin_[2], checker_->config().band_m,
                      xyz_stamp_.toSec());  // the episode's first scan: no velocity yet
    } else {
      unmapped_ = false;
      cloud_stamp_ = xyz_stamp_ = ros::Time();
    }
    readPending();
  }

  void onOdom(const nav_msgs::OdometryConstPtr& msg) {
    noteStamp(msg->header.stamp);
    odom_ = msg;
    // A cloud that came before the odometry of its stamp is placed now, while the stack decides,
    // rather than on the command's critical path.
    guard_.run(cloud_sub_.getTopic(), [this] { readPending(); });
  }

  void onCloud(const sensor_msgs::PointCloud2ConstPtr& msg) {
    noteStamp(msg->header.stamp);
    if (msg->header.stamp < episode_start_) return;  // the previous episode's world
    pending_cloud_ = msg;
    readPending();
  }

  /// Time went back by more than the detector's threshold (a looping bag): what was mapped and
  /// received belongs to another timeline. Start over as at start-up.
  void noteStamp(const ros::Time& stamp) {
    double back_s = 0;
    if (!time_.jumpedBack(stamp, &back_s)) return;
    NODELET_WARN("safety_filter: time went back by %.2f s; map and inputs reset", back_s);
    checker_->reset();
    motion_->reset();
    tf_buffer_.clear();  // static transforms stay
    odom_.reset();
    pending_cloud_.reset();
    unmapped_ = false;
    cloud_stamp_ = xyz_stamp_ = episode_start_ = ros::Time();
  }

  /// Reads the latest cloud into odom-frame points (xyz_) once tf can place it; the check reads
  /// them exactly, and the map takes them after the check (mapRead()), off the command's critical
  /// path (the OctoMap insertion costs more than the check). A cloud read before still unmapped
  /// (clouds faster than commands) is mapped first. Never waits on tf: in lockstep the sim clock
  /// stands still until a command goes out, so a blocking lookup would deadlock the loop. The
  /// cloud has passed validation::checkPointCloud, so cloudXyz finds float32 x, y, z.
  void readPending() {
    if (!pending_cloud_) return;
    const sensor_msgs::PointCloud2ConstPtr msg = pending_cloud_;
    geometry_msgs::TransformStamped t;
    if (!cloudTransform(msg->header, &t)) return;  // retried on the next command
    pending_cloud_.reset();
    mapRead();
    // Each of x, y, z at its own offset (it[1], it[2] after an "x" iterator read the 4 and 8 bytes
    // after x, past the point when x was not first: a heap-buffer-overflow fuzz_pointcloud found),
    // then into the odometry frame (NaN points, no return, stay NaN and are skipped).
    xyz_stamp_ = ros::Time();  // xyz_ is this cloud's once it is read
    conversions::cloudXyz(*msg, t.transform, &xyz_);
    const auto& o = t.transform.translation;
    xyz_origin_ = {o.x, o.y, o.z};
    // What moved since the last cloud: its points are rolled forward in the check, not mapped.
    motion_->update(xyz_.data(), xyz_.size() / 3, o.z, checker_->config().band_m,
                    msg->header.stamp.toSec());
    cloud_stamp_ = xyz_stamp_ = msg->header.stamp;
    unmapped_ = true;
  }

  /// The cloud readPending() read, into the map (once).
  void mapRead() {
    if (!unmapped_) return;
    unmapped_ = false;
    checker_->insertCloud(xyz_.data(), xyz_.size() / 3, xyz_origin_[0], xyz_origin_[1],
                          xyz_origin_[2], motion_->velocities().data());
  }

  /// odom <- cloud frame at the cloud's stamp: from tf, or else from the odometry of the same stamp
  /// (its pose is odom -> base_link) and the static base_link -> sensor mount. The fallback matters
  /// at start-up: the sim's first odom -> base_link goes out once, before this listener may have
  /// connected, and /tf is not latched, so tf alone left the first command without a map (stale:
  /// the UAV stood still for one decision, and the first episode differed from in-process).
  bool cloudTransform(const std_msgs::Header& h, geometry_msgs::TransformStamped* t) {
    try {
      *t = tf_buffer_.lookupTransform(odom_frame_, h.frame_id, h.stamp);
      return true;
    } catch (const tf2::TransformException&) {
    }
    if (!odom_ || odom_->header.stamp != h.stamp || odom_->header.frame_id != odom_frame_) {
      return false;  // odom of this stamp has not arrived yet
    }
    try {
      const auto mount =
          tf_buffer_.lookupTransform(odom_->child_frame_id, h.frame_id, ros::Time(0));
      tf2::Transform body, sensor;
      tf2::fromMsg(odom_->pose.pose, body);
      tf2::fromMsg(mount.transform, sensor);
      t->header.stamp = h.stamp;
      t->header.frame_id = odom_frame_;
      t->child_frame_id = h.frame_id;
      t->transform = tf2::toMsg(body * sensor);
      return true;
    } catch (const tf2::TransformException&) {
      return false;
    }
  }

  /// A command that failed validation::checkTwist: answered with zero (the UAV stops).
  void onBadCmd(const geometry_msgs::TwistConstPtr& msg) {
    SafetyResult r;
    r.action = SafetyAction::kStopped;
    respond(*msg, r, std::chrono::steady_clock::now());
  }

  void onCmd(const geometry_msgs::TwistConstPtr& msg) {
    const auto t0 = std::chrono::steady_clock::now();
    // A failure to map the cloud is the cloud's (counted there); the command is still answered.
    guard_.run(cloud_sub_.getTopic(), [this] { readPending(); });
    SafetyResult r;
    const ros::Time clock = ros::Time::now();
    if (time_.clockWentBack(clock)) noteStamp(clock);  // and no message has shown it yet
    const ros::Time now = time_.now();
    const bool stale =
        !odom_ || isStale(now, odom_->header.stamp, params_.stale_timeout_s) ||
        (checker_->config().enabled &&
         (cloud_stamp_.isZero() || isStale(now, cloud_stamp_, params_.stale_timeout_s)));
    if (stale) {
      NODELET_WARN_THROTTLE(5.0, "safety_filter: odom or cloud older than %.2f s; stopping",
                            params_.stale_timeout_s);
      r.action = SafetyAction::kStale;
    } else {
      const auto& p = odom_->pose.pose;
      UavState s{p.position.x, p.position.y, tf2::getYaw(p.orientation),
                 odom_->twist.twist.linear.x, odom_->twist.twist.angular.z};
      // The latest cloud, as points: where it sees an obstacle, the clearance is exact; the map
      // holds the clouds before it (and this one, when it came in a command earlier).
      ScanPoints scan;
      if (!xyz_stamp_.isZero() && xyz_stamp_ == cloud_stamp_) {
        scan = {xyz_.data(), xyz_.size() / 3, xyz_origin_[2], motion_->velocities().data()};
      }
      r = checker_->check(s, p.position.z, {msg->linear.x, msg->angular.z}, scan);
      if (r.action == SafetyAction::kModified || r.action == SafetyAction::kStopped) {
        NODELET_DEBUG("safety_filter: %s (%.2f, %.2f) -> (%.2f, %.2f), clearance %.2f m",
                      r.action == SafetyAction::kModified ? "modified" : "stopped", msg->linear.x,
                      msg->angular.z, r.applied.v_mps, r.applied.w_radps, r.min_clearance_m);
      }
    }
    respond(*msg, r, t0);
    // The latest cloud into the map once the command has gone: the next check reads it there.
    guard_.run(cloud_sub_.getTopic(), [this] {
      mapRead();
      checker_->releaseRetired();  // the last episode's map, if a new one started
    });
  }

  /// Publishes cmd_vel (zero unless the check passed or changed it) and its SafetyStatus.
  void respond(const geometry_msgs::Twist& requested, const SafetyResult& r,
               std::chrono::steady_clock::time_point t0) {
    geometry_msgs::Twist out;
    if (r.action != SafetyAction::kStale) {
      out.linear.x = r.applied.v_mps;
      out.angular.z = r.applied.w_radps;
    }
    trace::event(getName(), "sending", cmd_topic_);  // before: the sim may log it first
    cmd_pub_.publish(out);
    SafetyStatus status;
    status.header.stamp = time_.now();
    status.requested = requested;
    status.action = static_cast<uint8_t>(r.action);
    status.applied = out;
    status.min_clearance_m = static_cast<float>(r.min_clearance_m);
    status.candidates_checked = r.candidates_checked;
    status.check_ms = static_cast<float>(
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
    status_pub_.publish(status);
    monitor_.record(status.action, status.check_ms);
  }

  InputGuard guard_;  // before the subscribers, which call into it
  TimeJumpDetector time_;
  std::unique_ptr<SafetyChecker> checker_;
  std::unique_ptr<ScanMotion> motion_;  // velocities of the latest cloud's points (xyz_)
  SafetyFilterNodeParams params_;
  std::string odom_frame_ = "odom";
  nav_msgs::OdometryConstPtr odom_;
  ros::Time cloud_stamp_;  // the latest cloud read (xyz_): the map is as fresh as it
  sensor_msgs::PointCloud2ConstPtr pending_cloud_;  // not read yet (no tf for it yet)
  ros::Time episode_start_;
  std::vector<float> xyz_;  // the latest cloud read, in odom_frame (stamp xyz_stamp_)
  ros::Time xyz_stamp_;
  std::array<double, 3> xyz_origin_{};  // its sensor's position
  bool unmapped_ = false;               // xyz_ is not in the map yet
  tf2_ros::Buffer tf_buffer_;
  std::unique_ptr<tf2_ros::TransformListener> tf_listener_;
  ros::Publisher cmd_pub_, status_pub_;
  std::string cmd_topic_;  // cmd_pub_'s resolved name, as InputGuard keeps each input's
  ros::Subscriber cmd_sub_, odom_sub_, cloud_sub_, episode_sub_;
  SafetyMonitor monitor_;
  std::unique_ptr<Health> health_;  // last: its timer reads the guard and the monitor
};

}  // namespace uav_fusion_nav

PLUGINLIB_EXPORT_CLASS(uav_fusion_nav::SafetyFilterNodelet, nodelet::Nodelet)
