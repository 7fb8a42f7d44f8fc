#include "uav_fusion_nav/core/reward.h"

#include <algorithm>
#include <cmath>
#include <string>

#include "uav_fusion_nav/core/config_error.h"

namespace uav_fusion_nav {

const char* outcomeName(Outcome o) {
  switch (o) {
    case Outcome::kRunning:
      return "running";
    case Outcome::kSuccess:
      return "success";
    case Outcome::kCollision:
      return "collision";
    case Outcome::kOutOfBounds:
      return "out_of_bounds";
    case Outcome::kTimeout:
      return "timeout";
  }
  return "unknown";
}

void EpisodeConfig::validate() const {
  validateFields(kEpisodeIntFields, *this, "episode.");
  validateFields(kEpisodeFields, *this, "episode.");
}

void RewardConfig::validate() const { validateFields(kRewardFields, *this, "reward."); }

const char* collisionRuleName(EpisodeConfig::CollisionRule r) {
  return r == EpisodeConfig::CollisionRule::kLidarMin ? "lidar_min" : "truth";
}

EpisodeConfig::CollisionRule parseCollisionRule(const std::string& field, const std::string& name) {
  if (name == "truth") return EpisodeConfig::CollisionRule::kTruth;
  if (name == "lidar_min") return EpisodeConfig::CollisionRule::kLidarMin;
  throw ConfigError(field, "must be \"truth\" or \"lidar_min\", got \"" + name + "\"");
}

const char* progressName(RewardConfig::Progress p) {
  return p == RewardConfig::Progress::kGeodesic ? "geodesic" : "euclidean";
}

RewardConfig::Progress parseProgress(const std::string& field, const std::string& name) {
  if (name == "euclidean") return RewardConfig::Progress::kEuclidean;
  if (name == "geodesic") return RewardConfig::Progress::kGeodesic;
  throw ConfigError(field, "must be \"euclidean\" or \"geodesic\", got \"" + name + "\"");
}

double RewardBreakdown::total() const {
  double s = 0;
  for (int i = 0; i < kCount; ++i) s += (*this)[i];
  return s;
}

double& RewardBreakdown::operator[](int i) {
  double* fields[kCount] = {&distance,  &forward,       &heading, &smoothness, &completion,
                            &collision, &out_of_bounds, &timeout, &time};
  return *fields[i];
}

const char* RewardBreakdown::name(int i) {
  static const char* names[kCount] = {"distance",      "forward",    "heading",
                                      "smoothness",    "completion", "collision",
                                      "out_of_bounds", "timeout",    "time"};
  return names[i];
}

RewardBreakdown& RewardBreakdown::operator+=(const RewardBreakdown& o) {
  for (int i = 0; i < kCount; ++i) (*this)[i] += o[i];
  return *this;
}

RewardBreakdown computeReward(const RewardConfig& c, const EpisodeConfig& e,
                              const RewardInput& in) {
  RewardBreakdown r;
  r.distance = c.c_d * (in.d_prev_m - in.d_m);
  const double vn = in.v_mps / in.v_max_mps;
  r.forward = vn >= 0.0 ? c.c_p * vn : -c.c_p * std::abs(vn);
  r.heading = c.c_diff * std::cos(in.theta_diff_rad);
  if (c.heading_gated_by_speed) r.heading *= std::max(vn, 0.0);
  const double dv = (in.v_mps - in.v_prev_mps) / in.v_max_mps;
  const double dw = (in.w_radps - in.w_prev_radps) / in.w_max_radps;
  r.smoothness = -c.c_s * (dv * dv + dw * dw);
  if (in.outcome == Outcome::kSuccess) r.completion = c.completion_reward * c.c_m;
  if (in.outcome == Outcome::kCollision) {
    r.collision = -c.collision_penalty * c.c_c;
  } else if (in.d_o_m > e.d_coll_m && in.d_o_m < e.d_pre_m) {
    r.collision = -c.c_c * c.pre_collision_scale / in.d_o_m;
  }
  if (in.outcome == Outcome::kOutOfBounds) r.out_of_bounds = -c.out_of_bounds_penalty * c.c_o;
  if (in.outcome == Outcome::kTimeout) r.timeout = -c.timeout_penalty * c.c_f;
  r.time = -c.c_time * in.t;
  return r;
}

}  // namespace uav_fusion_nav
