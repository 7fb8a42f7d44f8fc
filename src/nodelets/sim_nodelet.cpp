// The headless simulator as a nodelet: a thin ROS door onto core::Simulator (the same class the
// trainer drives through the Python bindings). Lockstep (one decision step per cmd_vel) or
// free-running at a real-time factor: the core's physics steps with the latest cmd_vel and each
// sensor published at a rate of its own (core::SensorSchedule), scheduled by a wall timer (never by
// sleeping).
#include <geometry_msgs/Twist.h>
#include <nodelet/nodelet.h>
#include <ros/package.h>
#include <ros/ros.h>
#include <rosgraph_msgs/Clock.h>
#include <tf2_ros/static_transform_broadcaster.h>
#include <tf2_ros/transform_broadcaster.h>

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <memory>
#include <mutex>
#include <nlohmann/json.hpp>
#include <pluginlib/class_list_macros.hpp>

#include "uav_fusion_nav/ResetEpisode.h"
#include "uav_fusion_nav/core/episode_summary.h"
#include "uav_fusion_nav/core/sensor_schedule.h"
#include "uav_fusion_nav/core/simulator.h"
#include "uav_fusion_nav/ros/conversions.h"
#include "uav_fusion_nav/ros/health.h"
#include "uav_fusion_nav/ros/input_guard.h"
#include "uav_fusion_nav/ros/nodelet_params.h"
#include "uav_fusion_nav/ros/params.h"
#include "uav_fusion_nav/ros/trace.h"

