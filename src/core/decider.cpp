#include "uav_fusion_nav/core/decider.h"

#include <algorithm>
#include <cstdio>
#include <cstring>
#include <stdexcept>
#include <utility>

namespace uav_fusion_nav {

namespace {
void require(const float* p, const char* what, const std::string& who) {
  if (!p) throw std::invalid_argument(who + ": the observation has no " + what);
}
}  // namespace

PolicyDecider::PolicyDecider(std::shared_ptr<const Policy> policy) : policy_(std::move(policy)) {
  if (!policy_) throw std::invalid_argument("PolicyDecider: no policy");
  const ModelManifest& m = policy_->manifest();
  info_.kind = "policy";
  info_.label = m.algo;
  info_.model_id = m.model_id;
  info_.lidar = m.lidar;
  info_.lidar_frames = m.lidar_frames;
  info_.depth = m.depth;
  info_.state = m.state;
  info_.uses_lidar = m.sensors != "depth";
  info_.uses_depth = m.sensors != "lidar";
  info_.feature_dim = m.feature_dim;
  info_.decision_period_s = m.decision_period_s;
  features_.assign(m.feature_dim, 0.f);
  if (policy_->splitsLidar()) {
    prepared_lidar_.assign(info_.lidarSize(), 0.f);
    lidar_features_.assign(m.feature_dim, 0.f);
  }
}

bool PolicyDecider::prepareLidar(const float* lidar) {
  prepared_ = false;
  if (!policy_->splitsLidar() || !lidar) return false;
  std::copy(lidar, lidar + prepared_lidar_.size(), prepared_lidar_.begin());
  policy_->encodeLidar(prepared_lidar_.data(), lidar_features_.data());
  prepared_ = true;
  return true;
}

VelocityCommand PolicyDecider::decide(const Observation& obs) {
  const std::string who = "policy '" + info_.model_id + "'";
  if (info_.uses_lidar) require(obs.lidar, "LiDAR scans", who);
  require(obs.state, "state", who);
  const float* features = obs.depth_features;
  if (info_.uses_depth && !features) {
    require(obs.depth, "depth features or depth stack", who);
    policy_->encodeDepth(obs.depth, features_.data());
    features = features_.data();
  }
  // the LiDAR branch of prepareLidar() if it was run on this very input
  used_prepared_ = prepared_ && std::memcmp(prepared_lidar_.data(), obs.lidar,
                                            prepared_lidar_.size() * sizeof(float)) == 0;
  prepared_ = false;
  if (used_prepared_)
    return policy_->actOnLidarFeatures(lidar_features_.data(), features, obs.state);
  return policy_->act(obs.lidar, features, obs.state);
}

std::string PolicyDecider::describe() const {
  char buf[256];
  std::snprintf(buf, sizeof(buf),
                "model '%s' (%s, %s, %d LiDAR frame(s)), v_max %.2f m/s, w_max %.2f rad/s",
                info_.model_id.c_str(), info_.label.c_str(), policy_->manifest().sensors.c_str(),
                info_.lidar_frames, info_.state.v_max_mps, info_.state.w_max_radps);
  return buf;
}

PlannerDecider::PlannerDecider(std::unique_ptr<Planner> planner, const SimConfig& sim)
    : planner_(std::move(planner)) {
  if (!planner_) throw std::invalid_argument("PlannerDecider: no planner");
  info_.kind = planner_->name();
  info_.label = info_.kind;
  info_.lidar = sim.lidar_bins;
  info_.lidar_frames = sim.lidar_frames;
  info_.depth = sim.depth;
  info_.state = sim.stateNormalization();
  info_.decision_period_s = sim.uav.decisionPeriod();
  ranges_m_.assign(sim.lidar_bins.num_bins, 0.f);
}

VelocityCommand PlannerDecider::decide(const Observation& obs) {
  require(obs.lidar, "LiDAR scans", info_.kind);
  require(obs.state, "state", info_.kind);
  // The newest scan is the last one (oldest first).
  const float* newest = obs.lidar + (info_.lidar_frames - 1) * info_.lidar.num_bins;
  return planner_->plan(
      plannerInputFromObservation(newest, obs.state, info_.lidar, info_.state, ranges_m_.data()));
}

std::string PlannerDecider::describe() const {
  return info_.kind + " planner on the newest of " + std::to_string(info_.lidar_frames) +
         " scan(s) of " + std::to_string(info_.lidar.num_bins) + " bins";
}

std::unique_ptr<Decider> makeDecider(const DeciderSpec& spec) {
  if (spec.kind == "policy") {
    std::shared_ptr<const Policy> policy = spec.policy;
    if (!policy) {
      policy = std::make_shared<const Policy>(
          ModelManifest::load(spec.model_dir + "/manifest.json"), spec.torch);
    }
    return std::make_unique<PolicyDecider>(std::move(policy));
  }
  if (spec.kind == "apf" || spec.kind == "dwa") {
    spec.sim.validate();
    return std::make_unique<PlannerDecider>(
        makePlanner(spec.kind, spec.params, spec.params_source, spec.sim.uav), spec.sim);
  }
  throw std::invalid_argument("unknown decider '" + spec.kind + "' (known: policy, apf, dwa)");
}

ObservationAssembler::ObservationAssembler(const DeciderInfo& info)
    : downsampler_(info.lidar),
      history_(info.lidar.num_bins, info.lidar_frames),
      state_(info.state),
      guide_(info.state.guide, info.lidar),
      uses_lidar_(info.uses_lidar),
      scan_norm_(info.lidar.num_bins, 1.f),
      lidar_in_(info.lidarSize(), 1.f),
      preview_history_(history_),
      preview_in_(info.lidarSize(), 1.f),
      prepared_bins_m_(info.lidar.num_bins, 0.f) {}

const float* ObservationAssembler::previewLidar(const float* bins_m) {
  if (!uses_lidar_ || !bins_m) return nullptr;
  preview_history_ = history_;  // same sizes: copies, never allocates
  downsampler_.normalize(bins_m, scan_norm_.data());
  preview_history_.push(scan_norm_.data());
  preview_history_.write(preview_in_.data());
  return preview_in_.data();
}

void ObservationAssembler::prepareGuide(const float* bins_m, double goal_x_m, double goal_y_m,
                                        double x_m, double y_m, double yaw_rad) {
  guide_.update(bins_m, x_m, y_m, yaw_rad, goal_x_m, goal_y_m, &prepared_d_m_,
                &prepared_theta_rad_);
  prepared_has_bins_ = bins_m != nullptr;
  if (bins_m) std::copy(bins_m, bins_m + prepared_bins_m_.size(), prepared_bins_m_.begin());
  const double key[5] = {x_m, y_m, yaw_rad, goal_x_m, goal_y_m};
  std::copy(key, key + 5, prepared_pose_goal_);
  guide_prepared_ = true;
}

Observation ObservationAssembler::assemble(const float* bins_m, const float* features,
                                           double goal_x_m, double goal_y_m, double v_mps,
                                           double w_radps, double x_m, double y_m, double yaw_rad) {
  // the guide's plan from prepareGuide() if it was made of these very inputs
  const double key[5] = {x_m, y_m, yaw_rad, goal_x_m, goal_y_m};
  const bool prepared =
      guide_prepared_ && std::equal(key, key + 5, prepared_pose_goal_) &&
      prepared_has_bins_ == (bins_m != nullptr) &&
      (!bins_m || std::equal(prepared_bins_m_.begin(), prepared_bins_m_.end(), bins_m));
  guide_prepared_ = false;
  used_prepared_guide_ = prepared;
  double goal_distance_m = prepared_d_m_, goal_bearing_rad = prepared_theta_rad_;
  if (!prepared) {
    guide_.update(bins_m, x_m, y_m, yaw_rad, goal_x_m, goal_y_m, &goal_distance_m,
                  &goal_bearing_rad);
  }
  if (uses_lidar_ && bins_m) {
    downsampler_.normalize(bins_m, scan_norm_.data());
    history_.push(scan_norm_.data());
    history_.write(lidar_in_.data());
  }
  state_.set(goal_distance_m, goal_bearing_rad, v_mps, w_radps, x_m, y_m, yaw_rad);
  Observation obs;
  obs.lidar = lidar_in_.data();
  obs.state = state_.data();
  obs.depth_features = features;
  return obs;
}

}  // namespace uav_fusion_nav
