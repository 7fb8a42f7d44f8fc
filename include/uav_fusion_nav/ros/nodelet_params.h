// The nodelets' own scalar private parameters (those of no core Config), each as a struct with a
// field table (config_fields.h): the nodelet reads them through ros_params::getFields and checks
// them through ros_params::validate, so a refusal names the parameter ("invalid parameter
// '/node/KEY': ..."). Strings, enums and vectors (frames, decision_mode, mode, geofence) stay
// written out in the nodelet. Header-only and free of ROS headers, for the gtests.
#pragma once

#include "uav_fusion_nav/core/config_fields.h"

namespace uav_fusion_nav {

/// The decision nodelets' (policy, apf_planner, dwa_planner) timing parameters.
struct DecisionNodeParams {
  double stale_timeout_s = 1.0;    //!< seconds: inputs older than this are stale
  double sync_tolerance_s = 0.05;  //!< seconds: stamps of one synchronised set agree within this
  void validate() const;           //!< throws ConfigError naming the field (unprefixed)
};
inline constexpr NumberField<DecisionNodeParams> kDecisionNodeFields[] = {
    {"stale_timeout_s", &DecisionNodeParams::stale_timeout_s, 0.0, kNoUpperBound, "s",
     Bound::kAbove},
    {"sync_tolerance_s", &DecisionNodeParams::sync_tolerance_s, 0.0, kNoUpperBound, "s"},
};
inline void DecisionNodeParams::validate() const { validateFields(kDecisionNodeFields, *this, ""); }

/// The safety filter's own parameters (its SafetyConfig is kSafetyFields).
struct SafetyFilterNodeParams {
  double stale_timeout_s = 1.0;  //!< seconds: odometry or a cloud older than this stops the UAV
  void validate() const;         //!< throws ConfigError naming the field (unprefixed)
};
inline constexpr NumberField<SafetyFilterNodeParams> kSafetyFilterNodeFields[] = {
    {"stale_timeout_s", &SafetyFilterNodeParams::stale_timeout_s, 0.0, kNoUpperBound, "s",
     Bound::kAbove},
};
inline void SafetyFilterNodeParams::validate() const {
  validateFields(kSafetyFilterNodeFields, *this, "");
}

/// The sim nodelet's own numeric parameters (its rates are kSensorRatesFields).
struct SimNodeParams {
  double real_time_factor = 1.0;    //!< free mode: sim seconds per wall second
  double cmd_timeout_s = 1.0;       //!< free mode: sim seconds after which a command is dropped
  double republish_period_s = 1.0;  //!< lockstep: wall seconds before an unanswered state repeats
  int seed = 0;                     //!< scenario seed
  int episode_index = 0;            //!< index of the first episode
  int max_episodes = 0;             //!< stop after this many episodes (0: never)
  void validate() const;            //!< throws ConfigError naming the field (unprefixed)
};
inline constexpr NumberField<SimNodeParams> kSimNodeFields[] = {
    {"real_time_factor", &SimNodeParams::real_time_factor, 0.0, 1e4, "1", Bound::kAboveAtMost},
    {"cmd_timeout_s", &SimNodeParams::cmd_timeout_s, 0.0, kNoUpperBound, "s", Bound::kAbove},
    {"republish_period_s", &SimNodeParams::republish_period_s, 0.0, kNoUpperBound, "s",
     Bound::kAbove},
};
inline constexpr NumberField<SimNodeParams, int> kSimNodeIntFields[] = {
    {"seed", &SimNodeParams::seed, 0, kNoUpperBound, "1"},
    {"episode_index", &SimNodeParams::episode_index, 0, kNoUpperBound, "1"},
    {"max_episodes", &SimNodeParams::max_episodes, 0, kNoUpperBound, "1"},
};
inline void SimNodeParams::validate() const {
  validateFields(kSimNodeFields, *this, "");
  validateFields(kSimNodeIntFields, *this, "");
}

}  // namespace uav_fusion_nav
