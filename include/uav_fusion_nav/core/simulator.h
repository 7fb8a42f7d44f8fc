// The headless simulator: one episode of one UAV in an ODE world with ray-cast sensors, the
// episode logic and reward, and the observation builder. The ROS sim nodelet and the Python
// bindings (and through them the trainer) both drive this class.
#pragma once

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cstdint>
#include <deque>
#include <memory>
#include <string>
#include <vector>

#include "uav_fusion_nav/core/disturbances.h"
#include "uav_fusion_nav/core/goal_guide.h"
#include "uav_fusion_nav/core/grid_path.h"
#include "uav_fusion_nav/core/observation.h"
#include "uav_fusion_nav/core/reward.h"
#include "uav_fusion_nav/core/scenario.h"
#include "uav_fusion_nav/core/sensors.h"
#include "uav_fusion_nav/core/uav_world.h"

namespace uav_fusion_nav {

/// Everything but the scenario. Defaults are the paper's (see docs/simulator.md); config/sim.yaml
/// holds the same values for the ROS node and the trainer.
struct SimConfig {
  UavConfig uav;
  LidarConfig lidar;
  DepthCameraConfig camera;
  LidarDownsamplerConfig lidar_bins;  //!< scan_128: height band around the flight altitude
  DepthPreprocessorConfig depth;
  EpisodeConfig episode;
  RewardConfig reward;
  double distance_max_m = 30.0;  //!< metres, normalisation of d in the state vector
  /// scans in the observation's LiDAR part, oldest first (observation.lidar_frames; 1 = the
  /// latest only, the paper's), one per decision
  int lidar_frames = 1;
  /// decisions: the state's track memory, where the UAV was that many decisions ago for each
  /// (observation.track_lags; empty = the paper's 5-vector)
  std::vector<int> track_lags;
  /// The state's goal part along a path planned on the returns seen (observation.guide; disabled:
  /// the straight line, the paper's)
  GoalGuideConfig guide;
  WindConfig wind;               //!< wind (default off)
  OdometryDriftConfig odometry;  //!< the stack's odometry drifting from the truth (default off)
  void validate() const;
  /// Floats of the observation's LiDAR part: lidar_frames x lidar_bins.num_bins.
  int lidarSize() const { return lidar_frames * lidar_bins.num_bins; }
  /// Floats of the state: 5 + 2 per track lag.
  int stateSize() const { return stateNormalization().size(); }
  StateNormalization stateNormalization() const {
    return {distance_max_m,
            uav.v_max_mps,
            uav.w_max_radps,
            track_lags,
            uav.v_max_mps * uav.decisionPeriod(),
            guide};
  }
  /// metres: obstacles lower than this are flown over (below the LiDAR band's floor and the
  /// UAV's underside), for the planners that see the true layout.
  double flownOverBelowM() const {
    return std::max(0.0,
                    std::min(uav.altitude_m + lidar_bins.z_min_m, uav.altitude_m - uav.radius_m));
  }
};

/// Reads a SimConfig from YAML (unknown keys are errors; missing keys keep defaults) and validates
/// it. `source` names the origin in error messages.
SimConfig parseSimConfig(const YAML::Node& root, const std::string& source);
SimConfig loadSimConfig(const std::string& path);

/// Wall time spent per stage since construction (or the last clearStageTimes()), in seconds.
struct StageTimes {
  double physics_s = 0, lidar_render_s = 0, lidar_bins_s = 0, depth_render_s = 0,
         depth_preprocess_s = 0, episode_s = 0;
  long decisions = 0;
};

/// Result of one decision step.
struct StepResult {
  Outcome outcome = Outcome::kRunning;
  double reward = 0.0;
  RewardBreakdown terms;
  bool terminated = false;  //!< success, collision or out of bounds
  bool truncated = false;   //!< timeout
};

class Simulator {
 public:
  Simulator(const SimConfig& config, const Scenario& scenario);

  /// Starts episode `index` of `seed`: builds the world, renders the sensors, builds the first
  /// observation.
  void reset(uint64_t seed, uint64_t index);
  /// Holds (v, w) for uav.steps_per_decision physics steps, then renders the sensors, updates the
  /// observation and scores the step. Commands are clamped to the limits; a NaN/Inf command throws
  /// std::invalid_argument; stepping a finished episode throws std::logic_error.
  StepResult step(double v_mps, double w_radps);
  /// One physics step of (v, w) (clamped; NaN/Inf throws std::invalid_argument), for a simulator
  /// whose command may change between physics steps (the ROS sim's free mode). A decision is
  /// uav.steps_per_decision of them, or fewer where one ends the episode's flight (contact, out of
  /// bounds, goal reached), exactly as in step(); the call that completes it renders the sensors,
  /// updates the observation, scores it with this call's command and returns true (the result:
  /// lastResult()). step() while a decision is part-way through throws std::logic_error.
  bool stepPhysics(double v_mps, double w_radps);
  const StepResult& lastResult() const { return last_result_; }
  /// Renders the LiDAR (lidarPoints()) or the depth camera (depthImage()) at the current state,
  /// with fresh noise, between decisions; the observation is left as the last decision made it.
  void renderLidar();
  void renderDepth();
  void setScenario(const Scenario& scenario) { scenario_ = scenario; }

  /// Copies the current observation into caller-owned arrays (null pointers are skipped).
  void observation(float* depth, float* lidar, float* state) const {
    obs_.write(depth, lidar, state);
  }
  const ObservationBuilder& observationBuilder() const { return obs_; }

