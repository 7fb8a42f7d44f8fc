#include "uav_fusion_nav/ros/decision_nodelet.h"

#include <tf2/utils.h>
#include <tf2_geometry_msgs/tf2_geometry_msgs.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "uav_fusion_nav/DecisionStats.h"
#include "uav_fusion_nav/core/observation.h"
#include "uav_fusion_nav/ros/params.h"

namespace uav_fusion_nav {

namespace {
double ms(std::chrono::steady_clock::time_point a, std::chrono::steady_clock::time_point b) {
  return std::chrono::duration<double, std::milli>(b - a).count();
}
}  // namespace

void DecisionNodelet::onInit() {
  ros::NodeHandle& nh = getNodeHandle();
  ros::NodeHandle& pnh = getPrivateNodeHandle();
  std::string mode = "sync";
  try {
    ros_params::getFields(pnh, kDecisionNodeFields, params_);
    ros_params::get(pnh, "odom_frame", odom_frame_);
    ros_params::get(pnh, "decision_mode", mode);
    ros_params::get(pnh, "episode_sync", episode_sync_);
    ros_params::validate(pnh, "", params_);
  } catch (const std::invalid_argument& e) {
    NODELET_FATAL("%s refuses to start: %s", getName().c_str(), e.what());
    throw;
  }
  if (mode != "sync" && mode != "timer") {
    NODELET_FATAL("%s refuses to start: invalid parameter '%s': '%s' is not one of: sync, timer",
                  getName().c_str(), pnh.resolveName("decision_mode").c_str(), mode.c_str());
    throw std::invalid_argument("invalid parameter decision_mode");
  }
  timer_mode_ = mode == "timer";
  std::vector<double> fence;
  if (pnh.hasParam("geofence")) {
    if (!pnh.getParam("geofence", fence) || fence.size() != 4 ||
        !std::all_of(fence.begin(), fence.end(), [](double v) { return std::isfinite(v); }) ||
        !(fence[0] < fence[1] && fence[2] < fence[3])) {
      NODELET_FATAL(
          "%s refuses to start: invalid parameter '%s': expected [x_min, x_max, y_min, y_max] in "
          "metres (odom frame), finite, x_min < x_max, y_min < y_max",
          getName().c_str(), pnh.resolveName("geofence").c_str());
      throw std::invalid_argument("invalid parameter geofence");
    }
    geofence_ = Region{fence[0], fence[1], fence[2], fence[3]};
    have_geofence_ = true;
  }
  decider_ = loadDecider(pnh);
  assembler_ = std::make_unique<ObservationAssembler>(info());
  tf_listener_ = std::make_unique<tf2_ros::TransformListener>(tf_buffer_);
  cmd_pub_ = nh.advertise<geometry_msgs::Twist>("cmd_vel_raw", 1);
  stats_pub_ = nh.advertise<DecisionStats>("decision_stats", 10);
  guard_.setOwner(getName());
  using namespace validation;
  if (assembler_->needsScan()) {
    scan_sub_ = guard_.subscribe(
        nh, "scan_128", 2,
        [this](const auto& m) {
          return checkScan(m, info().lidar.num_bins, info().lidar.angle_min_rad);
        },
        &DecisionNodelet::onScan, this);
  }
  if (info().uses_depth) {
    feat_sub_ = guard_.subscribe(
        nh, "depth_features", 2,
        [this](const auto& m) {
          return checkDepthFeatures(m, info().model_id, static_cast<size_t>(info().feature_dim));
        },
        &DecisionNodelet::onFeatures, this);
  }
  odom_sub_ = guard_.subscribe(
      nh, "odom", 10, [this](const auto& m) { return checkOdometry(m, odom_frame_); },
      &DecisionNodelet::onOdom, this);
  goal_sub_ = guard_.subscribe(nh, "goal", 1, checkGoal, &DecisionNodelet::onGoal, this);
  if (episode_sync_) {  // sync mode: matches inputs to episodes; both: restarts the observation
    episode_sub_ =
        guard_.subscribe(nh, "episode", 10, checkEpisode, &DecisionNodelet::onEpisode, this);
  }
  watchdog_ = nh.createTimer(ros::Duration(params_.stale_timeout_s / 2),
                             &DecisionNodelet::onWatchdog, this);
  if (timer_mode_) {
    decision_timer_ = nh.createTimer(ros::Duration(info().decision_period_s),
                                     &DecisionNodelet::onDecisionTimer, this);
  }
  health_ = std::make_unique<Health>(getName(), "decision (" + info().label + ")", nh, pnh, guard_);
  health_->setRole("goal", InputRole::kEvent);
  if (episode_sub_) health_->setRole("episode", InputRole::kEvent);
  health_->addReport(
      [this, decider = decider_->describe()](double window_s, const HealthConfig& c, auto& stat) {
        stat.add("planner", info().label);
        if (!info().model_id.empty()) stat.add("model id", info().model_id);
        stat.add("decider", decider);
        stat.add("repeated commands", repeats_.load());
        if (info().uses_depth && info().uses_lidar) {
          stat.addf("LiDAR branch ahead of the depth features", "%lu of %lu decisions",
                    lidar_ahead_.load(), decisions_on_features_.load());
        }
        if (assembler_->guide().config().enabled) {
          stat.addf("goal guide",
                    "on; %lu of %lu decisions on the straight line (no path), %lu updated ahead "
                    "of the depth features",
                    guide_straight_.load(), guide_decisions_.load(), guide_ahead_.load());
        }
        monitor_.report(window_s, c, stat);
      });
  health_->start();
  NODELET_INFO("%s: %s, stale after %.2f s, deciding %s", getName().c_str(),
               decider_->describe().c_str(), params_.stale_timeout_s,
               timer_mode_ ? ("every " + std::to_string(info().decision_period_s) + " s").c_str()
               : episode_sync_ ? "on each synchronized set of inputs, its status and its goal"
                               : "on each synchronized set of inputs");
}

void DecisionNodelet::onScan(const sensor_msgs::LaserScanConstPtr& msg) {
  noteStamp(msg->header.stamp);
  scan_ = msg;
  tryDecide();
}

void DecisionNodelet::onFeatures(const DepthFeaturesConstPtr& msg) {
  noteStamp(msg->header.stamp);
  feat_ = msg;
  tryDecide();
}

void DecisionNodelet::onOdom(const nav_msgs::OdometryConstPtr& msg) {
  noteStamp(msg->header.stamp);
  odom_ = msg;
  tryDecide();
}

void DecisionNodelet::onGoal(const geometry_msgs::PoseStampedConstPtr& msg) {
  geometry_msgs::PoseStamped g = *msg;
  if (msg->header.frame_id != odom_frame_) {
    try {
      g = tf_buffer_.transform(*msg, odom_frame_);  // never block: sim time may stand still
    } catch (const tf2::TransformException& e) {
      guard_.reject(goal_sub_.getTopic(),
                    {validation::kNoTransform, "cannot transform the goal into '" + odom_frame_ +
                                                   "' (the previous goal stays): " + e.what()},
                    false);
      return;
    }
  }
  goal_ = g;
  have_goal_ = true;
  tryDecide();
}

void DecisionNodelet::onEpisode(const EpisodeStatusConstPtr& msg) {
  noteStamp(msg->header.stamp);
  status_stamp_ = msg->header.stamp;
  if (msg->step == 0) episode_start_stamp_ = msg->header.stamp;
  const auto& a = msg->arena;  // the same for every status of an episode
  episode_arena_ = Region{a[0], a[1], a[2], a[3]};
  have_episode_arena_ = a[0] < a[1];  // validated: all 0 (unknown) or a proper box
  tryDecide();
}

bool DecisionNodelet::episodeReady(const ros::Time& stamp) const {
  if (!episode_sync_) return true;
  // Statuses come in order on one topic: the latest one at or after `stamp` with its episode's
  // start at or before it says which episode the inputs belong to. A goal stamped before that
  // start is the previous episode's (its successor is still on its way); an unstamped goal
  // (a user's) always counts.
  return status_stamp_ >= stamp && episode_start_stamp_ <= stamp &&
         (goal_.header.stamp.isZero() || goal_.header.stamp >= episode_start_stamp_);
}

void DecisionNodelet::noteStamp(const ros::Time& stamp) {
  double back_s = 0;
  if (time_.jumpedBack(stamp, &back_s)) resetInputs(back_s);
}

void DecisionNodelet::resetInputs(double back_s) {
  NODELET_WARN("%s: time went back by %.2f s; inputs reset, sending zero velocity",
               getName().c_str(), back_s);
  scan_.reset();
  feat_.reset();
  odom_.reset();
  prepared_scan_.reset();
  prepared_odom_.reset();
  tf_buffer_.clear();  // static transforms stay
  last_decision_stamp_ = status_stamp_ = episode_start_stamp_ = ros::Time();
  restart_pending_ = true;
  publish({}, time_.now(), true, 0.0, 0.0, 0.0, Clock::now());
}

bool DecisionNodelet::haveInputs() const {
  return odom_ && have_goal_ && (!assembler_->needsScan() || scan_) &&
         (!info().uses_depth || feat_);
}

void DecisionNodelet::inputSpan(ros::Time* newest, ros::Time* oldest) const {
  *newest = *oldest = odom_->header.stamp;
  auto widen = [&](const ros::Time& t) {
    *newest = std::max(*newest, t);
    *oldest = std::min(*oldest, t);
  };
  if (assembler_->needsScan()) widen(scan_->header.stamp);
  if (info().uses_depth) widen(feat_->header.stamp);
}

bool DecisionNodelet::isNewSyncedSet(const ros::Time& newest, const ros::Time& oldest) const {
  return (newest - oldest).toSec() <= params_.sync_tolerance_s && newest > last_decision_stamp_ &&
         episodeReady(newest);
}

void DecisionNodelet::tryDecide() {
  if (timer_mode_) return;
  ros::Time newest, oldest;
  if (haveInputs()) {
    inputSpan(&newest, &oldest);
    if (isNewSyncedSet(newest, oldest)) {
      decide(newest, oldest);
      return;
    }
    if (isRepeatOfLastDecision(newest, oldest)) {
      decided_feat_ = feat_;
      decided_scan_ = scan_;
      ++repeats_;
      NODELET_WARN_THROTTLE(5.0,
                            "%s: the inputs of %.3f came again (a state nobody answered, "
                            "republished): its command sent again",
                            getName().c_str(), newest.toSec());
      cmd_pub_.publish(last_cmd_);
      return;
    }
  }
  tryPrepareAhead();
}

bool DecisionNodelet::isRepeatOfLastDecision(const ros::Time& newest,
                                             const ros::Time& oldest) const {
  if (last_decision_stamp_.isZero() || newest != last_decision_stamp_ ||
      (newest - oldest).toSec() > params_.sync_tolerance_s) {
    return false;
  }
  return info().uses_depth ? feat_ != decided_feat_ : scan_ != decided_scan_;
}

void DecisionNodelet::tryPrepareAhead() {
  const bool guide = assembler_->guide().config().enabled;
  if (!info().uses_depth || !(guide || info().uses_lidar) || !odom_ || !scan_ || !have_goal_ ||
      (scan_ == prepared_scan_ && odom_ == prepared_odom_)) {
    return;
  }
  const ros::Time newest = std::max(odom_->header.stamp, scan_->header.stamp);
  const ros::Time oldest = std::min(odom_->header.stamp, scan_->header.stamp);
  if (!isNewSyncedSet(newest, oldest)) return;
  const auto& p = odom_->pose.pose;
  const double gx = goal_.pose.position.x, gy = goal_.pose.position.y;
  startOverIfDue(p.position.x, p.position.y, gx, gy);
  if (guide) {
    assembler_->prepareGuide(scan_->ranges.data(), gx, gy, p.position.x, p.position.y,
                             tf2::getYaw(p.orientation));
  }
  if (info().uses_lidar) {
    try {
      decider_->prepareLidar(assembler_->previewLidar(scan_->ranges.data()));
    } catch (const std::exception& e) {  // the decision will run the branch again, and say why
      NODELET_ERROR_THROTTLE(2.0, "%s: the LiDAR branch ahead of the depth features: %s",
                             getName().c_str(), e.what());
    }
  }
  prepared_scan_ = scan_;
  prepared_odom_ = odom_;
}

void DecisionNodelet::startOverIfDue(double x_m, double y_m, double gx_m, double gy_m) {
  // The goal guide's geofence: the parameter, else the sim's arena, else a box 20 m around the
  // UAV and the goal (made again, with an empty map, when a new goal lies outside it).
  const bool own_box = !have_geofence_ && !have_episode_arena_;
  auto fence = [&] {
    if (have_geofence_) return geofence_;
    if (have_episode_arena_) return episode_arena_;
    return Region{std::min(x_m, gx_m) - kGuideBoxMarginM, std::max(x_m, gx_m) + kGuideBoxMarginM,
                  std::min(y_m, gy_m) - kGuideBoxMarginM, std::max(y_m, gy_m) + kGuideBoxMarginM};
  };
  // episodeReady() made episode_start_stamp_ the start of the episode of these inputs
  if (restart_pending_ || (episode_sync_ && episode_start_stamp_ != decided_episode_start_)) {
    guide_fence_ = fence();
    assembler_->restart(guide_fence_);  // as the simulator's observation starts over at reset
  } else if (own_box && assembler_->guide().config().enabled &&
             !guide_fence_.contains(gx_m, gy_m)) {
    guide_fence_ = fence();
    assembler_->restartGuide(guide_fence_);
  }
  restart_pending_ = false;
  decided_episode_start_ = episode_start_stamp_;
}

void DecisionNodelet::onDecisionTimer(const ros::TimerEvent&) {
  // Each input as the sensor last gave it (LiDAR, camera and odometry each at its rate); a stale
  // one means no decision, and the watchdog stops the UAV. Nothing newer since the last: none.
  if (!haveInputs()) return;
  try {
    ros::Time newest, oldest;
    inputSpan(&newest, &oldest);
    if (newest <= last_decision_stamp_ ||
        (time_.now() - oldest).toSec() > params_.stale_timeout_s) {
      return;
    }
    // episode_sync: a new episode has started and some input is still the last episode's (its
    // sensors come at their rates): wait for them, the next tick restarts the observation.
    if (episode_sync_ && episode_start_stamp_ != decided_episode_start_ &&
        oldest < episode_start_stamp_) {
      return;
    }
    decide(newest, oldest);
  } catch (const std::exception& e) {  // nothing may leave a callback
    NODELET_ERROR_THROTTLE(2.0, "%s: decision timer: %s", getName().c_str(), e.what());
  }
}

void DecisionNodelet::decide(const ros::Time& newest, const ros::Time& oldest) {
  const auto t0 = Clock::now();
  const auto& p = odom_->pose.pose;
  const double yaw = tf2::getYaw(p.orientation);
  const double gx = goal_.pose.position.x, gy = goal_.pose.position.y;
  startOverIfDue(p.position.x, p.position.y, gx, gy);
  const Observation obs = assembler_->assemble(
      assembler_->needsScan() ? scan_->ranges.data() : nullptr,
      info().uses_depth ? feat_->features.data() : nullptr, gx, gy, odom_->twist.twist.linear.x,
      odom_->twist.twist.angular.z, p.position.x, p.position.y, yaw);
  if (assembler_->guide().config().enabled) {
    ++guide_decisions_;
    guide_straight_ += !assembler_->guide().guided();
    guide_ahead_ += assembler_->usedPreparedGuide();
  }
  decisions_on_features_ += info().uses_depth;
  const auto t1 = Clock::now();
  VelocityCommand c;
  try {
    c = decider_->decide(obs);
    if (!std::isfinite(c.v_mps) || !std::isfinite(c.w_radps)) {
      throw std::runtime_error("non-finite command (" + std::to_string(c.v_mps) + ", " +
                               std::to_string(c.w_radps) + ")");
    }
  } catch (const std::exception& e) {
    NODELET_ERROR_THROTTLE(2.0, "%s: %s; sending zero velocity", getName().c_str(), e.what());
    c = VelocityCommand{};
    monitor_.recordFailure();
  }
  const auto t2 = Clock::now();
  lidar_ahead_ += decider_->usedPreparedLidar();
  last_decision_stamp_ = newest;
  decided_feat_ = feat_;
  decided_scan_ = scan_;
  last_cmd_.linear.x = c.v_mps;
  last_cmd_.angular.z = c.w_radps;
  publish(c, newest, false, (time_.now() - oldest).toSec(), ms(t0, t1), ms(t1, t2), t0);
}

void DecisionNodelet::onWatchdog(const ros::TimerEvent&) {
  // The clock went back (a bag looped) and no input has shown it yet: start over.
  const ros::Time clock = ros::Time::now();
  if (time_.clockWentBack(clock) && time_.jumpedBack(clock)) {
    resetInputs((last_decision_stamp_ - clock).toSec());
    return;
  }
  const ros::Time now = time_.now();
  if (last_decision_stamp_.isZero()) return;
  const double age = (now - last_decision_stamp_).toSec();
  if (age <= params_.stale_timeout_s) return;
  NODELET_WARN_THROTTLE(5.0, "%s: inputs stale for %.2f s (> %.2f s); sending zero velocity",
                        getName().c_str(), age, params_.stale_timeout_s);
  publish({}, now, true, age, 0.0, 0.0, Clock::now());
}

void DecisionNodelet::publish(const VelocityCommand& c, const ros::Time& stamp, bool stale,
                              double age_s, double pre_ms, double inf_ms, Clock::time_point t0) {
  geometry_msgs::Twist cmd;
  cmd.linear.x = c.v_mps;
  cmd.angular.z = c.w_radps;
  cmd_pub_.publish(cmd);
  DecisionStats s;
  s.header.stamp = stamp;
  s.planner = info().label;
  s.decision_index = decisions_++;
  s.preprocess_ms = static_cast<float>(pre_ms);
  s.inference_ms = static_cast<float>(inf_ms);
  s.total_ms = static_cast<float>(ms(t0, Clock::now()));
  monitor_.record(s.total_ms, stale);
  s.max_input_age_ms = static_cast<float>(1e3 * age_s);
  s.stale = stale;
  s.command = cmd;
  stats_pub_.publish(s);
}

}  // namespace uav_fusion_nav