namespace uav_fusion_nav {

namespace {
// Sim time starts here rather than at 0, where ros::Time(0) means "latest" to tf2.
constexpr double kClockStartS = 1.0;
// Free mode: seconds of sim time the schedule may lag the wall clock (x real_time_factor) before
// it slips instead of catching up in a burst (a loaded machine).
constexpr double kMaxLagS = 0.25;
}  // namespace

class SimNodelet : public nodelet::Nodelet {
 private:
  void onInit() override {
    ros::NodeHandle& nh = getNodeHandle();
    ros::NodeHandle& pnh = getPrivateNodeHandle();
    SimConfig config;
    try {
      config = parseSimConfig(ros_params::getTree(pnh, "sim"), "ROS parameters");
    } catch (const ConfigError& e) {
      refuse("invalid parameter '" + ros_params::paramName(pnh, "sim", e.field()) +
             "': " + e.reason());
    }
    std::string scenario = "training", mode = "lockstep";
    ros_params::get(pnh, "scenario", scenario);
    ros_params::get(pnh, "mode", mode);
    ros_params::getFields(pnh, kSimNodeFields, params_);
    ros_params::getFields(pnh, kSimNodeIntFields, params_);
    ros_params::get(pnh, "auto_reset", auto_reset_);
    ros_params::get(pnh, "episode_log", episode_log_);
    ros_params::get(pnh, "odom_frame", odom_frame_);
    ros_params::get(pnh, "base_frame", base_frame_);
    ros_params::get(pnh, "lidar_frame", lidar_frame_);
    ros_params::get(pnh, "camera_frame", camera_frame_);
    try {
      ros_params::getFields(pnh, kSensorRatesFields, rates_);
      ros_params::validate(pnh, "", rates_);
    } catch (const std::invalid_argument& e) {
      refuse(e.what());
    }
    if (mode != "lockstep" && mode != "free") {
      refuse("invalid parameter '" + pnh.resolveName("mode") + "': '" + mode +
             "' is not one of: lockstep, free");
    }
    lockstep_ = mode == "lockstep";
    try {
      ros_params::validate(pnh, "", params_);
    } catch (const std::invalid_argument& e) {
      refuse(e.what());
    }
    try {
      sim_ = std::make_unique<Simulator>(config, loadScenario(resolveScenario(scenario)));
    } catch (const ConfigError& e) {
      refuse(std::string("cannot load scenario: ") + e.what());
    }
    schedule_ = std::make_unique<SensorSchedule>(config.uav.dt_s, rates_);
    if (!episode_log_.empty()) {
      std::filesystem::create_directories(std::filesystem::path(episode_log_).parent_path());
      log_.open(episode_log_, std::ios::app);
      if (!log_) refuse("cannot open episode_log '" + episode_log_ + "' for writing");
    }

    cloud_pub_ = nh.advertise<sensor_msgs::PointCloud2>("velodyne_points", 2);
    depth_pub_ = nh.advertise<sensor_msgs::Image>("camera/depth/image_rect_raw", 2);
    info_pub_ = nh.advertise<sensor_msgs::CameraInfo>("camera/depth/camera_info", 2);
    odom_pub_ = nh.advertise<nav_msgs::Odometry>("odom", 10);
    goal_pub_ = nh.advertise<geometry_msgs::PoseStamped>("goal", 1, true);
    episode_pub_ = nh.advertise<EpisodeStatus>("episode", 10, true);
    clock_pub_ = nh.advertise<rosgraph_msgs::Clock>("/clock", 10);
    // Ground truth for evaluation and recording only: nothing in the stack subscribes to it.
    truth_odom_pub_ = nh.advertise<nav_msgs::Odometry>("ground_truth/odom", 10);
    truth_obstacles_pub_ = nh.advertise<ObstacleStates>("ground_truth/obstacles", 10);
    static_tf_.sendTransform(
        {conversions::mountTransform(config.lidar.mount, base_frame_, lidar_frame_, false, stamp()),
         conversions::mountTransform(config.camera.mount, base_frame_, camera_frame_, true,
                                     stamp())});
    guard_.setOwner(getName());
    cmd_sub_ = guard_.subscribe(nh, "cmd_vel", 1, validation::checkTwist, &SimNodelet::onCmd, this,
                                &SimNodelet::onBadCmd);
    reset_srv_ = nh.advertiseService("reset_episode", &SimNodelet::onReset, this);

    seed_ = static_cast<uint64_t>(params_.seed);
    index_ = static_cast<uint64_t>(params_.episode_index);
    {
      std::lock_guard<std::mutex> lock(mu_);
      startEpisode();
    }
    // Free: the timer runs the schedule up to the wall clock's sim time; it ticks at least as
    // often as the fastest stream.
    const double fastest_s = std::min({config.uav.dt_s, 1.0 / rates_.lidar_rate_hz,
                                       1.0 / rates_.camera_rate_hz, 1.0 / rates_.odom_rate_hz});
    const double period = lockstep_ ? params_.republish_period_s
                                    : std::max(1e-3, fastest_s / params_.real_time_factor);
    timer_ = nh.createWallTimer(ros::WallDuration(period), &SimNodelet::onTimer, this);
    health_ = std::make_unique<Health>(getName(), "simulator", nh, pnh, guard_);
    health_->setRole("cmd_vel", InputRole::kOptional);  // without commands the UAV hovers
    health_->addReport([this, mode](double, const HealthConfig&, auto& stat) {
      std::lock_guard<std::mutex> lock(mu_);
      stat.add("scenario", sim_->scenario().name);
      stat.add("mode", mode);
      stat.add("episode index", index_);
      stat.add("step", sim_->stepCount());
      stat.add("episodes done", episodes_done_);
      stat.add("successful episodes", successes_);
    });
    health_->start();
    char free_info[160];
    std::snprintf(free_info, sizeof(free_info),
                  ", real-time factor %g, LiDAR %g Hz, camera %g Hz, odom %g Hz",
                  params_.real_time_factor, rates_.lidar_rate_hz, rates_.camera_rate_hz,
                  rates_.odom_rate_hz);
    NODELET_INFO(
        "sim: scenario '%s' (%s), seed %d from episode %d, %s mode%s, decision period %.2f s",
        sim_->scenario().name.c_str(), sim_->scenario().source.c_str(), params_.seed,
        params_.episode_index, mode.c_str(), lockstep_ ? "" : free_info,
        config.uav.decisionPeriod());
  }

  [[noreturn]] void refuse(const std::string& why) {
    NODELET_FATAL("sim refuses to start: %s", why.c_str());
    throw std::invalid_argument(why);
  }

