#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <string>
#include <utility>
#include <vector>

#include "test_helpers.h"
#include "uav_fusion_nav/core/batch_simulator.h"
#include "uav_fusion_nav/core/config_error.h"
#include "uav_fusion_nav/core/episode_summary.h"
#include "uav_fusion_nav/core/simulator.h"

namespace uav_fusion_nav {
namespace {

using testing::box;
using testing::cylinder;
using testing::fixedScenario;
using testing::noiselessConfig;
using testing::sourcePath;
using testing::writeTemp;

/// Flies (v, w) until the episode ends; returns the last result.
StepResult flyUntilDone(Simulator& sim, double v, double w) {
  StepResult r;
  while (sim.outcome() == Outcome::kRunning) r = sim.step(v, w);
  return r;
}

TEST(Simulator, ReachesGoalInOpenArena) {
  Simulator sim(noiselessConfig(), fixedScenario({}, -5, 0, 5, 0));
  sim.reset(0, 0);
  const StepResult r = flyUntilDone(sim, 1.0, 0.0);
  EXPECT_EQ(r.outcome, Outcome::kSuccess);
  EXPECT_TRUE(r.terminated);
  EXPECT_FALSE(r.truncated);
  EXPECT_DOUBLE_EQ(r.terms.completion, 200.0);
  // 9.5 m at 1 m/s with 0.4 s decisions: about 24-25 decisions.
  EXPECT_NEAR(sim.stepCount(), 25, 1);
  EXPECT_NEAR(sim.pathLength(), 9.5, 0.45);
}

TEST(Simulator, CollisionWhenLidarRangeDropsBelowDcoll) {
  Simulator sim(noiselessConfig(), fixedScenario({cylinder(0, 0, 0.5)}, -5, 0, 5, 0));
  sim.reset(0, 0);
  const StepResult r = flyUntilDone(sim, 1.0, 0.0);
  EXPECT_EQ(r.outcome, Outcome::kCollision);
  EXPECT_DOUBLE_EQ(r.terms.collision, -100.0);
  EXPECT_LT(sim.minObstacleRange(), 1.0);
  // Stopped by the LiDAR criterion before touching: surface at x = -0.5, body radius 0.3.
  EXPECT_LT(sim.uavState().x_m, -0.8);
}

TEST(Simulator, OdeContactIsACollisionEvenWithDcollZero) {
  SimConfig c = noiselessConfig();
  c.episode.d_coll_m = 0.0;
  c.episode.d_pre_m = 0.01;
  Simulator sim(c, fixedScenario({cylinder(0, 0, 0.5)}, -5, 0, 5, 0));
  sim.reset(0, 0);
  EXPECT_EQ(flyUntilDone(sim, 1.0, 0.0).outcome, Outcome::kCollision);
  EXPECT_GT(sim.uavState().x_m, -0.85);  // the sphere (0.3 m) touched the surface (-0.5 m)
}

TEST(Simulator, OutOfBoundsAndTimeout) {
  Simulator sim(noiselessConfig(), fixedScenario({}, -5, 0, 5, 0));
  sim.reset(0, 0);
  StepResult r = flyUntilDone(sim, -1.0, 0.0);  // backwards, out through x = -12
  EXPECT_EQ(r.outcome, Outcome::kOutOfBounds);
  EXPECT_DOUBLE_EQ(r.terms.out_of_bounds, -100.0);
  EXPECT_LT(r.terms.forward, 0.0);

  sim.reset(0, 1);
  r = flyUntilDone(sim, 0.0, 0.0);  // hover
  EXPECT_EQ(r.outcome, Outcome::kTimeout);
  EXPECT_TRUE(r.truncated);
  EXPECT_FALSE(r.terminated);
  EXPECT_EQ(sim.stepCount(), 70);
  EXPECT_DOUBLE_EQ(r.terms.timeout, -100.0);
  EXPECT_NEAR(r.terms.time, -0.7, 1e-12);
  EXPECT_THROW(sim.step(0, 0), std::logic_error);
}

TEST(Simulator, RewardBreakdownFollowThePaper) {
  Simulator sim(noiselessConfig(), fixedScenario({}, -5, 0, 5, 0));
  sim.reset(0, 0);
  const double d0 = sim.distanceToGoal();
  StepResult r = sim.step(0.5, 0.5);
  EXPECT_NEAR(r.terms.distance, 10.0 * (d0 - sim.distanceToGoal()), 1e-9);
  EXPECT_NEAR(r.terms.forward, 2.0 * 0.5, 1e-12);
  EXPECT_NEAR(r.terms.smoothness, -0.5 * (0.25 + 0.25), 1e-12);  // from (0, 0)
  EXPECT_NEAR(r.terms.time, -0.01, 1e-12);
  const UavState s = sim.uavState();
  const double theta = wrapAngle(std::atan2(-s.y_m, 5 - s.x_m) - s.yaw_rad);
  EXPECT_NEAR(r.terms.heading, 5.0 * std::cos(theta), 1e-9);
  EXPECT_DOUBLE_EQ(r.terms.completion + r.terms.collision + r.terms.out_of_bounds + r.terms.timeout,
                   0.0);
  EXPECT_NEAR(r.reward, r.terms.total(), 1e-12);
  r = sim.step(0.5, 0.5);
  EXPECT_NEAR(r.terms.smoothness, 0.0, 1e-12);
  EXPECT_NEAR(r.terms.time, -0.02, 1e-12);
}

TEST(Simulator, HeadingTermCanBeGatedBySpeed) {
  RewardConfig c;
  EpisodeConfig e;
  RewardInput in{5, 5, 0.0, 0, 0, 0, 1, 1, 0.0, 5.0, 1, Outcome::kRunning};
  EXPECT_DOUBLE_EQ(computeReward(c, e, in).heading, 5.0);  // the paper: paid while hovering
  c.heading_gated_by_speed = true;
  EXPECT_DOUBLE_EQ(computeReward(c, e, in).heading, 0.0);
  in.v_mps = 0.5;
  EXPECT_DOUBLE_EQ(computeReward(c, e, in).heading, 2.5);
  in.v_mps = -0.5;
  EXPECT_DOUBLE_EQ(computeReward(c, e, in).heading, 0.0);
}

TEST(Simulator, GeodesicProgressPaysTheDetourThroughAWallsOpening) {
  // A wall across x = 0 from below the arena up to y = 2; the opening y in [2, 6.5] is the way.
  const Scenario wall = fixedScenario({box(0.0, -2.75, 0.3, 9.5, 0.0)}, -3, 0, 3, 0);
  for (const RewardConfig::Progress progress :
       {RewardConfig::Progress::kEuclidean, RewardConfig::Progress::kGeodesic}) {
    SimConfig c = noiselessConfig();
    c.reward.progress = progress;
    Simulator sim(c, wall);
    sim.reset(0, 0);
    const bool geodesic = progress == RewardConfig::Progress::kGeodesic;
    SCOPED_TRACE(progressName(progress));
    if (geodesic) {
      EXPECT_GT(sim.progressDistance(), sim.distanceToGoal() + 2.0);  // around the wall's end
    } else {
      EXPECT_DOUBLE_EQ(sim.progressDistance(), sim.distanceToGoal());
    }
    while (sim.uavState().yaw_rad < 1.4) sim.step(0.0, c.uav.w_max_radps);  // face the opening
    const double d0 = sim.progressDistance();
    const StepResult r = sim.step(c.uav.v_max_mps, 0.0);
    ASSERT_EQ(r.outcome, Outcome::kRunning);
    EXPECT_NEAR(r.terms.distance, c.reward.c_d * (d0 - sim.progressDistance()), 1e-9);
    // Euclidean: flying along the wall to its opening is a loss; geodesic: it is the progress.
    if (geodesic) {
      EXPECT_GT(r.terms.distance, 0.5 * c.reward.c_d * 0.3);
      EXPECT_GT(r.terms.heading, 0.5 * c.reward.c_diff);
    } else {
      EXPECT_LT(r.terms.distance, 0.0);
      EXPECT_LT(r.terms.heading, 0.5 * c.reward.c_diff);
    }
  }
}

TEST(Simulator, PreCollisionBandIsPenalised) {
  RewardConfig c;
  EpisodeConfig e;
  RewardInput in{5, 5, 0, 0, 0, 0, 1, 1, 0, 1.25, 1, Outcome::kRunning};
  EXPECT_NEAR(computeReward(c, e, in).collision, -50.0 / 1.25, 1e-12);
  in.d_o_m = 1.5;  // outside the band
  EXPECT_DOUBLE_EQ(computeReward(c, e, in).collision, 0.0);
}

TEST(Simulator, SameSeedSameEpisodeBitForBit) {
  SimConfig c = loadSimConfig(sourcePath("config/sim.yaml"));  // with noise
  const Scenario sc = loadScenario(sourcePath("scenarios/training.yaml"));
  Simulator a(c, sc), b(c, sc);
  a.reset(11, 5);
  b.reset(0, 0);
  b.reset(11, 5);
  std::vector<float> da(a.observationBuilder().depthSize()), db(da.size()), la(128), lb(128), sa(5),
      sb(5);
  for (int k = 0; k < 30 && a.outcome() == Outcome::kRunning; ++k) {
    const double v = 0.8, w = 0.3 * std::sin(0.2 * k);
    const StepResult ra = a.step(v, w), rb = b.step(v, w);
    a.observation(da.data(), la.data(), sa.data());
    b.observation(db.data(), lb.data(), sb.data());
    ASSERT_EQ(std::memcmp(da.data(), db.data(), da.size() * 4), 0) << "step " << k;
    ASSERT_EQ(std::memcmp(la.data(), lb.data(), 128 * 4), 0);
    ASSERT_EQ(std::memcmp(sa.data(), sb.data(), 5 * 4), 0);
    ASSERT_EQ(ra.reward, rb.reward);
  }
  // The two simulators flew the same episode, every field of it; another index is another one.
  EXPECT_EQ(testing::describe(a.episode()), testing::describe(b.episode()));
  EXPECT_EQ(testing::describe(a.episode()), testing::describe(generateEpisode(sc, 11, 5)));
  EXPECT_NE(testing::describe(generateEpisode(sc, 11, 5)),
            testing::describe(generateEpisode(sc, 11, 6)));
}

TEST(Simulator, ObservationLayoutAndRanges) {
  Simulator sim(loadSimConfig(sourcePath("config/sim.yaml")),
                loadScenario(sourcePath("scenarios/mission_1.yaml")));
  sim.reset(0, 0);
  std::vector<float> d(4 * 64 * 64), l(128), s(5);
  sim.observation(d.data(), l.data(), s.data());
  for (float x : d) ASSERT_TRUE(x >= 0.f && x <= 1.f);
  for (float x : l) ASSERT_TRUE(x >= 0.f && x <= 1.f);
  // At the start the UAV faces the goal (yaw noise 0.2): cos term near 1, sin near 0.5.
  EXPECT_NEAR(s[0], sim.distanceToGoal() / 30.0, 1e-6);
  EXPECT_GT(s[2], 0.97);
  EXPECT_NEAR(s[3], 0.5f, 1e-6);  // v = 0
  EXPECT_NEAR(s[4], 0.5f, 1e-6);  // w = 0
  // First frame fills the stack.
  EXPECT_EQ(std::memcmp(d.data(), d.data() + 3 * 4096, 4096 * 4), 0);
}

TEST(Simulator, StepRejectsNonFiniteCommands) {
  Simulator sim(noiselessConfig(), fixedScenario({}, -5, 0, 5, 0));
  EXPECT_THROW(sim.step(std::nan(""), 0), std::invalid_argument);
  EXPECT_THROW(sim.step(0, INFINITY), std::invalid_argument);
  EXPECT_EQ(sim.stepCount(), 0);
}

TEST(Simulator, PhysicsStepByStepIsTheDecisionStepBitForBit) {
  // The free mode's door (one physics step at a time) and step() are one model: same states,
  // rewards, terms, outcomes and observations, to the bit, over a whole episode (noise included).
  const Scenario sc =
      fixedScenario({cylinder(2, 0.6, 0.5), box(-1, -1.5, 1.0, 1.0, 0.0)}, -5, 0, 5, 0);
  Simulator a(loadSimConfig(sourcePath("config/sim.yaml")), sc), b(a.config(), sc);
  a.reset(4, 2);
  b.reset(4, 2);
  const int per = a.config().uav.steps_per_decision;
  std::vector<float> oa(a.observationBuilder().depthSize() + 128 + 5), ob(oa.size());
  for (int k = 0; a.outcome() == Outcome::kRunning; ++k) {
    const double v = 0.3 + 0.7 * std::abs(std::sin(0.3 * k)), w = 0.8 * std::sin(0.7 * k);
    const StepResult ra = a.step(v, w);
    int physics = 0;
    while (!b.stepPhysics(v, w)) ++physics;
    ASSERT_LT(physics, per);
    const StepResult& rb = b.lastResult();
    ASSERT_EQ(ra.outcome, rb.outcome) << "decision " << k;
    ASSERT_EQ(ra.reward, rb.reward) << "decision " << k;
    for (int i = 0; i < RewardBreakdown::kCount; ++i) ASSERT_EQ(ra.terms[i], rb.terms[i]);
    ASSERT_EQ(a.uavState().x_m, b.uavState().x_m);
    ASSERT_EQ(a.uavState().yaw_rad, b.uavState().yaw_rad);
    ASSERT_EQ(a.simTime(), b.simTime());
    ASSERT_EQ(a.stepCount(), b.stepCount());
    ASSERT_EQ(a.pathLength(), b.pathLength());
    a.observation(oa.data(), oa.data() + a.observationBuilder().depthSize(),
                  oa.data() + oa.size() - 5);
    b.observation(ob.data(), ob.data() + b.observationBuilder().depthSize(),
                  ob.data() + ob.size() - 5);
    ASSERT_EQ(oa, ob) << "decision " << k;
  }
  EXPECT_NE(a.outcome(), Outcome::kTimeout);  // the episode ended by flight, in both alike
}

TEST(Simulator, AGoalReachedMidDecisionEndsItThere) {
  // Goal 1.65 m ahead (radius 0.5 m): from rest at 2 m/s^2 and 1 m/s the UAV is within 0.5 m
  // of it part-way through its fourth decision.
  Simulator sim(noiselessConfig(), fixedScenario({}, -5, 0, -3.35, 0));
  sim.reset(0, 0);
  int physics = 0;
  while (sim.outcome() == Outcome::kRunning) {
    sim.stepPhysics(1.0, 0.0);
    ++physics;
  }
  EXPECT_EQ(sim.outcome(), Outcome::kSuccess);
  const int per = sim.config().uav.steps_per_decision;
  EXPECT_EQ(sim.stepCount(), 4);
  EXPECT_GT(physics, 3 * per);
  EXPECT_LT(physics, 4 * per);  // the last decision ended early, at the physics step of arrival
  EXPECT_THROW(sim.stepPhysics(1.0, 0.0), std::logic_error);
  EXPECT_THROW(sim.stepPhysics(std::nan(""), 0.0), std::invalid_argument);
}

TEST(Simulator, SensorsRenderedBetweenDecisionsShowTheCurrentStateAndLeaveTheObservation) {
  // A twin deciding every physics step renders, at its decisions, what renderLidar/renderDepth
  // give between the other's decisions; the other's observation stays its last decision's.
  SimConfig c = noiselessConfig();
  SimConfig every = c;
  every.uav.steps_per_decision = 1;
  const Scenario sc =
      fixedScenario({cylinder(-2, 0.8, 0.5), box(0, -1.2, 1.0, 1.0, 0.3)}, -5, 0, 5, 0);
  Simulator sim(c, sc), twin(every, sc);
  sim.reset(1, 1);
  twin.reset(1, 1);
  std::vector<float> obs0(sim.observationBuilder().depthSize()), obs(obs0.size());
  sim.observation(obs0.data(), nullptr, nullptr);
  const std::vector<float> depth0 = sim.depthImage();
  for (int k = 0; k < 3; ++k) {
    ASSERT_FALSE(sim.stepPhysics(0.8, 0.4));
    twin.step(0.8, 0.4);
  }
  ASSERT_EQ(sim.uavState().x_m, twin.uavState().x_m);
  EXPECT_EQ(sim.depthImage(), depth0);  // nothing rendered yet
  sim.renderDepth();
  sim.renderLidar();
  EXPECT_EQ(sim.depthImage(), twin.depthImage());
  ASSERT_EQ(sim.lidarPoints().size(), twin.lidarPoints().size());
  for (size_t i = 0; i < sim.lidarPoints().size(); ++i) {
    ASSERT_EQ(sim.lidarPoints()[i].x, twin.lidarPoints()[i].x);
  }
  EXPECT_NE(sim.depthImage(), depth0);  // the UAV moved: the render is of now
  sim.observation(obs.data(), nullptr, nullptr);
  EXPECT_EQ(obs, obs0);
  // step() while a decision is part-way through is refused; the decision completes as usual.
  EXPECT_THROW(sim.step(0.8, 0.4), std::logic_error);
  EXPECT_TRUE(sim.stepPhysics(0.8, 0.4));
  EXPECT_EQ(sim.stepCount(), 1);
}

TEST(BatchSimulator, MatchesSingleSimulatorsAndAutoResets) {
  const SimConfig c = loadSimConfig(sourcePath("config/sim.yaml"));
  const Scenario sc = loadScenario(sourcePath("scenarios/training.yaml"));
  const int n = 3;
  for (int threads : {1, 2}) {
    BatchSimulator batch(c, sc, n, threads);
    const size_t ds = batch.depthSize();
    std::vector<float> depth(n * ds), lidar(n * 128), state(n * 5), reward(n), terms(n * 9),
        fdepth(n * ds), flidar(n * 128), fstate(n * 5), ret(n);
    std::vector<uint8_t> term(n), trunc(n), outc(n);
    std::vector<int32_t> steps(n);
    std::vector<uint64_t> idx(n);
    batch.bind({depth.data(), lidar.data(), state.data(), reward.data(), terms.data(), term.data(),
                trunc.data(), outc.data(), fdepth.data(), flidar.data(), fstate.data(),
                steps.data(), ret.data(), idx.data()});
    batch.reset(9);
    std::vector<std::unique_ptr<Simulator>> ref;
    for (int i = 0; i < n; ++i) {
      ref.push_back(std::make_unique<Simulator>(c, sc));
      ref[i]->reset(9, i);
    }
    std::vector<uint64_t> next(n);
    for (int i = 0; i < n; ++i) next[i] = i;
    std::vector<float> actions(2 * n), l(128);
    int finished = 0;
    for (int k = 0; k < 150; ++k) {
      for (int i = 0; i < n; ++i) {
        actions[2 * i] = 1.0f;
        actions[2 * i + 1] = static_cast<float>(0.5 * std::sin(0.1 * k + i));
      }
      batch.step(actions.data());
      for (int i = 0; i < n; ++i) {
        const StepResult r = ref[i]->step(actions[2 * i], actions[2 * i + 1]);
        ASSERT_EQ(reward[i], static_cast<float>(r.reward)) << "env " << i << " step " << k;
        ASSERT_EQ(outc[i], static_cast<uint8_t>(r.outcome));
        if (r.terminated || r.truncated) {
          ref[i]->observation(nullptr, l.data(), nullptr);
          ASSERT_EQ(std::memcmp(l.data(), flidar.data() + i * 128, 128 * 4), 0);
          next[i] += n;
          ref[i]->reset(9, next[i]);
          ++finished;
        }
        ASSERT_EQ(idx[i], next[i]);
        ref[i]->observation(nullptr, l.data(), nullptr);
        ASSERT_EQ(std::memcmp(l.data(), lidar.data() + i * 128, 128 * 4), 0);
      }
    }
    EXPECT_GT(finished, 3) << "threads " << threads;
  }
}

// ---- configs and scenario files -------------------------------------------------------------
TEST(Config, ShippedConfigAndScenariosLoad) {
  EXPECT_NO_THROW(loadSimConfig(sourcePath("config/sim.yaml")));
  for (const char* s : {"training", "mission_1", "mission_2", "mission_3", "generalization_1",
                        "generalization_2"}) {
    const Scenario sc = loadScenario(sourcePath(std::string("scenarios/") + s + ".yaml"));
    EXPECT_EQ(sc.name, s);
    const Episode e = generateEpisode(sc, 1, 2);
    EXPECT_GE(e.obstacles.size(), 4u) << s;
    for (const auto& o : e.obstacles) {
      EXPECT_GE(o.signedDistance(e.start_x_m, e.start_y_m), 1.0) << s;
      EXPECT_GE(o.signedDistance(e.goal_x_m, e.goal_y_m), 1.0) << s;
    }
  }
}

TEST(Config, BadSimConfigNamesTheField) {
  try {
    parseSimConfig(YAML::Load("lidar: {azimuth_resolution_deg: -1}"), "sim.yaml");
    FAIL();
  } catch (const ConfigError& e) {
    EXPECT_EQ(e.field(), "lidar.azimuth_resolution_deg");
    EXPECT_NE(std::string(e.what()).find("sim.yaml"), std::string::npos) << e.what();
  }
  try {
    parseSimConfig(YAML::Load("uav: {v_max: 2.0}"), "sim.yaml");  // misspelt key
    FAIL();
  } catch (const ConfigError& e) {
    EXPECT_EQ(e.field(), "uav.v_max");
  }
  EXPECT_THROW(parseSimConfig(YAML::Load("episode: {d_coll_m: 2.0, d_pre_m: 1.0}"), "x"),
               ConfigError);
  EXPECT_THROW(parseSimConfig(YAML::Load("uav: {dt_s: fast}"), "x"), ConfigError);
  EXPECT_EQ(parseSimConfig(YAML::Load("reward: {progress: geodesic}"), "x").reward.progress,
            RewardConfig::Progress::kGeodesic);
  for (const auto& [bad, field] : std::vector<std::pair<std::string, std::string>>{
           {"reward: {progress: shortest}", "reward.progress"},
           {"reward: {progress: geodesic, geodesic_clearance_m: 1.0}",
            "reward.geodesic_clearance_m"}}) {
    try {
      parseSimConfig(YAML::Load(bad), "sim.yaml");
      FAIL() << bad;
    } catch (const ConfigError& e) {
      EXPECT_EQ(e.field(), field) << e.what();
    }
  }
}

TEST(Config, BadScenarioFileNamesFileFieldAndValue) {
  const std::string base = "start_goal: {pairs: [{start: [-11, 0], goal: [11, 0]}]}\n";
  auto expectError = [&](const std::string& name, const std::string& text, const std::string& field,
                         const std::string& value) {
    const std::string path = writeTemp(name, text);
    try {
      loadScenario(path);
      FAIL() << "no error for " << name;
    } catch (const ConfigError& e) {
      const std::string what = e.what();
      EXPECT_EQ(e.field(), field) << what;
      EXPECT_NE(what.find(path), std::string::npos) << what;
      EXPECT_NE(what.find(value), std::string::npos) << what;
    }
  };
  expectError("bad_radius.yaml",
              base + "obstacles: [{shape: cylinder, x_m: 0, y_m: 0, radius_m: -2}]\n",
              "obstacles[0].radius_m", "-2");
  expectError("bad_shape.yaml", base + "obstacles: [{shape: cone, x_m: 0, y_m: 0}]\n",
              "obstacles[0].shape", "cone");
  expectError("bad_key.yaml", base + "obstacles: [{shape: box, x_m: 0, y_m: 0, sizex: 1}]\n",
              "obstacles[0].sizex", "unknown key");
  expectError("bad_goal.yaml", "start_goal: {pairs: [{start: [-11, 0], goal: [30, 0]}]}\n",
              "start_goal.pairs[0].goal", "30");
  expectError("no_start.yaml", "arena: {x_min: -1, x_max: 1, y_min: -1, y_max: 1}\n",
              "start_goal.pairs", "required");
  try {
    loadScenario("/nonexistent/scenario.yaml");
    FAIL();
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent/scenario.yaml"), std::string::npos);
  }
}

/// FNV-1a over the bytes of `v` (pins a float sequence bit for bit).
uint64_t fnv1a(const std::vector<float>& v) {
  uint64_t h = 0xcbf29ce484222325ull;
  const auto* p = reinterpret_cast<const unsigned char*>(v.data());
  for (size_t i = 0; i < v.size() * sizeof(float); ++i) h = (h ^ p[i]) * 0x100000001b3ull;
  return h;
}

TEST(Simulator, OneLidarFrameIsTodaysObservationBitForBit) {
  // lidar_frames 1 (the default) is the observation from before the LiDAR history: the latest
  // scan's normalised bins. The golden is the LiDAR observation of these 13 decisions (with
  // noise) recorded with the bindings built before the history existed (commit ecb146c).
  const SimConfig c = loadSimConfig(sourcePath("config/sim.yaml"));
  ASSERT_EQ(c.lidar_frames, 1);
  Simulator sim(c, loadScenario(sourcePath("scenarios/training.yaml")));
  LidarDownsampler bins(c.lidar_bins);
  sim.reset(7, 3);
  std::vector<float> seq, l(128), want(128);
  for (int k = 0;; ++k) {
    ASSERT_EQ(sim.observationBuilder().lidarSize(), 128);
    sim.observation(nullptr, l.data(), nullptr);
    bins.normalize(sim.observationBuilder().binsM().data(), want.data());
    ASSERT_EQ(std::memcmp(l.data(), want.data(), 128 * sizeof(float)), 0) << "decision " << k;
    seq.insert(seq.end(), l.begin(), l.end());
    if (k == 12) break;
    sim.step(0.8, 0.4 * std::sin(0.3 * k));
    ASSERT_EQ(sim.outcome(), Outcome::kRunning);
  }
  EXPECT_EQ(fnv1a(seq), 0x9ad9f6cc57b6152aull);
}

TEST(Simulator, LidarHistoryIsTheOneFrameSequenceOldestFirstAndRefilledAtReset) {
  // The same episodes flown with one and with three LiDAR frames: the three-frame observation of
  // decision t is the one-frame observations of t-2, t-1, t (the episode's first where t < 2),
  // and depth, state and rewards are unchanged.
  SimConfig c1 = loadSimConfig(sourcePath("config/sim.yaml"));  // with noise
  SimConfig c3 = c1;
  c3.lidar_frames = 3;
  const Scenario sc = loadScenario(sourcePath("scenarios/training.yaml"));
  Simulator a(c1, sc), b(c3, sc);
  ASSERT_EQ(b.observationBuilder().lidarSize(), 3 * 128);
  const size_t ds = a.observationBuilder().depthSize();
  std::vector<float> da(ds), db(ds), la(128), lb(3 * 128), sa(5), sb(5);
  for (uint64_t index : {3u, 4u}) {  // the second reset must forget the first episode
    a.reset(7, index);
    b.reset(7, index);
    std::vector<std::vector<float>> rec;  // a's observations of this episode
    for (int t = 0; t <= 6 && a.outcome() == Outcome::kRunning; ++t) {
      if (t > 0) {
        const double w = 0.4 * std::sin(0.3 * t);
        const StepResult ra = a.step(0.8, w), rb = b.step(0.8, w);
        ASSERT_EQ(ra.reward, rb.reward) << "decision " << t;
      }
      a.observation(da.data(), la.data(), sa.data());
      b.observation(db.data(), lb.data(), sb.data());
      rec.push_back(la);
      ASSERT_EQ(std::memcmp(da.data(), db.data(), ds * sizeof(float)), 0) << "decision " << t;
      ASSERT_EQ(std::memcmp(sa.data(), sb.data(), 5 * sizeof(float)), 0) << "decision " << t;
      for (int f = 0; f < 3; ++f) {
        const std::vector<float>& want = rec[std::max(0, t - 2 + f)];
        ASSERT_EQ(std::memcmp(lb.data() + 128 * f, want.data(), 128 * sizeof(float)), 0)
            << "episode " << index << " decision " << t << " frame " << f;
      }
    }
    ASSERT_GE(rec.size(), 5u);
  }
}

TEST(EpisodeSummary, IsTheSimulatorsEpisodeAndReadsBackWhatItWrites) {
  Simulator sim(noiselessConfig(), fixedScenario({cylinder(0, 0.8, 0.3)}, -5, 0, 5, 0));
  sim.reset(7, 3);
  flyUntilDone(sim, 1.0, 0.0);
  const EpisodeSummary s = EpisodeSummary::of(sim);
  EXPECT_EQ(s.seed, 7u);
  EXPECT_EQ(s.episode_index, 3u);
  EXPECT_EQ(s.outcome, sim.outcome());
  EXPECT_EQ(s.steps, sim.stepCount());
  EXPECT_DOUBLE_EQ(s.episode_return, sim.episodeReturn());
  EXPECT_DOUBLE_EQ(s.path_length_m, sim.pathLength());
  EXPECT_DOUBLE_EQ(s.final_distance_m, sim.distanceToGoal());
  EXPECT_DOUBLE_EQ(s.sim_time_s, sim.simTime());
  nlohmann::json j = s.toJson();
  EXPECT_EQ(j["outcome"], outcomeName(sim.outcome()));
  EXPECT_DOUBLE_EQ(j["return"].get<double>(), sim.episodeReturn());
  j["end_stamp_s"] = 12.5;  // a writer's own field beside the schema is ignored
  const EpisodeSummary r = EpisodeSummary::fromJson(j, "log line 1");
  EXPECT_EQ(r.scenario, s.scenario);
  EXPECT_EQ(r.outcome, s.outcome);
  EXPECT_EQ(r.steps, s.steps);
  EXPECT_DOUBLE_EQ(r.episode_return, s.episode_return);
  EXPECT_DOUBLE_EQ(r.path_length_m, s.path_length_m);
  for (int i = 0; i < RewardBreakdown::kCount; ++i) {
    EXPECT_DOUBLE_EQ(r.terms_sum[i], sim.termsSum()[i]) << RewardBreakdown::name(i);
  }
}

TEST(EpisodeSummary, AMissingOrBadFieldIsNamed) {
  const nlohmann::json good = EpisodeSummary{}.toJson();
  auto field_of = [](const nlohmann::json& j) {
    try {
      EpisodeSummary::fromJson(j, "log line 4");
    } catch (const ConfigError& e) {
      return e.field();
    }
    return std::string("(accepted)");
  };
  nlohmann::json j = good;
  j.erase("path_length_m");
  EXPECT_EQ(field_of(j), "log line 4: path_length_m");
  j = good;
  j["steps"] = "many";
  EXPECT_EQ(field_of(j), "log line 4: steps");
  j = good;
  j["outcome"] = "crashed";
  EXPECT_EQ(field_of(j), "log line 4: outcome");
  j = good;
  j["terms"].erase("heading");
  EXPECT_EQ(field_of(j), "log line 4: terms: heading");
  EXPECT_EQ(field_of(good), "(accepted)");
}

}  // namespace
}  // namespace uav_fusion_nav
