// Benchmark (not a test): time of one goal-guide update (observation.guide: add the scan's
// returns to the map, plan to the goal, read the bearing) per decision, as the simulator and the
// decision nodelets run it, over episodes the feasibility oracle flies (real scans along real
// paths), on a scenario file. This is the cost the guide adds to each decision.
//
// It also prints a checksum of every update's output (FNV-1a over the distance's and bearing's
// bits): two builds that print the same one computed the same guide, bit for bit.
//
// Run: .catkin_ws/devel/lib/uav_fusion_nav/bench_goal_guide [scenario.yaml] [episodes]
#include "uav_fusion_nav/core/goal_guide.h"

#include <algorithm>
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <exception>
#include <string>
#include <vector>

#include "uav_fusion_nav/core/oracle_planner.h"
#include "uav_fusion_nav/core/simulator.h"

using namespace uav_fusion_nav;
using Clock = std::chrono::steady_clock;

int run(int argc, char** argv) {
  const std::string scenario_path =
      argc > 1 ? argv[1] : std::string(UFN_SOURCE_DIR) + "/scenarios/validation/baffles.yaml";
  const int episodes = argc > 2 ? std::stoi(argv[2]) : 50;
  SimConfig config = loadSimConfig(std::string(UFN_SOURCE_DIR) + "/config/sim.yaml");
  config.guide.enabled = true;
  Simulator sim(config, loadScenario(scenario_path));
  OraclePlanner oracle(config);
  GoalGuide guide(config.guide, config.lidar_bins);
  std::vector<double> ms;
  int guided = 0;
  uint64_t checksum = 1469598103934665603ull;  // FNV-1a offset basis
  auto mix = [&](double v) {
    uint64_t bits;
    std::memcpy(&bits, &v, sizeof bits);
    for (int b = 0; b < 8; ++b)
      checksum = (checksum ^ ((bits >> (8 * b)) & 0xff)) * 1099511628211ull;
  };
  for (int e = 0; e < episodes; ++e) {
    sim.reset(0, e);
    oracle.reset(sim.episode());
    guide.reset(sim.episode().arena);
    while (sim.outcome() == Outcome::kRunning) {
      const UavState s = sim.uavState();
      double d = 0, theta = 0;
      const auto t0 = Clock::now();
      guide.update(sim.observationBuilder().binsM().data(), s.x_m, s.y_m, s.yaw_rad,
                   sim.episode().goal_x_m, sim.episode().goal_y_m, &d, &theta);
      ms.push_back(std::chrono::duration<double, std::milli>(Clock::now() - t0).count());
      guided += guide.guided();
      mix(d);
      mix(theta);
      const VelocityCommand c = oracle.command(s);
      sim.step(c.v_mps, c.w_radps);
    }
  }
  std::sort(ms.begin(), ms.end());
  auto pct = [&](double q) { return ms[static_cast<size_t>(q * (ms.size() - 1))]; };
  std::printf("goal guide on %s: %d episodes, %zu decisions (%.1f %% on a planned path)\n",
              scenario_path.c_str(), episodes, ms.size(), 100.0 * guided / ms.size());
  std::printf("  update  p50 %.3f ms  p99 %.3f ms  max %.3f ms\n", pct(0.5), pct(0.99), ms.back());
  std::printf("  output checksum %016llx\n", static_cast<unsigned long long>(checksum));
  return 0;
}

int main(int argc, char** argv) {
  try {
    return run(argc, argv);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "bench_goal_guide: %s\n", e.what());
    return 1;
  }
}