  /// A file path as given, else a path relative to the package (scenarios/dynamic/crossing.yaml),
  /// else a name (or family/name, e.g. validation/forest) in scenarios/.
  std::string resolveScenario(const std::string& s) const {
    if (std::filesystem::exists(s)) return s;
    const std::string package = ros::package::getPath("uav_fusion_nav");
    if (std::filesystem::exists(package + "/" + s)) return package + "/" + s;
    const bool has_suffix = s.size() > 5 && s.substr(s.size() - 5) == ".yaml";
    const std::string in_package = package + "/scenarios/" + s + (has_suffix ? "" : ".yaml");
    return std::filesystem::exists(in_package) ? in_package : s;
  }

  /// Lockstep: the core's sim time; free: the schedule's tick (sensors sample between physics
  /// steps).
  ros::Time stamp() const {
    return ros::Time(kClockStartS + (!sim_ ? 0.0 : lockstep_ ? sim_->simTime() : now_s_));
  }

  // ---- episodes ------------------------------------------------------------------------------
  void startEpisode() {
    response_ms_.clear();
    sim_->reset(seed_, index_);
    wall_start_ = std::chrono::steady_clock::now();
    // Free: every stream starts over at the episode's first state, sampled below; the wall
    // clock's sim time goes on from here (the reset's jump of one decision period is not waited).
    now_s_ = sim_->simTime();
    schedule_->restart(now_s_);
    anchor_sim_s_ = now_s_;
    anchor_wall_ = ros::WallTime::now();
    goal_pub_.publish(conversions::goalPose(sim_->episode(), sim_->config().uav.altitude_m,
                                            odom_frame_, stamp()));
    publishAll();
  }

  void finishEpisode() {
    const Outcome o = sim_->outcome();
    ++episodes_done_;
    if (o == Outcome::kSuccess) ++successes_;
    const double wall_s =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start_).count();
    NODELET_INFO(
        "sim: episode %lu of '%s' ended in %s after %d steps, return %.1f, path %.1f m "
        "(%d/%d successful so far)",
        static_cast<unsigned long>(index_), sim_->scenario().name.c_str(), outcomeName(o),
        sim_->stepCount(), sim_->episodeReturn(), sim_->pathLength(), successes_, episodes_done_);
    if (log_) {
      // the core's schema (EpisodeSummary) and this node's own fields beside it
      nlohmann::json j = EpisodeSummary::of(*sim_).toJson();
      j["end_stamp_s"] = stamp().toSec();  // ROS stamp of the last step: stamps of this episode's
                                           // decisions lie after the previous episode's
      j["wall_time_s"] = wall_s;
      if (!response_ms_.empty()) {
        std::sort(response_ms_.begin(), response_ms_.end());
        auto q = [&](double f) {
          return response_ms_[static_cast<size_t>(f * (response_ms_.size() - 1))];
        };
        j["response_ms"] = {{"p50", q(0.5)},
                            {"p99", q(0.99)},
                            {"max", response_ms_.back()},
                            {"n", response_ms_.size()}};
      }
      log_ << j.dump() << std::endl;
    }
    if (params_.max_episodes > 0 && episodes_done_ >= params_.max_episodes) {
      NODELET_INFO("sim: %d episodes done (%d successful, %.1f %%); shutting down", episodes_done_,
                   successes_, 100.0 * successes_ / episodes_done_);
      finished_ = true;
      ros::requestShutdown();
      return;
    }
    if (auto_reset_) {
      ++index_;
      startEpisode();
    }
  }

  /// Lockstep: one decision.
  void stepOnce(double v, double w) {
    if (finished_ || sim_->outcome() != Outcome::kRunning) return;
    sim_->step(v, w);
    // An episode's last step goes out without sensor frames: in lockstep every command steps the
    // sim, so a decision on the final observation would land as the next episode's first command.
    const bool ended = sim_->outcome() != Outcome::kRunning;
    publishAll(false, !ended);
    if (ended) finishEpisode();
  }

  /// Clock, odom, tf and EpisodeStatus; with `sensors` also the depth image and the cloud. The
  /// status goes before the sensors and the image before the cloud: the stack's longest path is
  /// the depth CNN, which waits for the status of its image's stamp (episode_sync), and the
  /// decision's goal guide waits for the status too.
  void publishAll(bool republish = false, bool sensors = true) {
    const ros::Time t = stamp();
    publishClock(t);
    publishOdom(t, !republish);  // tf rejects repeated stamps
    episode_pub_.publish(conversions::episodeStatus(*sim_, odom_frame_, t));
    if (sensors) {
      publishDepth(t);
      publishCloud(t);
    }
    last_publish_ = ros::WallTime::now();
    trace::event(getName(), "published");
  }

