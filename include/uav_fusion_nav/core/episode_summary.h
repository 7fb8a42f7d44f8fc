// One finished episode as the simulator reports it: the one schema of the episode log (a JSON
// object per line of episodes.jsonl) that the sim nodelet writes and the evaluation harness and
// benches read (through the bindings' read_episode_summary). Writers may add fields of their own
// (the sim nodelet: ROS stamps, wall time, response times); readers ignore what they do not know.
#pragma once

#include <cstdint>
#include <limits>
#include <nlohmann/json.hpp>
#include <string>

#include "uav_fusion_nav/core/reward.h"

namespace uav_fusion_nav {

class Simulator;

struct EpisodeSummary {
  std::string scenario;        //!< the scenario's name (file stem)
  uint64_t seed = 0;           //!< the episode generator's seed
  uint64_t episode_index = 0;  //!< the episode's index within (scenario, seed)
  Outcome outcome = Outcome::kRunning;
  int steps = 0;                //!< decisions taken
  double episode_return = 0;    //!< undiscounted sum of rewards ("return")
  double path_length_m = 0;     //!< metres flown
  double final_distance_m = 0;  //!< metres from the goal at the end, in the horizontal plane
  double sim_time_s = 0;        //!< seconds of sim time at the end
  /// metres: the least true clearance of the episode (body centre to the nearest obstacle not
  /// flown over, every physics step; +inf with no obstacle, null in JSON)
  double min_clearance_m = std::numeric_limits<double>::infinity();
  RewardBreakdown terms_sum;  //!< each reward term summed over the episode ("terms")

  /// The episode `sim` has just run (its current state).
  static EpisodeSummary of(const Simulator& sim);
  /// The log's JSON object: scenario, seed, episode_index, outcome (its name), steps, return,
  /// path_length_m, final_distance_m, sim_time_s, min_clearance_m, terms {name: sum}.
  nlohmann::json toJson() const;
  /// Reads toJson()'s object (extra fields ignored; min_clearance_m may be missing, as in logs
  /// older than it); throws ConfigError naming `source` and the first missing or mistyped field,
  /// or an unknown outcome.
  static EpisodeSummary fromJson(const nlohmann::json& j, const std::string& source);
};

}  // namespace uav_fusion_nav
