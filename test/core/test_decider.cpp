// The one decision interface: makeDecider's policy and planners on the simulator's observation
// decide exactly as the components they wrap, the nodelets' ObservationAssembler rebuilds the
// simulator's observation from decoded messages, and the action scaling's two directions.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <memory>
#include <nlohmann/json.hpp>
#include <random>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "test_helpers.h"
#include "uav_fusion_nav/core/config_error.h"
#include "uav_fusion_nav/core/decider.h"
#include "uav_fusion_nav/core/simulator.h"
#include "uav_fusion_nav/core/yaml_reader.h"

namespace uav_fusion_nav {
namespace {

/// The state's sin(theta) entry, (sin + 1) / 2.
float normalizedSin(double theta) { return static_cast<float>(0.5 * (std::sin(theta) + 1.0)); }

using testing::box;
using testing::cylinder;
using testing::fixedScenario;
using testing::noiselessConfig;

std::string modelDir(const std::string& name) { return std::string(UFN_TEST_MODELS) + "/" + name; }

DeciderSpec plannerSpec(const std::string& kind, const SimConfig& sim) {
  DeciderSpec spec;
  spec.kind = kind;
  spec.params_source = testing::sourcePath("config/planners.yaml");
  spec.params = loadYamlFile(spec.params_source)[kind];
  spec.sim = sim;
  return spec;
}

TEST(Decider, PolicyDecidesAsThePolicyOnTheStackOrOnItsFeatures) {
  for (const std::string name : {"fusion", "lidar", "lidar_history"}) {
    DeciderSpec spec;
    spec.kind = "policy";
    spec.model_dir = modelDir(name);
    const std::unique_ptr<Decider> decider = makeDecider(spec);
    const ModelManifest m = ModelManifest::load(spec.model_dir + "/manifest.json");
    const Policy policy(m, {});
    const DeciderInfo& info = decider->info();
    EXPECT_EQ(info.kind, "policy");
    EXPECT_EQ(info.label, m.algo);
    EXPECT_EQ(info.model_id, m.model_id);
    EXPECT_EQ(info.lidarSize(), m.lidarSize()) << name;
    EXPECT_EQ(info.uses_depth, m.usesDepth()) << name;
    EXPECT_DOUBLE_EQ(info.decision_period_s, m.decision_period_s);

    nlohmann::json ref;
    std::ifstream(spec.model_dir + "/reference.json") >> ref;
    const auto lidar = ref["lidar"].get<std::vector<float>>();
    const auto depth = ref["depth"].get<std::vector<float>>();
    const auto feats = ref["depth_features"].get<std::vector<float>>();
    const auto state = ref["state"].get<std::vector<float>>();
    std::vector<float> encoded(m.feature_dim, 0.f);
    if (m.usesDepth()) policy.encodeDepth(depth.data(), encoded.data());
    // the stack (in-process: the decider runs the CNN) and the features (the nodelet's input)
    Observation obs;
    obs.lidar = lidar.data();
    obs.state = state.data();
    obs.depth = depth.data();
    const VelocityCommand from_stack = decider->decide(obs);
    const VelocityCommand want_stack = policy.act(lidar.data(), encoded.data(), state.data());
    EXPECT_EQ(from_stack.v_mps, want_stack.v_mps) << name;
    EXPECT_EQ(from_stack.w_radps, want_stack.w_radps) << name;
    obs.depth_features = feats.data();
    const VelocityCommand from_feats = decider->decide(obs);
    const VelocityCommand want_feats = policy.act(lidar.data(), feats.data(), state.data());
    EXPECT_EQ(from_feats.v_mps, want_feats.v_mps) << name;
    EXPECT_EQ(from_feats.w_radps, want_feats.w_radps) << name;
    const auto action = ref["action"].get<std::vector<float>>();  // what Python computed
    EXPECT_NEAR(from_feats.v_mps, action[0] * m.state.v_max_mps, 1e-5) << name;
    EXPECT_NEAR(from_feats.w_radps, action[1] * m.state.w_max_radps, 1e-5) << name;

    obs.depth = obs.depth_features = nullptr;
    if (m.usesDepth()) {
      EXPECT_THROW(decider->decide(obs), std::invalid_argument) << name;
    } else {
      EXPECT_NO_THROW(decider->decide(obs)) << name;  // a LiDAR-only model needs no depth
    }
    obs.state = nullptr;
    EXPECT_THROW(decider->decide(obs), std::invalid_argument) << name;
  }
}

/// A fusion model's LiDAR branch ahead of the depth features (prepareLidar, as the decision
/// nodelet runs it when the scan comes): the same command bit for bit, reused only for the input
/// it was run on; a model saved without the split (exports from before it) and a LiDAR-only one
/// decide on act() alone.
TEST(Decider, PolicyRunsTheLidarBranchAheadWithTheSameCommand) {
  for (const auto& [name, splits] :
       {std::pair{"fusion", true}, std::pair{"lidar_history", true},
        std::pair{"fusion_unsplit", false}, std::pair{"lidar", false}}) {
    SCOPED_TRACE(name);
    DeciderSpec spec;
    spec.kind = "policy";
    spec.model_dir = modelDir(name);
    const ModelManifest m = ModelManifest::load(spec.model_dir + "/manifest.json");
    spec.policy = std::make_shared<const Policy>(m, TorchModelConfig{});
    const std::unique_ptr<Decider> decider = makeDecider(spec);
    ASSERT_EQ(spec.policy->splitsLidar(), splits);
    std::mt19937 rng(5);
    std::uniform_real_distribution<float> u(0.f, 1.f);
    std::normal_distribution<float> n(0.f, 1.f);
    std::vector<float> lidar(m.lidarSize()), other(m.lidarSize()), feats(m.feature_dim),
        state(m.state.size()), lidar_feats(m.feature_dim);
    for (int trial = 0; trial < 20; ++trial) {
      for (auto& x : lidar) x = u(rng);
      other = lidar;
      other[trial % other.size()] *= 0.5f;  // one bin apart
      for (auto& x : feats) x = n(rng);
      for (auto& x : state) x = u(rng);
      const VelocityCommand want = spec.policy->act(lidar.data(), feats.data(), state.data());
      if (splits) {  // the two halves are act()
        spec.policy->encodeLidar(lidar.data(), lidar_feats.data());
        const VelocityCommand c =
            spec.policy->actOnLidarFeatures(lidar_feats.data(), feats.data(), state.data());
        ASSERT_EQ(c.v_mps, want.v_mps);
        ASSERT_EQ(c.w_radps, want.w_radps);
      } else {
        EXPECT_THROW(spec.policy->encodeLidar(lidar.data(), lidar_feats.data()), std::logic_error);
      }
      Observation obs;
      obs.lidar = lidar.data();
      obs.depth_features = feats.data();
      obs.state = state.data();
      // prepared on this input: reused; on another: thrown away; none: act()
      for (const float* prepared : {lidar.data(), other.data(), static_cast<float*>(nullptr)}) {
        if (prepared) {
          EXPECT_EQ(decider->prepareLidar(prepared), splits);
        }
        const VelocityCommand c = decider->decide(obs);
        EXPECT_EQ(decider->usedPreparedLidar(), splits && prepared == lidar.data());
        ASSERT_EQ(c.v_mps, want.v_mps);
        ASSERT_EQ(c.w_radps, want.w_radps);
      }
      decider->decide(obs);  // a preparation serves one decision only
      EXPECT_FALSE(decider->usedPreparedLidar());
    }
  }
}

TEST(Decider, PlannersDecideAsThePlannerOnTheNewestScan) {
  SimConfig sim = noiselessConfig();
  sim.lidar_frames = 3;
  const int bins = sim.lidar_bins.num_bins;
  std::mt19937 gen(4);
  std::uniform_real_distribution<float> unit(0.05f, 1.f);
  for (const std::string kind : {"apf", "dwa"}) {
    const std::unique_ptr<Decider> decider = makeDecider(plannerSpec(kind, sim));
    EXPECT_EQ(decider->info().kind, kind);
    EXPECT_EQ(decider->info().label, kind);
    EXPECT_EQ(decider->info().lidarSize(), 3 * bins);
    EXPECT_FALSE(decider->info().uses_depth);
    const DeciderSpec spec = plannerSpec(kind, sim);
    const std::unique_ptr<Planner> planner = makePlanner(kind, spec.params, "x", sim.uav);
    std::vector<float> ranges(bins);
    int differ = 0;
    for (int trial = 0; trial < 50; ++trial) {
      std::vector<float> lidar(3 * bins), state(kMotionStateSize);
      for (float& x : lidar) x = unit(gen);
      for (float& x : state) x = unit(gen);
      Observation obs;
      obs.lidar = lidar.data();
      obs.state = state.data();
      const VelocityCommand got = decider->decide(obs);
      const VelocityCommand want = planner->plan(
          plannerInputFromObservation(lidar.data() + 2 * bins, state.data(), sim.lidar_bins,
                                      sim.stateNormalization(), ranges.data()));
      EXPECT_EQ(got.v_mps, want.v_mps) << kind << " " << trial;
      EXPECT_EQ(got.w_radps, want.w_radps) << kind << " " << trial;
      const VelocityCommand oldest = planner->plan(plannerInputFromObservation(
          lidar.data(), state.data(), sim.lidar_bins, sim.stateNormalization(), ranges.data()));
      differ += oldest.v_mps != want.v_mps || oldest.w_radps != want.w_radps;
    }
    EXPECT_GT(differ, 0) << kind << ": the scans never mattered";
  }
}

TEST(Decider, FactoryRefusesUnknownKindsAndNamesBadParameters) {
  DeciderSpec spec;
  spec.kind = "rrt";
  EXPECT_THROW(makeDecider(spec), std::invalid_argument);
  spec = plannerSpec("dwa", noiselessConfig());
  spec.params = YAML::Load("{v_samples: 1}");
  try {
    makeDecider(spec);
    FAIL() << "accepted v_samples 1";
  } catch (const ConfigError& e) {
    EXPECT_EQ(e.field(), "v_samples");
  }
  spec = DeciderSpec();
  spec.kind = "policy";
  spec.model_dir = "/nonexistent";
  EXPECT_THROW(makeDecider(spec), ConfigError);
}

/// The nodelets' path (scan in metres, goal, pose and speeds) gives the simulator's observation
/// bit for bit, LiDAR history, track memory and goal guide included, once restarted where the
/// simulator resets (with the episode's arena as the geofence); and so it does with the guide's
/// update done ahead (prepareGuide, as the decision nodelet does while the depth CNN runs), of
/// the same inputs or of another goal (the goal changed before the decision).
TEST(ObservationAssembler, RebuildsTheSimulatorsObservationFromDecodedInputs) {
  enum Prepared { kNone, kSameInputs, kAnotherGoal };
  for (const auto& [guide, prepared] :
       {std::pair{false, kNone}, std::pair{true, kNone}, std::pair{true, kSameInputs},
        std::pair{true, kAnotherGoal}}) {
    SCOPED_TRACE(std::string(guide ? "guide" : "no guide") + ", prepared " +
                 std::to_string(prepared));
    SimConfig c = noiselessConfig();
    c.lidar_frames = 3;
    c.track_lags = {1, 3, 8};
    c.guide.enabled = guide;
    // A wall with an opening ahead, so that the guide's path bends (and a pole before it).
    Simulator sim(c, fixedScenario({cylinder(-4.0, -2.5, 0.3), box(0.0, -2.5, 0.3, 8.0, 0.0),
                                    box(0.0, 6.0, 0.3, 2.0, 0.0)},
                                   -6, 0, 6, 0));
    DeciderInfo info = makeDecider(plannerSpec("apf", c))->info();
    info.state = c.stateNormalization();  // a model's manifest carries the guide
    ObservationAssembler assembler(info);
    EXPECT_TRUE(assembler.needsScan());
    std::vector<float> lidar(c.lidarSize()), state(c.stateSize());
    ASSERT_EQ(c.stateSize(), 11);
    int checked = 0, bent = 0;
    for (int episode = 0; episode < 2; ++episode) {
      sim.reset(1, episode);
      assembler.restart(sim.episode().arena);
      for (int step = 0; step < 14 && sim.outcome() == Outcome::kRunning; ++step) {
        sim.observation(nullptr, lidar.data(), state.data());
        const UavState u = sim.uavState();
        const double goal_offset_m = prepared == kAnotherGoal ? 3.0 : 0.0;
        if (prepared != kNone) {
          assembler.prepareGuide(sim.observationBuilder().binsM().data(),
                                 sim.episode().goal_x_m + goal_offset_m,
                                 sim.episode().goal_y_m - goal_offset_m, u.x_m, u.y_m, u.yaw_rad);
        }
        const Observation obs = assembler.assemble(sim.observationBuilder().binsM().data(), nullptr,
                                                   sim.episode().goal_x_m, sim.episode().goal_y_m,
                                                   u.v_mps, u.w_radps, u.x_m, u.y_m, u.yaw_rad);
        ASSERT_EQ(assembler.usedPreparedGuide(), prepared == kSameInputs) << step;
        for (int i = 0; i < c.lidarSize(); ++i) ASSERT_EQ(obs.lidar[i], lidar[i]) << step << i;
        for (int i = 0; i < c.stateSize(); ++i) ASSERT_EQ(obs.state[i], state[i]) << step << i;
        double d = 0, theta = 0;
        goalGeometry(u.x_m, u.y_m, u.yaw_rad, sim.episode().goal_x_m, sim.episode().goal_y_m, &d,
                     &theta);
        bent += std::abs(obs.state[1] - normalizedSin(theta)) > 0.05f;
        sim.step(0.6, 0.5 * std::sin(step));  // turn, so that the scans differ
        ++checked;
      }
    }
    EXPECT_GE(checked, 20);
    // The guide's bearing leaves the straight line's on most decisions; without it, never.
    if (guide) {
      EXPECT_GE(bent, checked / 2) << "the goal guide did not bend the bearing";
    } else {
      EXPECT_EQ(bent, 0);
    }
  }
}

/// previewLidar() is the LiDAR input of the next assemble() of the same scan, and leaves the
/// history as it was (three frames: the preview's scan is the newest of the next input).
TEST(ObservationAssembler, PreviewsTheNextLidarInputWithoutChangingTheHistory) {
  SimConfig c = noiselessConfig();
  c.lidar_frames = 3;
  const DeciderInfo info = makeDecider(plannerSpec("apf", c))->info();
  ObservationAssembler previewed(info), plain(info);
  std::mt19937 rng(9);
  std::uniform_real_distribution<float> u(0.2f, 12.f);
  std::vector<float> bins(c.lidar_bins.num_bins), decoy(bins.size());
  for (int step = 0; step < 6; ++step) {
    for (auto& x : bins) x = u(rng);
    for (auto& x : decoy) x = u(rng);
    previewed.previewLidar(decoy.data());  // a scan that never reaches assemble()
    const float* preview = previewed.previewLidar(bins.data());
    const std::vector<float> seen(preview, preview + info.lidarSize());
    const Observation a = previewed.assemble(bins.data(), nullptr, 5, 0, 0.5, 0, 0, 0, 0);
    const Observation b = plain.assemble(bins.data(), nullptr, 5, 0, 0.5, 0, 0, 0, 0);
    for (int i = 0; i < info.lidarSize(); ++i) {
      ASSERT_EQ(seen[i], a.lidar[i]) << step << " " << i;
      ASSERT_EQ(a.lidar[i], b.lidar[i]) << step << " " << i;
    }
  }
}

TEST(ActionScaling, ClampsAndInvertsWithinTheLimits) {
  const StateNormalization n{30.0, 1.5, 0.8, {}, 0.6, {}};
  const VelocityCommand c = actionToCommand(n, 0.5, -2.0);
  EXPECT_DOUBLE_EQ(c.v_mps, 0.75);
  EXPECT_DOUBLE_EQ(c.w_radps, -0.8);  // clamped to -1
  float a[2];
  commandToAction(n, c, a);
  EXPECT_FLOAT_EQ(a[0], 0.5f);
  EXPECT_FLOAT_EQ(a[1], -1.f);
}

}  // namespace
}  // namespace uav_fusion_nav
