// Episode outcomes and the paper's nine-term reward (eqs. 4-12, Table 3 coefficients).
#pragma once

#include <cstdint>
#include <string>

#include "uav_fusion_nav/core/config_fields.h"

namespace uav_fusion_nav {

/// Matches the constants of EpisodeStatus.msg.
enum class Outcome : uint8_t {
  kRunning = 0,
  kSuccess = 1,
  kCollision = 2,
  kOutOfBounds = 3,
  kTimeout = 4
};
const char* outcomeName(Outcome o);

struct EpisodeConfig {
  int max_decisions = 70;      //!< T_max: decisions per episode before a timeout
  double goal_radius_m = 0.5;  //!< metres: success when the body centre is this close to the goal
  double d_coll_m = 1.0;       //!< metres: collision when the clearance drops below this
  double d_pre_m = 1.4;        //!< metres: pre-collision band (d_coll, d_pre) is penalised
  /// What "the clearance" is. kTruth: ODE contact, or the true horizontal distance from the body
  /// centre to the nearest obstacle (static or moving, geometry, not sensors) below d_coll at
  /// any physics step. kLidarMin (the paper's): ODE contact, or the minimum of the noisy LiDAR
  /// bins below d_coll at a decision's end.
  enum class CollisionRule : uint8_t { kTruth, kLidarMin };
  CollisionRule collision_rule = CollisionRule::kTruth;
  void validate() const;
};
/// "truth" / "lidar_min"; parseCollisionRule throws ConfigError naming `field` on anything else.
const char* collisionRuleName(EpisodeConfig::CollisionRule r);
EpisodeConfig::CollisionRule parseCollisionRule(const std::string& field, const std::string& name);
/// The episode's numeric fields, once (episode.KEY in the sim config); d_pre_m lies above d_coll_m.
inline constexpr NumberField<EpisodeConfig, int> kEpisodeIntFields[] = {
    {"max_decisions", &EpisodeConfig::max_decisions, 1, 100000, "1"},
};
inline constexpr NumberField<EpisodeConfig> kEpisodeFields[] = {
    {"goal_radius_m", &EpisodeConfig::goal_radius_m, 0.01, 10.0, "m"},
    {"d_coll_m", &EpisodeConfig::d_coll_m, 0.0, 10.0, "m"},
    {"d_pre_m", &EpisodeConfig::d_pre_m, 0.0, kNoUpperBound, "m", Bound::kAbove,
     &EpisodeConfig::d_coll_m},
};

struct RewardConfig {
  double c_d = 10.0;                  //!< distance progress
  double c_p = 2.0;                   //!< forward motion
  double c_diff = 5.0;                //!< heading alignment
  double c_s = 0.5;                   //!< action smoothness
  double c_m = 1.0;                   //!< task completion
  double c_c = 1.0;                   //!< collision
  double c_o = 1.0;                   //!< out of bounds
  double c_f = 1.0;                   //!< task failure (timeout)
  double c_time = 0.01;               //!< time
  double completion_reward = 200.0;   //!< times c_m, on success
  double collision_penalty = 100.0;   //!< times c_c, on collision
  double pre_collision_scale = 50.0;  //!< times c_c / d_o, inside the pre-collision band
  double out_of_bounds_penalty = 100.0;
  double timeout_penalty = 100.0;
  /// Not in the paper (false there): scale the heading term by max(v, 0) / v_max, so that facing
  /// the goal pays only while flying toward it (hovering in place is otherwise a strong local
  /// optimum: +c_diff per step for 70 steps).
  bool heading_gated_by_speed = false;
  /// Not in the paper (Euclidean there): what the distance and heading terms measure progress
  /// along. kGeodesic: the shortest path to the goal around the true obstacles (a distance field
  /// the simulator builds per episode; privileged, so training-only: the policy's inputs do not
  /// change), so that a detour around a wall is progress rather than a loss.
  enum class Progress : uint8_t { kEuclidean, kGeodesic };
  Progress progress = Progress::kEuclidean;
  /// metres: the geodesic field's free cells keep this far from obstacles; below d_coll, so that
  /// every position short of a collision has a distance.
  double geodesic_clearance_m = 0.8;
  void validate() const;
};
/// The reward's numeric fields, once (reward.KEY in the sim config): its validation and parser
/// iterate this table; heading_gated_by_speed and progress are read by hand beside it.
inline constexpr NumberField<RewardConfig> kRewardFields[] = {
    {"c_d", &RewardConfig::c_d, 0.0, 1e6, "1"},
    {"c_p", &RewardConfig::c_p, 0.0, 1e6, "1"},
    {"c_diff", &RewardConfig::c_diff, 0.0, 1e6, "1"},
    {"c_s", &RewardConfig::c_s, 0.0, 1e6, "1"},
    {"c_m", &RewardConfig::c_m, 0.0, 1e6, "1"},
    {"c_c", &RewardConfig::c_c, 0.0, 1e6, "1"},
    {"c_o", &RewardConfig::c_o, 0.0, 1e6, "1"},
    {"c_f", &RewardConfig::c_f, 0.0, 1e6, "1"},
    {"c_time", &RewardConfig::c_time, 0.0, 1e6, "1"},
    {"completion_reward", &RewardConfig::completion_reward, 0.0, 1e6, "1"},
    {"collision_penalty", &RewardConfig::collision_penalty, 0.0, 1e6, "1"},
    {"pre_collision_scale", &RewardConfig::pre_collision_scale, 0.0, 1e6, "m"},
    {"out_of_bounds_penalty", &RewardConfig::out_of_bounds_penalty, 0.0, 1e6, "1"},
    {"timeout_penalty", &RewardConfig::timeout_penalty, 0.0, 1e6, "1"},
    {"geodesic_clearance_m", &RewardConfig::geodesic_clearance_m, 0.0, 10.0, "m"},
};
/// "euclidean" / "geodesic"; parseProgress throws ConfigError naming `field` on anything else.
const char* progressName(RewardConfig::Progress p);
RewardConfig::Progress parseProgress(const std::string& field, const std::string& name);

/// The nine terms of one step's reward, each with its coefficient applied (sum = step reward).
struct RewardBreakdown {
  static constexpr int kCount = 9;
  double distance = 0, forward = 0, heading = 0, smoothness = 0, completion = 0, collision = 0,
         out_of_bounds = 0, timeout = 0, time = 0;
  double total() const;
  double& operator[](int i);
  double operator[](int i) const { return const_cast<RewardBreakdown&>(*this)[i]; }
  static const char* name(int i);
  RewardBreakdown& operator+=(const RewardBreakdown& o);
};

/// What the reward of one decision step depends on.
struct RewardInput {
  double d_prev_m, d_m;             //!< metres to the goal before and after the step
  double v_mps, w_radps;            //!< this step's action
  double v_prev_mps, w_prev_radps;  //!< the previous step's action (0 at the first step)
  double v_max_mps, w_max_radps;
  double theta_diff_rad;  //!< heading error to the goal after the step
  double d_o_m;           //!< minimum LiDAR range after the step
  int t;                  //!< decision index within the episode, 1-based
  Outcome outcome;        //!< outcome after the step
};

RewardBreakdown computeReward(const RewardConfig& c, const EpisodeConfig& e, const RewardInput& in);

}  // namespace uav_fusion_nav
