// Benchmark (not a test): C++ decision time of an exported model through the core Decider, as
// the nodelets and the harness's timing run it: the policy on the depth features (the nodelet's
// input, the depth_encoder nodelet having run the CNN) and on the 4 x 64 x 64 depth stack (CNN +
// actor, the in-process observation), batch 1, LibTorch. The CNN's share is their difference.
//
// Run: .catkin_ws/devel/lib/uav_fusion_nav/bench_decision_latency models/sacp_fusion [iterations]
// [threads]
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <exception>
#include <memory>
#include <string>
#include <vector>

#include "uav_fusion_nav/core/decider.h"
#include "uav_fusion_nav/core/rng.h"

using namespace uav_fusion_nav;
using Clock = std::chrono::steady_clock;

int run(int argc, char** argv) {
  const int iters = argc > 2 ? std::stoi(argv[2]) : 2000;
  DeciderSpec spec;
  spec.kind = "policy";
  spec.model_dir = argv[1];
  spec.torch.num_threads = argc > 3 ? std::stoi(argv[3]) : 1;
  const std::unique_ptr<Decider> decider = makeDecider(spec);
  const DeciderInfo& info = decider->info();
  Rng rng(1);
  std::vector<float> depth(info.depthSize()), lidar(info.lidarSize());  // all LiDAR frames
  std::vector<float> feats(info.feature_dim), state(info.state.size());
  for (float& x : depth) x = static_cast<float>(rng.uniform());
  for (float& x : lidar) x = static_cast<float>(rng.uniform());
  for (float& x : feats) x = static_cast<float>(rng.uniform());
  for (float& x : state) x = static_cast<float>(rng.uniform());
  Observation on_features, on_stack;
  on_features.lidar = on_stack.lidar = lidar.data();
  on_features.state = on_stack.state = state.data();
  on_features.depth_features = feats.data();
  on_stack.depth = depth.data();
  std::vector<double> act_ms, total_ms;
  for (int i = 0; i < iters + 50; ++i) {
    const auto t0 = Clock::now();
    decider->decide(on_features);
    const auto t1 = Clock::now();
    decider->decide(on_stack);
    const auto t2 = Clock::now();
    if (i < 50) continue;  // warm-up
    act_ms.push_back(std::chrono::duration<double, std::milli>(t1 - t0).count());
    total_ms.push_back(std::chrono::duration<double, std::milli>(t2 - t1).count());
  }
  auto pct = [](std::vector<double> v, double q) {
    std::sort(v.begin(), v.end());
    return v[static_cast<size_t>(q * (v.size() - 1))];
  };
  std::printf("%s, %d decisions, %d LibTorch thread(s)\n", decider->describe().c_str(), iters,
              spec.torch.num_threads);
  std::printf("  on features (actor)         p50 %.3f ms  p99 %.3f ms\n", pct(act_ms, 0.5),
              pct(act_ms, 0.99));
  if (info.uses_depth) {
    std::printf("  on the stack (CNN + actor)  p50 %.3f ms  p99 %.3f ms  (paper: 43 ms)\n",
                pct(total_ms, 0.5), pct(total_ms, 0.99));
  }
  return 0;
}

int main(int argc, char** argv) {
  if (argc < 2 || argv[1][0] == '-') {
    std::fprintf(stderr, "usage: %s MODEL_DIR [iterations] [threads]\n", argv[0]);
    return 2;
  }
  try {
    return run(argc, argv);
  } catch (const std::exception& e) {  // a bad model directory or argument: say so, no abort
    std::fprintf(stderr, "%s: %s\nusage: %s MODEL_DIR [iterations] [threads]\n", argv[0], e.what(),
                 argv[0]);
    return 2;
  }
}
