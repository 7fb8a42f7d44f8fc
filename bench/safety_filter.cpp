// Benchmark (not a test): the safety filter's two costs per decision, as the nodelet pays them,
// without ROS: mapping the LiDAR cloud into the OctoMap (SafetyChecker::insertCloud) and checking
// the command (SafetyChecker::check, given the scan as the nodelet gives it). The feasibility
// oracle flies the episodes (it passes obstacles as closely as a good policy does); the filter's
// applied command is what the sim gets.
//
// Run: .catkin_ws/devel/lib/uav_fusion_nav/bench_safety_filter [scenario] [episodes] [resolution_m]
//        [planar|3d] [scan|map]
//   defaults: validation/forest 20 0.1 planar scan (3d: the band mapped in 3D, safety.planar false;
//   map: check without the scan, against voxel footprints only, as before the scan was passed)
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <string>
#include <vector>

#include "uav_fusion_nav/core/oracle_planner.h"
#include "uav_fusion_nav/core/safety_checker.h"
#include "uav_fusion_nav/core/scenario.h"
#include "uav_fusion_nav/core/simulator.h"

using namespace uav_fusion_nav;
using Clock = std::chrono::steady_clock;

int main(int argc, char** argv) {
  const std::string root = UFN_SOURCE_DIR;
  const std::string scenario = argc > 1 ? argv[1] : "validation/forest";
  const int episodes = argc > 2 ? std::stoi(argv[2]) : 20;
  SimConfig cfg = loadSimConfig(root + "/config/sim.yaml");
  SafetyConfig sc;
  sc.min_clearance_m = cfg.episode.d_coll_m;
  sc.scan_margin_m = 2 * cfg.lidar.noise_std_m;  // as the nodelet
  if (argc > 3) sc.resolution_m = std::stod(argv[3]);
  if (argc > 4) sc.planar = std::string(argv[4]) != "3d";
  const bool with_scan = argc <= 5 || std::string(argv[5]) != "map";
  Simulator sim(cfg, loadScenario(root + "/scenarios/" + scenario + ".yaml"));
  SafetyChecker checker(sc, cfg.uav);
  OraclePlanner oracle(cfg);
  std::vector<float> xyz;
  std::vector<double> insert_ms, check_ms;
  int modified = 0, collisions = 0, successes = 0;
  for (int ep = 0; ep < episodes; ++ep) {
    sim.reset(0, static_cast<uint64_t>(ep));
    checker.reset();
    oracle.reset(sim.episode());
    StepResult r;
    do {
      const UavState u = sim.uavState();
      const SensorPose pose =
          sensorPose(cfg.lidar.mount, u.x_m, u.y_m, cfg.uav.altitude_m, u.yaw_rad);
      lidarToWorld(pose, sim.lidarPoints(), &xyz);
      const auto t0 = Clock::now();
      checker.insertCloud(xyz.data(), xyz.size() / 3, pose.x_m, pose.y_m, pose.z_m);
      const auto t1 = Clock::now();
      const ScanPoints scan{with_scan ? xyz.data() : nullptr, xyz.size() / 3, pose.z_m};
      const SafetyResult s = checker.check(u, cfg.uav.altitude_m, oracle.command(u), scan);
      const auto t2 = Clock::now();
      insert_ms.push_back(std::chrono::duration<double, std::milli>(t1 - t0).count());
      check_ms.push_back(std::chrono::duration<double, std::milli>(t2 - t1).count());
      modified += s.action != SafetyAction::kPassed;
      r = sim.step(s.applied.v_mps, s.applied.w_radps);
    } while (!r.terminated && !r.truncated);
    collisions += r.outcome == Outcome::kCollision;
    successes += r.outcome == Outcome::kSuccess;
  }
  auto pct = [](std::vector<double> v, double q) {
    std::sort(v.begin(), v.end());
    return v[static_cast<size_t>(q * (v.size() - 1))];
  };
  std::printf(
      "%s, %d oracle episodes, OctoMap %.3f m %s, check %s: %zu decisions, %d changed by "
      "the filter, %d successes, %d collisions\n",
      scenario.c_str(), episodes, sc.resolution_m, sc.planar ? "planar" : "3d",
      with_scan ? "with the scan" : "map only", insert_ms.size(), modified, successes, collisions);
  std::printf("  insertCloud  p50 %.3f ms  p99 %.3f ms  max %.3f ms\n", pct(insert_ms, 0.5),
              pct(insert_ms, 0.99), pct(insert_ms, 1.0));
  std::printf("  check        p50 %.3f ms  p99 %.3f ms  max %.3f ms\n", pct(check_ms, 0.5),
              pct(check_ms, 0.99), pct(check_ms, 1.0));
  return 0;
}
