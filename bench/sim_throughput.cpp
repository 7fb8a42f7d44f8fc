// Benchmark (not a test): decision steps per second of the core simulator with the full
// observation (4 x 64 x 64 depth stack, 128 LiDAR bins, state), for one env and for a batch of N
// envs on 1 and 2 threads, and the split of time per stage.
//
// Run: .catkin_ws/devel/lib/uav_fusion_nav/bench_sim_throughput [scenario.yaml] [decisions]
#include <chrono>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "uav_fusion_nav/core/batch_simulator.h"
#include "uav_fusion_nav/core/simulator.h"

using namespace uav_fusion_nav;
using Clock = std::chrono::steady_clock;

namespace {

/// A steering pattern that keeps episodes of a few dozen decisions going.
void action(long k, int env, float* a) {
  a[0] = 1.0f;
  a[1] = static_cast<float>(0.6 * std::sin(0.15 * k + env));
}

double singleEnv(const SimConfig& c, const Scenario& s, long decisions) {
  Simulator sim(c, s);
  sim.reset(0, 0);
  uint64_t index = 0;
  sim.clearStageTimes();
  const auto t0 = Clock::now();
  for (long k = 0; k < decisions; ++k) {
    float a[2];
    action(k, 0, a);
    sim.step(a[0], a[1]);
    if (sim.outcome() != Outcome::kRunning) sim.reset(0, ++index);
  }
  const double wall = std::chrono::duration<double>(Clock::now() - t0).count();
  const StageTimes& t = sim.stageTimes();
  const double per = 1e6 / t.decisions;
  std::printf("single env: %ld decisions in %.2f s = %.0f decisions/s (%lu episodes)\n", decisions,
              wall, decisions / wall, static_cast<unsigned long>(index + 1));
  std::printf(
      "  per decision (us): physics %.1f | lidar render %.1f | lidar bins %.1f | depth render "
      "%.1f | depth preprocess %.1f | episode+reward %.1f | resets and rest %.1f\n",
      t.physics_s * per, t.lidar_render_s * per, t.lidar_bins_s * per, t.depth_render_s * per,
      t.depth_preprocess_s * per, t.episode_s * per,
      (wall - t.physics_s - t.lidar_render_s - t.lidar_bins_s - t.depth_render_s -
       t.depth_preprocess_s - t.episode_s) *
          per);
  return decisions / wall;
}

double batch(const SimConfig& c, const Scenario& s, int n, int threads, long decisions) {
  BatchSimulator b(c, s, n, threads);
  const size_t ds = b.depthSize(), ls = b.lidarSize();
  std::vector<float> depth(n * ds), lidar(n * ls), state(n * 5), reward(n), terms(n * 9),
      fdepth(n * ds), flidar(n * ls), fstate(n * 5), ret(n), actions(2 * n);
  std::vector<uint8_t> term(n), trunc(n), outc(n);
  std::vector<int32_t> steps(n);
  std::vector<uint64_t> idx(n);
  b.bind({depth.data(), lidar.data(), state.data(), reward.data(), terms.data(), term.data(),
          trunc.data(), outc.data(), fdepth.data(), flidar.data(), fstate.data(), steps.data(),
          ret.data(), idx.data()});
  b.reset(0);
  const long rounds = decisions / n;
  const auto t0 = Clock::now();
  for (long k = 0; k < rounds; ++k) {
    for (int i = 0; i < n; ++i) action(k, i, &actions[2 * i]);
    b.step(actions.data());
  }
  const double wall = std::chrono::duration<double>(Clock::now() - t0).count();
  const double rate = rounds * n / wall;
  std::printf("batch N=%d, %d thread(s): %.0f decisions/s\n", n, threads, rate);
  return rate;
}

}  // namespace

int main(int argc, char** argv) {
  const std::string root = UFN_SOURCE_DIR;
  const std::string scenario = argc > 1 ? argv[1] : root + "/scenarios/training.yaml";
  const long decisions = argc > 2 ? std::stol(argv[2]) : 20000;
  const SimConfig c = loadSimConfig(root + "/config/sim.yaml");
  const Scenario s = loadScenario(scenario);
  std::printf("sim throughput, scenario %s, config/sim.yaml (LiDAR %d x %d rays, camera %d x %d)\n",
              s.name.c_str(), c.lidar.columns(), c.lidar.rings, c.camera.width, c.camera.height);
  singleEnv(c, s, decisions);
  batch(c, s, 8, 1, decisions);
  batch(c, s, 8, 2, decisions);
  batch(c, s, 16, 2, decisions);
  return 0;
}