  /// Last rendered sensor data: LiDAR points in the LiDAR frame; depth image (camera.width x
  /// camera.height floats, metres, 0 = invalid), row-major.
  const std::vector<LidarPoint>& lidarPoints() const { return lidar_points_; }
  const std::vector<float>& depthImage() const { return depth_image_; }

  /// The true state (physics, sensors, collisions and outcomes use it).
  UavState uavState() const { return world_.state(); }
  /// The state as the stack's odometry reports it: the truth plus the drift (odometry.*); the
  /// observation's state and the goal guide read it. The truth when drift is off.
  UavState odometryState() const;
  /// Seconds since the episode's start (moving obstacles' clock).
  double episodeTime() const { return episode_time_s_; }
  /// The world as it stands now: static obstacles, then the moving ones where they are.
  const std::vector<Obstacle>& worldObstacles() const { return world_obstacles_; }
  /// Metres from the body centre to the nearest obstacle that is not flown over (true geometry),
  /// now, and the least over the episode so far (+inf with no obstacle).
  double clearance() const { return clearance_m_; }
  double minClearance() const { return min_clearance_m_; }
  /// m/s, world frame: the wind now, and the velocity its push has added to the body.
  const WindProcess& wind() const { return wind_; }
  const Episode& episode() const { return episode_; }
  const Scenario& scenario() const { return scenario_; }
  const SimConfig& config() const { return config_; }
  Outcome outcome() const { return outcome_; }
  int stepCount() const { return step_; }
  /// Seconds since construction (monotonic; each reset adds one decision period).
  double simTime() const { return sim_time_s_; }
  double episodeReturn() const { return return_; }
  const RewardBreakdown& lastTerms() const { return last_terms_; }
  const RewardBreakdown& termsSum() const { return terms_sum_; }
  double lastReward() const { return last_reward_; }
  double pathLength() const { return path_length_m_; }
  double distanceToGoal() const { return d_m_; }
  /// Metres to the goal as the reward's progress terms measure it (reward.progress): the
  /// straight line, or the shortest free path around the true obstacles.
  double progressDistance() const { return progress_d_m_; }
  double minObstacleRange() const { return obs_.minRange(); }
  const StageTimes& stageTimes() const { return times_; }
  void clearStageTimes() { times_ = StageTimes{}; }

 private:
  void renderAndObserve();
  /// Renders the LiDAR and the depth camera as each saw the world its latency ago.
  void renderLidarAt(double latency_s);
  void renderDepthAt(double latency_s);
  /// The true pose `ago_s` seconds back (interpolated between physics steps, held at the episode's
  /// start) and the world obstacles then (world_obstacles_ itself when nothing moves or ago is 0).
  UavState stateAgo(double ago_s) const;
  const std::vector<Obstacle>& obstaclesAgo(double ago_s);
  /// Moving obstacles to their place at `t_s` (world_obstacles_ and the ODE bodies).
  void placeMoving(double t_s);
  double trueClearance(double x_m, double y_m) const;
  void requireRunning(const char* who) const;
  void physicsStep(double v_mps, double w_radps);  // clamped command; sets contact_/out_/reached_
  StepResult finishDecision(double v_mps, double w_radps);
  /// The decision under way ends here: contact, out of bounds, goal reached, or (collision_rule
  /// truth) closer than d_coll.
  bool flightEnded() const;
  void updateProgressGeometry(const UavState& s);

  SimConfig config_;
  Scenario scenario_;
  UavWorld world_;
  Lidar lidar_;
  DepthCamera camera_;
  ObservationBuilder obs_;
  GoalGuide guide_;  // the state's goal part (observation.guide; disabled: the straight line)
  Episode episode_;
  Rng noise_rng_;
  Rng disturbance_rng_;  // wind and drift: a stream of their own, drawn only when they are on
  WindProcess wind_;
  OdometryDrift drift_;
  std::deque<VelocityCommand> command_queue_;  // uav.command_delay_s: commands not applied yet
  struct Stamped {
    double t_s;
    UavState s;
  };
  std::deque<Stamped> history_;  // sensor latency: true states of the last physics steps
  double max_latency_s_ = 0.0;
  double episode_time_s_ = 0.0;
  std::vector<Obstacle> world_obstacles_, past_obstacles_;
  double clearance_m_ = 0.0, min_clearance_m_ = 0.0, flown_over_below_m_ = 0.0;
  bool too_close_ = false;  // the decision under way came within d_coll (collision_rule truth)
  std::vector<LidarPoint> lidar_points_;
  std::vector<float> lidar_xyz_base_;  // points in base_link for the bins
  std::vector<float> depth_image_;
  Outcome outcome_ = Outcome::kRunning;
  int step_ = 0;
  int sub_step_ = 0;                                      // physics steps of the decision under way
  bool contact_ = false, out_ = false, reached_ = false;  // during the decision under way
  double d_prev_m_ = 0.0;  // progress distance at the decision's start
  StepResult last_result_;
  double sim_time_s_ = 0.0;
  double return_ = 0.0, last_reward_ = 0.0, path_length_m_ = 0.0, d_m_ = 0.0, theta_diff_ = 0.0;
  double v_prev_ = 0.0, w_prev_ = 0.0;
  GridPathPlanner goal_field_;  // reward.progress geodesic: distances to this episode's goal
  bool geodesic_ = false;       // this episode's progress is geodesic (its field was built)
  double progress_d_m_ = 0.0, progress_theta_ = 0.0;  // what the reward's progress terms see
  RewardBreakdown last_terms_, terms_sum_;
  StageTimes times_;
};

}  // namespace uav_fusion_nav
