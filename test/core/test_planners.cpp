// APF and DWA: closed loop in the real simulator (open arena, an obstacle on the straight line),
// limits and finiteness on adversarial inputs, DWA's rollout against the simulator's kinematics,
// and the observation round trip that the Python access and the nodelets rely on.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <memory>
#include <random>
#include <vector>

#include "test_helpers.h"
#include "uav_fusion_nav/core/apf_planner.h"
#include "uav_fusion_nav/core/config_error.h"
#include "uav_fusion_nav/core/dwa_planner.h"
#include "uav_fusion_nav/core/planner.h"
#include "uav_fusion_nav/core/yaml_reader.h"

namespace uav_fusion_nav {
namespace {

using testing::cylinder;
using testing::fixedScenario;
using testing::noiselessConfig;

/// The shipped, tuned planner (config/planners.yaml), as the nodelets and the harness load it.
std::unique_ptr<Planner> make(const std::string& kind, const SimConfig& c) {
  const std::string path = testing::sourcePath("config/planners.yaml");
  return makePlanner(kind, loadYamlFile(path)[kind], path, c.uav);
}

/// Flies the planner through `sim` on the observation the policy gets; returns the outcome and
/// the closest approach to any obstacle (LiDAR minimum range over the episode).
Outcome fly(Planner& planner, Simulator& sim, double* min_range = nullptr) {
  const SimConfig& c = sim.config();
  std::vector<float> lidar(c.lidar_bins.num_bins), ranges(c.lidar_bins.num_bins);
  float state[kMotionStateSize];
  double closest = std::numeric_limits<double>::infinity();
  while (sim.outcome() == Outcome::kRunning) {
    sim.observation(nullptr, lidar.data(), state);
    const PlannerInput in = plannerInputFromObservation(lidar.data(), state, c.lidar_bins,
                                                        c.stateNormalization(), ranges.data());
    const VelocityCommand cmd = planner.plan(in);
    sim.step(cmd.v_mps, cmd.w_radps);
    closest = std::min(closest, sim.minObstacleRange());
  }
  if (min_range) *min_range = closest;
  return sim.outcome();
}

class PlannerTest : public ::testing::TestWithParam<std::string> {};

TEST_P(PlannerTest, ReachesTheGoalInAnOpenArena) {
  const SimConfig c = noiselessConfig();
  Simulator sim(c, fixedScenario({}, -5, -2, 5, 3));
  auto planner = make(GetParam(), c);
  sim.reset(0, 0);
  EXPECT_EQ(fly(*planner, sim), Outcome::kSuccess);
}

TEST_P(PlannerTest, GoesAroundAnObstacleOnTheStraightLine) {
  const SimConfig c = noiselessConfig();
  // A plain go-to-goal controller flies into this cylinder (test_simulator's collision case).
  Simulator sim(c, fixedScenario({cylinder(0, 0, 0.5)}, -6, 0, 6, 0));
  auto planner = make(GetParam(), c);
  sim.reset(0, 0);
  double closest = 0;
  EXPECT_EQ(fly(*planner, sim, &closest), Outcome::kSuccess);
  EXPECT_GT(closest, c.episode.d_coll_m);
}

TEST_P(PlannerTest, TurnsAwayFromAnObstacleStraightAhead) {
  const SimConfig c = noiselessConfig();
  auto planner = make(GetParam(), c);
  // A wall of returns 2 m ahead spanning +-20 deg, goal 8 m straight ahead, flying at 1 m/s.
  std::vector<float> ranges(128, 10.f);
  PlannerInput in;
  in.ranges_m = ranges.data();
  in.num_bins = 128;
  for (int i = 0; i < 128; ++i) {
    if (std::abs(in.binAngle(i)) < 0.35)
      ranges[i] = static_cast<float>(2.0 / std::cos(in.binAngle(i)));
  }
  in.goal_distance_m = 8.0;
  in.goal_bearing_rad = 0.02;  // the goal a touch to the left
  in.v_mps = 1.0;
  const VelocityCommand cmd = planner->plan(in);
  EXPECT_GT(std::abs(cmd.w_radps), 0.3) << "should turn";
  EXPECT_LT(cmd.v_mps, 1.0) << "should slow down";
  // Without the wall it flies straight on, at full speed or close to it.
  std::fill(ranges.begin(), ranges.end(), 10.f);
  const VelocityCommand free = planner->plan(in);
  EXPECT_LT(std::abs(free.w_radps), 0.2);
  EXPECT_GT(free.v_mps, 0.8);
}

TEST_P(PlannerTest, RespectsLimitsAndNeverEmitsNaN) {
  const SimConfig c = noiselessConfig();
  auto planner = make(GetParam(), c);
  std::mt19937 rng(7);
  std::uniform_real_distribution<float> range(0.0f, 10.0f);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::vector<float> ranges(128);
  for (int trial = 0; trial < 300; ++trial) {
    for (float& r : ranges) r = range(rng);
    if (trial % 5 == 0) ranges[trial % 128] = std::numeric_limits<float>::quiet_NaN();
    if (trial % 7 == 0) std::fill(ranges.begin(), ranges.end(), 0.0f);  // touching everything
    PlannerInput in;
    in.ranges_m = ranges.data();
    in.num_bins = 128;
    in.goal_distance_m = trial % 11 == 0 ? 0.0 : 20.0 * (u(rng) + 1.0);
    in.goal_bearing_rad = 3.14159 * u(rng);
    in.v_mps = u(rng);
    in.w_radps = u(rng);
    const VelocityCommand cmd = planner->plan(in);
    ASSERT_TRUE(std::isfinite(cmd.v_mps) && std::isfinite(cmd.w_radps)) << "trial " << trial;
    EXPECT_LE(std::abs(cmd.v_mps), c.uav.v_max_mps + 1e-9);
    EXPECT_LE(std::abs(cmd.w_radps), c.uav.w_max_radps + 1e-9);
    EXPECT_GE(cmd.v_mps, 0.0);  // neither planner reverses
  }
}

INSTANTIATE_TEST_SUITE_P(Planners, PlannerTest, ::testing::Values("apf", "dwa"));

TEST(Dwa, RolloutIsTheSimulatorsKinematics) {
  const SimConfig c = noiselessConfig();
  DwaConfig dc;
  dc.horizon_s = 1.6;  // four decisions
  DwaPlanner dwa(dc, c.uav);
  std::vector<UavState> poses;
  dwa.rollout(0.2, -0.1, 0.9, 0.6, &poses);
  ASSERT_EQ(poses.size(), 16u);
  // The ODE world flying the same command from the same speeds ends at the same pose.
  UavWorld world(c.uav);
  world.resetUav(0, 0, 0);
  // bring the ODE body to (0.2, -0.1) first, then restart the clock from the pose reached
  UavState s0;
  while (std::abs(world.state().v_mps - 0.2) > 1e-9 ||
         std::abs(world.state().w_radps + 0.1) > 1e-9) {
    world.step(0.2, -0.1);
    s0 = world.state();
  }
  for (int k = 0; k < 16; ++k) world.step(0.9, 0.6);
  const UavState e = world.state();
  const UavState p = poses.back();
  // rotate the rollout (body frame at s0) into the world
  const double cx = std::cos(s0.yaw_rad), sx = std::sin(s0.yaw_rad);
  EXPECT_NEAR(s0.x_m + cx * p.x_m - sx * p.y_m, e.x_m, 1e-5);
  EXPECT_NEAR(s0.y_m + sx * p.x_m + cx * p.y_m, e.y_m, 1e-5);
  EXPECT_NEAR(wrapAngle(s0.yaw_rad + p.yaw_rad - e.yaw_rad), 0.0, 1e-5);
  EXPECT_NEAR(p.v_mps, e.v_mps, 1e-9);
}

TEST(Dwa, WindowIsTheReachableSpeedsAndCollidingCandidatesAreInadmissible) {
  const SimConfig c = noiselessConfig();
  DwaPlanner dwa(DwaConfig{}, c.uav);
  std::vector<float> ranges(128, 10.f);
  PlannerInput in;
  in.ranges_m = ranges.data();
  in.num_bins = 128;
  for (int i = 0; i < 128; ++i) {
    if (std::abs(in.binAngle(i)) < 0.3) ranges[i] = 1.6f;
  }
  in.goal_distance_m = 10.0;
  in.v_mps = 0.5;
  dwa.plan(in);
  const double dv = c.uav.accel_max_mps2 * c.uav.decisionPeriod();
  int straight_fast = 0, admissible = 0;
  for (const DwaCandidate& k : dwa.candidates()) {
    EXPECT_GE(k.v_mps, std::max(0.0, 0.5 - dv) - 1e-9);
    EXPECT_LE(k.v_mps, std::min(c.uav.v_max_mps, 0.5 + dv) + 1e-9);
    EXPECT_LE(std::abs(k.w_radps), c.uav.w_max_radps + 1e-9);
    if (k.v_mps > 0.9 && std::abs(k.w_radps) < 0.1) {  // at the wall 1.6 m ahead: every one out
      ++straight_fast;
      EXPECT_FALSE(k.admissible) << "v " << k.v_mps << " w " << k.w_radps;
    }
    if (k.admissible) {  // keeps the safety distance and can stop within its free travel
      ++admissible;
      EXPECT_GT(k.clearance_m, 0.0);
      EXPECT_LE(k.v_mps * k.v_mps, 2.0 * k.dist_m * c.uav.accel_max_mps2 + 1e-9);
    }
  }
  EXPECT_GT(straight_fast, 0);
  EXPECT_GT(admissible, 0);  // turning away is still possible
}

TEST(Planner, ObservationRoundTripRecoversTheMetricInputs) {
  const SimConfig c = noiselessConfig();
  std::vector<float> lidar_norm(128), ranges(128);
  for (int i = 0; i < 128; ++i) lidar_norm[i] = static_cast<float>(i) / 127.f;
  float state[kMotionStateSize];
  normalizeState(c.stateNormalization(), 7.5, -2.0, 0.4, -0.3, state);
  const PlannerInput in = plannerInputFromObservation(lidar_norm.data(), state, c.lidar_bins,
                                                      c.stateNormalization(), ranges.data());
  EXPECT_NEAR(in.goal_distance_m, 7.5, 1e-5);
  EXPECT_NEAR(in.goal_bearing_rad, -2.0, 1e-5);
  EXPECT_NEAR(in.v_mps, 0.4, 1e-6);
  EXPECT_NEAR(in.w_radps, -0.3, 1e-6);
  EXPECT_NEAR(ranges[127], c.lidar_bins.max_range_m, 1e-5);
  std::vector<Point2> pts;
  obstaclePoints(in, &pts);
  EXPECT_EQ(pts.size(), 127u);  // the last bin is empty (max range)
}

TEST(Planner, ConfigsNameTheBadField) {
  try {
    parseDwaConfig(YAML::Load("{v_samples: 1}"), "planners.yaml");
    FAIL() << "accepted v_samples 1";
  } catch (const ConfigError& e) {
    EXPECT_EQ(e.field(), "v_samples");
    EXPECT_NE(std::string(e.what()).find("planners.yaml"), std::string::npos);
  }
  EXPECT_THROW(parseApfConfig(YAML::Load("{k_rep: 1, typo: 2}"), "x"), ConfigError);
  EXPECT_THROW(parseApfConfig(YAML::Load("{influence_m: -1}"), "x"), ConfigError);
  EXPECT_NO_THROW(parseApfConfig(YAML::Load("{k_rep: 0.5}"), "x"));
  EXPECT_THROW(makePlanner("rrt", YAML::Node(), "x", UavConfig{}), std::invalid_argument);
  // the in-code defaults are the shipped file's values
  const YAML::Node shipped = loadYamlFile(testing::sourcePath("config/planners.yaml"));
  EXPECT_DOUBLE_EQ(parseDwaConfig(shipped["dwa"], "f").horizon_s, DwaConfig{}.horizon_s);
  EXPECT_DOUBLE_EQ(parseApfConfig(shipped["apf"], "f").k_tan, ApfConfig{}.k_tan);
}

}  // namespace
}  // namespace uav_fusion_nav
