#include "uav_fusion_nav/core/simulator.h"

#include <chrono>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

#include "uav_fusion_nav/core/config_error.h"
#include "uav_fusion_nav/core/geometry.h"
#include "uav_fusion_nav/core/yaml_reader.h"

namespace uav_fusion_nav {

namespace {

/// The geodesic progress field's grid: 0.1 m cells, free cells reward.geodesic_clearance_m from
/// obstacles, the whole arena (no boundary margin: leaving it ends the episode anyway).
GridPathConfig goalFieldGrid(const SimConfig& c) {
  GridPathConfig g;
  g.resolution_m = 0.1;
  g.clearance_m = c.reward.geodesic_clearance_m;
  g.boundary_margin_m = 0.0;
  g.min_height_m = c.flownOverBelowM();
  return g;
}

using Clock = std::chrono::steady_clock;
double seconds(Clock::time_point a, Clock::time_point b) {
  return std::chrono::duration<double>(b - a).count();
}

void readMount(YamlReader r, SensorMount& m) {
  readFields(kSensorMountFields, r, m);
  r.finish();
}

}  // namespace

void SimConfig::validate() const {
  uav.validate();
  lidar.validate();
  camera.validate();
  lidar_bins.validate("lidar_bins.");
  depth.validate();
  episode.validate();
  reward.validate();
  wind.validate();
  odometry.validate();
  if (reward.progress == RewardConfig::Progress::kGeodesic &&
      reward.geodesic_clearance_m >= episode.d_coll_m) {
    throw ConfigError("reward.geodesic_clearance_m",
                      "must be below episode.d_coll_m (" + std::to_string(episode.d_coll_m) +
                          " m), or positions short of a collision have no distance");
  }
  stateNormalization().validate();
  validateLidarFrames("observation.lidar_frames", lidar_frames);
}

SimConfig parseSimConfig(const YAML::Node& root, const std::string& source) {
  SimConfig c;
  YamlReader r(root, source);
  {
    YamlReader u = r.child("uav");
    readFields(kUavFields, u, c.uav);
    readFields(kUavIntFields, u, c.uav);
    u.finish();
  }
  {
    YamlReader l = r.child("lidar");
    readFields(kLidarIntFields, l, c.lidar);
    readFields(kLidarFields, l, c.lidar);
    readMount(l.child("mount"), c.lidar.mount);
    l.finish();
  }
  {
    YamlReader k = r.child("camera");
    readFields(kDepthCameraIntFields, k, c.camera);
    readFields(kDepthCameraFields, k, c.camera);
    readMount(k.child("mount"), c.camera.mount);
    k.finish();
  }
  {
    YamlReader b = r.child("lidar_bins");
    readFields(kLidarBinsIntFields, b, c.lidar_bins);
    readFields(kLidarBinsFields, b, c.lidar_bins);
    b.finish();
  }
  {
    YamlReader d = r.child("depth");
    readFields(kDepthIntFields, d, c.depth);
    readFields(kDepthFields, d, c.depth);
    d.finish();
  }
  {
    YamlReader e = r.child("episode");
    readFields(kEpisodeIntFields, e, c.episode);
    readFields(kEpisodeFields, e, c.episode);
    std::string rule = collisionRuleName(c.episode.collision_rule);
    e.get("collision_rule", rule);
    c.episode.collision_rule = parseCollisionRule(e.fieldPath("collision_rule"), rule);
    e.finish();
  }
  {
    YamlReader w = r.child("reward");
    readFields(kRewardFields, w, c.reward);
    w.get("heading_gated_by_speed", c.reward.heading_gated_by_speed);
    std::string progress = progressName(c.reward.progress);
    w.get("progress", progress);
    c.reward.progress = parseProgress(w.fieldPath("progress"), progress);
    w.finish();
  }
  {
    YamlReader o = r.child("observation");
    o.get("distance_max_m", c.distance_max_m);
    o.get("lidar_frames", c.lidar_frames);
    o.get("track_lags", c.track_lags);
    {
      YamlReader g = o.child("guide");
      g.get("enabled", c.guide.enabled);
      readFields(kGoalGuideFields, g, c.guide);
      g.finish();
    }
    o.finish();
  }
  {
    YamlReader w = r.child("wind");
    readFields(kWindFields, w, c.wind);
    w.finish();
  }
  {
    YamlReader d = r.child("odometry");
    readFields(kOdometryDriftFields, d, c.odometry);
    d.finish();
  }
  r.finish();
  validateFrom(c, source);
  return c;
}

SimConfig loadSimConfig(const std::string& path) {
  return parseSimConfig(loadYamlFile(path), path);
}

Simulator::Simulator(const SimConfig& config, const Scenario& scenario)
    : config_((config.validate(), config)),
      scenario_(scenario),
      world_(config_.uav),
      lidar_(config_.lidar),
      camera_(config_.camera),
      obs_(config_.lidar_bins, config_.depth, config_.stateNormalization(), config_.lidar_frames),
      guide_(config_.guide, config_.lidar_bins),
      wind_(config_.wind, config_.uav.mass_kg, config_.uav.dt_s),
      drift_(config_.odometry, config_.uav.dt_s),
      max_latency_s_(std::max(config_.lidar.latency_s, config_.camera.latency_s)),
      flown_over_below_m_(config_.flownOverBelowM()),
      goal_field_(goalFieldGrid(config_)) {
  depth_image_.resize(static_cast<size_t>(config_.camera.width) * config_.camera.height);
  lidar_xyz_base_.reserve(3 * static_cast<size_t>(config_.lidar.columns()) * config_.lidar.rings);
  reset(0, 0);
}

void Simulator::reset(uint64_t seed, uint64_t index) {
  episode_ = generateEpisode(scenario_, seed, index);
  // Each episode starts one decision period after the last state: stamps never repeat, and
  // consumers (tf, the policy's input sync) see a new state.
  sim_time_s_ += config_.uav.decisionPeriod();
  noise_rng_ = Rng(splitmix64(seed) + 0x5EED, index);
  disturbance_rng_ = Rng(splitmix64(seed) + 0xD157B, index);
  if (config_.wind.enabled()) wind_.reset(disturbance_rng_);
  drift_.reset();
  command_queue_.assign(static_cast<size_t>(config_.uav.commandDelaySteps()), VelocityCommand{});
  episode_time_s_ = 0.0;
  world_.setObstacles(episode_.obstacles, episode_.moving_obstacles);
  world_obstacles_ = episode_.obstacles;
  world_obstacles_.insert(world_obstacles_.end(), episode_.moving_obstacles.begin(),
                          episode_.moving_obstacles.end());
  // Where the goal has no free cell (closer to an obstacle than the field's clearance) the
  // episode falls back to Euclidean progress.
  geodesic_ = config_.reward.progress == RewardConfig::Progress::kGeodesic &&
              goal_field_.buildGoalField(episode_.obstacles, episode_.arena, episode_.goal_x_m,
                                         episode_.goal_y_m);
  progress_d_m_ = std::numeric_limits<double>::quiet_NaN();  // no earlier value to hold
  world_.resetUav(episode_.start_x_m, episode_.start_y_m, episode_.start_yaw_rad);
  history_.assign(1, Stamped{0.0, world_.state()});
  clearance_m_ = min_clearance_m_ = trueClearance(episode_.start_x_m, episode_.start_y_m);
  too_close_ = false;
  obs_.reset();
  guide_.reset(episode_.arena);
  outcome_ = Outcome::kRunning;
  step_ = 0;
  sub_step_ = 0;
  return_ = last_reward_ = path_length_m_ = 0.0;
  v_prev_ = w_prev_ = 0.0;
  last_terms_ = terms_sum_ = RewardBreakdown{};
  renderAndObserve();
}

void Simulator::renderAndObserve() {
  const UavState s = world_.state();
  // LiDAR: render in its frame, then move the points to base_link (level) for the bins.
  const auto t0 = Clock::now();
  renderLidarAt(config_.lidar.latency_s);
  const auto t1 = Clock::now();
  // the lidar_downsample nodelet's arithmetic on the cloud the sim node publishes
  lidarXyz(lidar_points_, PointTransform::fromMount(config_.lidar.mount), &lidar_xyz_base_);
  obs_.setLidarXyz(lidar_xyz_base_.data(), lidar_points_.size());
  const auto t2 = Clock::now();
  renderDepthAt(config_.camera.latency_s);
  const auto t3 = Clock::now();
  obs_.pushDepth(
      cv::Mat(config_.camera.height, config_.camera.width, CV_32FC1, depth_image_.data()));
  const auto t4 = Clock::now();
  // The reward and the outcome measure the truth; the observation is the odometry's.
  goalGeometry(s.x_m, s.y_m, s.yaw_rad, episode_.goal_x_m, episode_.goal_y_m, &d_m_, &theta_diff_);
  const UavState o = odometryState();
  double state_d_m = d_m_, state_theta = theta_diff_;
  if (config_.odometry.enabled()) {
    goalGeometry(o.x_m, o.y_m, o.yaw_rad, episode_.goal_x_m, episode_.goal_y_m, &state_d_m,
                 &state_theta);
  }
  if (config_.guide.enabled) {
    guide_.update(obs_.binsM().data(), o.x_m, o.y_m, o.yaw_rad, episode_.goal_x_m,
                  episode_.goal_y_m, &state_d_m, &state_theta);
  }
  obs_.setState(state_d_m, state_theta, o.v_mps, o.w_radps, o.x_m, o.y_m, o.yaw_rad);
  updateProgressGeometry(s);
  times_.lidar_render_s += seconds(t0, t1);
  times_.lidar_bins_s += seconds(t1, t2);
  times_.depth_render_s += seconds(t2, t3);
  times_.depth_preprocess_s += seconds(t3, t4);
}

void Simulator::updateProgressGeometry(const UavState& s) {
  if (!geodesic_) {
    progress_d_m_ = d_m_;
    progress_theta_ = theta_diff_;
    return;
  }
  // Where no cell around the UAV is reached (only ever inside the clearance, after a collision),
  // the distance holds its last value: no progress, never a jump between the two metrics.
  const double d = goal_field_.goalDistance(s.x_m, s.y_m);
  if (std::isfinite(d)) {
    progress_d_m_ = d;
  } else if (!std::isfinite(progress_d_m_)) {
    progress_d_m_ = d_m_;
  }
  // Heading: against the direction of steepest descent (central differences one cell apart);
  // the goal's own direction within two cells of it or where a neighbour is unreached.
  progress_theta_ = theta_diff_;
  const double h = goal_field_.config().resolution_m;
  if (d_m_ < 2.0 * h) return;
  auto field = [&](double dx, double dy) {
    return goal_field_.goalDistance(s.x_m + dx, s.y_m + dy);
  };
  const double gx = field(h, 0.0) - field(-h, 0.0), gy = field(0.0, h) - field(0.0, -h);
  if (!std::isfinite(gx) || !std::isfinite(gy) || std::hypot(gx, gy) < 1e-6) return;
  progress_theta_ = wrapAngle(std::atan2(-gy, -gx) - s.yaw_rad);
}

namespace {
void requireFinite(const char* who, double v_mps, double w_radps) {
  if (!std::isfinite(v_mps) || !std::isfinite(w_radps)) {
    throw std::invalid_argument(std::string(who) + ": command must be finite, got v=" +
                                std::to_string(v_mps) + " w=" + std::to_string(w_radps));
  }
}
}  // namespace

void Simulator::requireRunning(const char* who) const {
  if (outcome_ != Outcome::kRunning) {
    throw std::logic_error(std::string(who) + ": the episode is over (" + outcomeName(outcome_) +
                           "); call reset()");
  }
}

void Simulator::physicsStep(double v_mps, double w_radps) {
  if (sub_step_ == 0) {  // a decision starts: what its reward compares against
    d_prev_m_ = progress_d_m_;
    contact_ = out_ = reached_ = too_close_ = false;
  }
  VelocityCommand applied{v_mps, w_radps};
  if (!command_queue_.empty()) {  // uav.command_delay_s: the command given that long ago
    command_queue_.push_back(applied);
    applied = command_queue_.front();
    command_queue_.pop_front();
  }
  double push_x = 0.0, push_y = 0.0;
  if (config_.wind.enabled()) {
    wind_.step(disturbance_rng_);
    push_x = wind_.driftX();
    push_y = wind_.driftY();
  }
  const UavState before = world_.state();
  world_.advance(applied.v_mps, applied.w_radps, push_x, push_y);
  sim_time_s_ += config_.uav.dt_s;
  episode_time_s_ += config_.uav.dt_s;
  if (!episode_.motions.empty()) placeMoving(episode_time_s_);
  contact_ = world_.contact() || contact_;
  const UavState after = world_.state();
  clearance_m_ = trueClearance(after.x_m, after.y_m);
  min_clearance_m_ = std::min(min_clearance_m_, clearance_m_);
  too_close_ = too_close_ || clearance_m_ < config_.episode.d_coll_m;
  if (config_.odometry.enabled()) drift_.step(disturbance_rng_);
  if (max_latency_s_ > 0.0) {
    history_.push_back({episode_time_s_, after});
    // keep the newest state at or before now - max latency, and everything after it
    while (history_.size() > 2 && history_[1].t_s <= episode_time_s_ - max_latency_s_) {
      history_.pop_front();
    }
  }
  path_length_m_ += std::hypot(after.x_m - before.x_m, after.y_m - before.y_m);
  out_ = out_ || !episode_.arena.contains(after.x_m, after.y_m);
  reached_ = reached_ || std::hypot(episode_.goal_x_m - after.x_m, episode_.goal_y_m - after.y_m) <=
                             config_.episode.goal_radius_m;
  ++sub_step_;
}

StepResult Simulator::step(double v_mps, double w_radps) {
  requireFinite("Simulator::step", v_mps, w_radps);
  requireRunning("Simulator::step");
  if (sub_step_ != 0) {
    throw std::logic_error("Simulator::step: a decision is part-way through stepPhysics()");
  }
  const UavConfig& u = config_.uav;
  v_mps = std::clamp(v_mps, -u.v_max_mps, u.v_max_mps);
  w_radps = std::clamp(w_radps, -u.w_max_radps, u.w_max_radps);
  const auto t0 = Clock::now();
  do {
    physicsStep(v_mps, w_radps);
  } while (sub_step_ < u.steps_per_decision && !flightEnded());
  times_.physics_s += seconds(t0, Clock::now());
  return finishDecision(v_mps, w_radps);
}

bool Simulator::stepPhysics(double v_mps, double w_radps) {
  requireFinite("Simulator::stepPhysics", v_mps, w_radps);
  requireRunning("Simulator::stepPhysics");
  const UavConfig& u = config_.uav;
  v_mps = std::clamp(v_mps, -u.v_max_mps, u.v_max_mps);
  w_radps = std::clamp(w_radps, -u.w_max_radps, u.w_max_radps);
  const auto t0 = Clock::now();
  physicsStep(v_mps, w_radps);
  times_.physics_s += seconds(t0, Clock::now());
  if (sub_step_ < u.steps_per_decision && !flightEnded()) return false;
  last_result_ = finishDecision(v_mps, w_radps);
  return true;
}

void Simulator::renderLidar() { renderLidarAt(config_.lidar.latency_s); }

void Simulator::renderDepth() { renderDepthAt(config_.camera.latency_s); }

void Simulator::renderLidarAt(double latency_s) {
  const UavState s = latency_s > 0.0 ? stateAgo(latency_s) : world_.state();
  lidar_.render(obstaclesAgo(latency_s),
                sensorPose(config_.lidar.mount, s.x_m, s.y_m, config_.uav.altitude_m, s.yaw_rad),
                noise_rng_, &lidar_points_);
}

void Simulator::renderDepthAt(double latency_s) {
  const UavState s = latency_s > 0.0 ? stateAgo(latency_s) : world_.state();
  camera_.render(obstaclesAgo(latency_s),
                 sensorPose(config_.camera.mount, s.x_m, s.y_m, config_.uav.altitude_m, s.yaw_rad),
                 noise_rng_, depth_image_.data());
}

UavState Simulator::odometryState() const {
  UavState s = world_.state();
  if (!config_.odometry.enabled()) return s;
  s.x_m += drift_.dx();
  s.y_m += drift_.dy();
  s.yaw_rad = wrapAngle(s.yaw_rad + drift_.dyaw());
  return s;
}

UavState Simulator::stateAgo(double ago_s) const {
  const double t = episode_time_s_ - ago_s;
  if (t <= history_.front().t_s) return history_.front().s;
  size_t k = 1;
  while (k + 1 < history_.size() && history_[k].t_s < t) ++k;
  const Stamped &a = history_[k - 1], &b = history_[k];
  const double f = std::clamp((t - a.t_s) / (b.t_s - a.t_s), 0.0, 1.0);
  UavState s = b.s;
  s.x_m = a.s.x_m + f * (b.s.x_m - a.s.x_m);
  s.y_m = a.s.y_m + f * (b.s.y_m - a.s.y_m);
  s.yaw_rad = wrapAngle(a.s.yaw_rad + f * wrapAngle(b.s.yaw_rad - a.s.yaw_rad));
  return s;
}

const std::vector<Obstacle>& Simulator::obstaclesAgo(double ago_s) {
  if (ago_s <= 0.0 || episode_.motions.empty()) return world_obstacles_;
  past_obstacles_ = world_obstacles_;
  const size_t first = episode_.obstacles.size();
  for (const ObstacleMotion& m : episode_.motions) {
    const MotionState st = m.at(episode_time_s_ - ago_s);
    past_obstacles_[first + m.obstacle()].x_m = st.x_m;
    past_obstacles_[first + m.obstacle()].y_m = st.y_m;
  }
  return past_obstacles_;
}

void Simulator::placeMoving(double t_s) {
  const size_t first = episode_.obstacles.size();
  for (const ObstacleMotion& m : episode_.motions) {
    const MotionState st = m.at(t_s);
    world_obstacles_[first + m.obstacle()].x_m = st.x_m;
    world_obstacles_[first + m.obstacle()].y_m = st.y_m;
    world_.moveObstacle(m.obstacle(), st.x_m, st.y_m, st.vx_mps, st.vy_mps);
  }
}

double Simulator::trueClearance(double x_m, double y_m) const {
  double c = std::numeric_limits<double>::infinity();
  for (const Obstacle& o : world_obstacles_) {
    if (o.height_m > flown_over_below_m_) c = std::min(c, o.signedDistance(x_m, y_m));
  }
  return c;
}

bool Simulator::flightEnded() const {
  return contact_ || out_ || reached_ ||
         (too_close_ && config_.episode.collision_rule == EpisodeConfig::CollisionRule::kTruth);
}

StepResult Simulator::finishDecision(double v_mps, double w_radps) {
  const UavConfig& u = config_.uav;
  sub_step_ = 0;
  ++step_;
  renderAndObserve();
  const auto t1 = Clock::now();

  const EpisodeConfig& e = config_.episode;
  const bool too_close = e.collision_rule == EpisodeConfig::CollisionRule::kTruth
                             ? too_close_
                             : obs_.minRange() < e.d_coll_m;
  if (contact_ || too_close) {
    outcome_ = Outcome::kCollision;
  } else if (out_) {
    outcome_ = Outcome::kOutOfBounds;
  } else if (reached_) {
    outcome_ = Outcome::kSuccess;
  } else if (step_ >= e.max_decisions) {
    outcome_ = Outcome::kTimeout;
  }
  RewardInput in{d_prev_m_,   progress_d_m_, v_mps,           w_radps,         v_prev_, w_prev_,
                 u.v_max_mps, u.w_max_radps, progress_theta_, obs_.minRange(), step_,   outcome_};
  StepResult r;
  r.terms = computeReward(config_.reward, e, in);
  r.reward = r.terms.total();
  r.outcome = outcome_;
  r.terminated = outcome_ == Outcome::kSuccess || outcome_ == Outcome::kCollision ||
                 outcome_ == Outcome::kOutOfBounds;
  r.truncated = outcome_ == Outcome::kTimeout;
  v_prev_ = v_mps;
  w_prev_ = w_radps;
  last_terms_ = r.terms;
  terms_sum_ += r.terms;
  last_reward_ = r.reward;
  return_ += r.reward;
  times_.episode_s += seconds(t1, Clock::now());
  ++times_.decisions;
  return r;
}

}  // namespace uav_fusion_nav