  void publishClock(const ros::Time& t) {
    rosgraph_msgs::Clock clock;
    clock.clock = t;
    clock_pub_.publish(clock);
  }

  /// The stack's odometry (and tf) is the odometry's, drift included; the truth goes to
  /// ground_truth/odom, beside the obstacles' true states.
  void publishOdom(const ros::Time& t, bool with_tf) {
    const double z = sim_->config().uav.altitude_m;
    const nav_msgs::Odometry odom =
        conversions::odometry(sim_->odometryState(), z, odom_frame_, base_frame_, t);
    if (with_tf) tf_.sendTransform(conversions::odomTransform(odom));
    odom_pub_.publish(odom);
    if (truth_odom_pub_.getNumSubscribers() > 0) {
      truth_odom_pub_.publish(
          conversions::odometry(sim_->uavState(), z, odom_frame_, base_frame_, t));
    }
    if (truth_obstacles_pub_.getNumSubscribers() > 0) {
      truth_obstacles_pub_.publish(conversions::obstacleStates(*sim_, odom_frame_, t));
    }
  }

  void publishCloud(const ros::Time& t) {
    sensor_msgs::PointCloud2Ptr cloud(new sensor_msgs::PointCloud2);
    conversions::toPointCloud2(sim_->lidarPoints(), lidar_frame_, t, cloud.get());
    cloud_pub_.publish(cloud);
  }

  void publishDepth(const ros::Time& t) {
    const DepthCameraConfig& cam = sim_->config().camera;
    sensor_msgs::ImagePtr depth(new sensor_msgs::Image);
    conversions::toDepthImage(sim_->depthImage(), cam.width, cam.height, camera_frame_, t,
                              depth.get());
    depth_pub_.publish(depth);
    info_pub_.publish(conversions::cameraInfo(cam, camera_frame_, t));
  }

  /// Free mode, one instant of the schedule: a physics step with the latest command (zero once
  /// older than cmd_timeout_s), then each sensor due, rendered at the state of the last physics
  /// step; one EpisodeStatus of the instant's stamp with them (episode_sync matches frames to it).
  /// An episode's last state goes out without sensor frames, then the next episode starts.
  void freeTick(const SensorSchedule::Tick& tick) {
    now_s_ = tick.time_s;
    const bool running = sim_->outcome() == Outcome::kRunning;
    if (tick.physics && running) {
      const bool fresh = have_cmd_ && now_s_ - cmd_time_s_ <= params_.cmd_timeout_s;
      if (!fresh && have_cmd_)
        NODELET_WARN_THROTTLE(5.0, "sim: cmd_vel older than %.2f s; hovering",
                              params_.cmd_timeout_s);
      if (sim_->stepPhysics(fresh ? cmd_v_ : 0.0, fresh ? cmd_w_ : 0.0) &&
          sim_->outcome() != Outcome::kRunning) {
        publishAll(false, false);
        finishEpisode();
        return;
      }
    }
    const ros::Time t = stamp();
    publishClock(t);
    if (tick.odom) publishOdom(t, true);
    episode_pub_.publish(conversions::episodeStatus(*sim_, odom_frame_, t));  // as publishAll()
    const bool lidar = running && tick.lidar, camera = running && tick.camera;
    if (lidar) sim_->renderLidar();  // in this order: the two draw from one noise generator
    if (camera) sim_->renderDepth();
    if (camera) publishDepth(t);
    if (lidar) publishCloud(t);
    last_publish_ = ros::WallTime::now();
  }

  // ---- callbacks -----------------------------------------------------------------------------
  void onCmd(const geometry_msgs::TwistConstPtr& msg) { applyCmd(msg->linear.x, msg->angular.z); }

  /// A command that failed validation::checkTwist counts as zero: the UAV stops, and in lockstep
  /// the sim still steps (the stack would otherwise wait for a state that never comes).
  void onBadCmd(const geometry_msgs::TwistConstPtr&) { applyCmd(0.0, 0.0); }

