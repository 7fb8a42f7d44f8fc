#include "uav_fusion_nav/core/episode_summary.h"

#include <cmath>

#include "uav_fusion_nav/core/config_error.h"
#include "uav_fusion_nav/core/simulator.h"

namespace uav_fusion_nav {

namespace {
constexpr Outcome kOutcomes[] = {Outcome::kRunning, Outcome::kSuccess, Outcome::kCollision,
                                 Outcome::kOutOfBounds, Outcome::kTimeout};

template <typename T>
T field(const nlohmann::json& j, const char* key, const std::string& source) {
  const std::string where = source + ": " + key;
  if (!j.contains(key)) throw ConfigError(where, "missing");
  try {
    return j.at(key).get<T>();
  } catch (const nlohmann::json::exception& e) {
    throw ConfigError(where, std::string("wrong type: ") + e.what());
  }
}
}  // namespace

EpisodeSummary EpisodeSummary::of(const Simulator& sim) {
  EpisodeSummary s;
  s.scenario = sim.scenario().name;
  s.seed = sim.episode().seed;
  s.episode_index = sim.episode().index;
  s.outcome = sim.outcome();
  s.steps = sim.stepCount();
  s.episode_return = sim.episodeReturn();
  s.path_length_m = sim.pathLength();
  s.final_distance_m = sim.distanceToGoal();
  s.sim_time_s = sim.simTime();
  s.terms_sum = sim.termsSum();
  s.min_clearance_m = sim.minClearance();
  return s;
}

nlohmann::json EpisodeSummary::toJson() const {
  nlohmann::json j;
  j["scenario"] = scenario;
  j["seed"] = seed;
  j["episode_index"] = episode_index;
  j["outcome"] = outcomeName(outcome);
  j["steps"] = steps;
  j["return"] = episode_return;
  j["path_length_m"] = path_length_m;
  j["final_distance_m"] = final_distance_m;
  j["sim_time_s"] = sim_time_s;
  j["min_clearance_m"] = std::isfinite(min_clearance_m) ? nlohmann::json(min_clearance_m) : nullptr;
  for (int i = 0; i < RewardBreakdown::kCount; ++i) {
    j["terms"][RewardBreakdown::name(i)] = terms_sum[i];
  }
  return j;
}

EpisodeSummary EpisodeSummary::fromJson(const nlohmann::json& j, const std::string& source) {
  if (!j.is_object()) throw ConfigError(source, "an episode summary must be a JSON object");
  EpisodeSummary s;
  s.scenario = field<std::string>(j, "scenario", source);
  s.seed = field<uint64_t>(j, "seed", source);
  s.episode_index = field<uint64_t>(j, "episode_index", source);
  const std::string outcome = field<std::string>(j, "outcome", source);
  bool known = false;
  for (Outcome o : kOutcomes) {
    if (outcome == outcomeName(o)) {
      s.outcome = o;
      known = true;
    }
  }
  if (!known) throw ConfigError(source + ": outcome", "unknown outcome '" + outcome + "'");
  s.steps = field<int>(j, "steps", source);
  s.episode_return = field<double>(j, "return", source);
  s.path_length_m = field<double>(j, "path_length_m", source);
  s.final_distance_m = field<double>(j, "final_distance_m", source);
  s.sim_time_s = field<double>(j, "sim_time_s", source);
  if (j.contains("min_clearance_m") && !j.at("min_clearance_m").is_null()) {
    s.min_clearance_m = field<double>(j, "min_clearance_m", source);
  }
  const nlohmann::json terms = field<nlohmann::json>(j, "terms", source);
  for (int i = 0; i < RewardBreakdown::kCount; ++i) {
    s.terms_sum[i] = field<double>(terms, RewardBreakdown::name(i), source + ": terms");
  }
  return s;
}

}  // namespace uav_fusion_nav