  void applyCmd(double v, double w) {
    std::lock_guard<std::mutex> lock(mu_);
    if (lockstep_) {
      // The stack's response time: our publication of the state to its command arriving.
      if (!last_publish_.isZero())
        response_ms_.push_back(1e3 * (ros::WallTime::now() - last_publish_).toSec());
      stepOnce(v, w);
    } else {
      cmd_v_ = v;
      cmd_w_ = w;
      cmd_time_s_ = now_s_;
      have_cmd_ = true;
    }
  }

  void onTimer(const ros::WallTimerEvent&) {
    std::lock_guard<std::mutex> lock(mu_);
    if (finished_) return;
    if (lockstep_) {
      // Nobody answered yet (e.g. the stack started after us): publish the current state again.
      if ((ros::WallTime::now() - last_publish_).toSec() >= params_.republish_period_s)
        publishAll(true);
      return;
    }
    // Free: run the schedule up to the sim time of the wall clock.
    const ros::WallTime wall = ros::WallTime::now();
    double target = anchor_sim_s_ + (wall - anchor_wall_).toSec() * params_.real_time_factor;
    if (target - schedule_->nextTime() > kMaxLagS) {
      NODELET_WARN_THROTTLE(5.0, "sim: %.2f s of sim time behind real-time factor %g; slipping",
                            target - schedule_->nextTime(), params_.real_time_factor);
      anchor_sim_s_ = target = schedule_->nextTime();
      anchor_wall_ = wall;
    }
    while (!finished_ && schedule_->nextTime() <= target) freeTick(schedule_->pop());
  }

  bool onReset(ResetEpisode::Request& req, ResetEpisode::Response& res) {
    std::lock_guard<std::mutex> lock(mu_);
    try {
      if (!req.scenario.empty()) sim_->setScenario(loadScenario(resolveScenario(req.scenario)));
      seed_ = req.seed;
      index_ = req.episode_index;
      finished_ = false;
      startEpisode();
      res.success = true;
      res.status = conversions::episodeStatus(*sim_, odom_frame_, stamp());
    } catch (const std::exception& e) {
      res.success = false;
      res.message = e.what();
      NODELET_ERROR("sim: reset_episode failed: %s", e.what());
    }
    return true;
  }

  InputGuard guard_;  // before the subscriber, which calls into it
  std::unique_ptr<Simulator> sim_;
  std::mutex mu_;
  bool lockstep_ = true, auto_reset_ = true, finished_ = false, have_cmd_ = false;
  SimNodeParams params_;  // real_time_factor, cmd_timeout_s, republish_period_s, seed, ...
  double cmd_v_ = 0.0, cmd_w_ = 0.0, cmd_time_s_ = 0.0;
  SensorRatesConfig rates_;                   // free mode
  std::unique_ptr<SensorSchedule> schedule_;  // free mode
  double now_s_ = 0.0;                        // free mode: sim time of the last tick (s)
  double anchor_sim_s_ = 0.0;                 // free mode: sim time at anchor_wall_
  ros::WallTime anchor_wall_;
  int episodes_done_ = 0, successes_ = 0;
  uint64_t seed_ = 0, index_ = 0;
  std::string odom_frame_ = "odom", base_frame_ = "base_link", lidar_frame_ = "velodyne",
              camera_frame_ = "camera_depth_optical_frame", episode_log_;
  std::ofstream log_;
  std::vector<double> response_ms_;  // lockstep: wall ms from publishing a state to its command
  std::chrono::steady_clock::time_point wall_start_;
  ros::WallTime last_publish_;
  ros::Publisher cloud_pub_, depth_pub_, info_pub_, odom_pub_, goal_pub_, episode_pub_, clock_pub_,
      truth_odom_pub_, truth_obstacles_pub_;
  ros::Subscriber cmd_sub_;
  ros::ServiceServer reset_srv_;
  ros::WallTimer timer_;
  tf2_ros::TransformBroadcaster tf_;
  tf2_ros::StaticTransformBroadcaster static_tf_;
  std::unique_ptr<Health> health_;  // last: its timer reads the guard and the episode counters
};

}  // namespace uav_fusion_nav

PLUGINLIB_EXPORT_CLASS(uav_fusion_nav::SimNodelet, nodelet::Nodelet)
