// Benchmark (not a test): C++ decision time of an exported model, as the nodelets run it:
// depth CNN on the 4 x 64 x 64 stack + actor on [lidar, features, state], batch 1, LibTorch.
//
// Run: .catkin_ws/devel/lib/uav_fusion_nav/bench_decision_latency models/sacp_fusion [iterations]
// [threads]
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <string>
#include <vector>

#include "uav_fusion_nav/core/rng.h"
#include "uav_fusion_nav/core/torch_model.h"

using namespace uav_fusion_nav;
using Clock = std::chrono::steady_clock;

int main(int argc, char** argv) {
  if (argc < 2) {
    std::fprintf(stderr, "usage: %s MODEL_DIR [iterations] [threads]\n", argv[0]);
    return 2;
  }
  const int iters = argc > 2 ? std::stoi(argv[2]) : 2000;
  TorchModelConfig tc;
  tc.num_threads = argc > 3 ? std::stoi(argv[3]) : 1;
  const Policy policy(ModelManifest::load(std::string(argv[1]) + "/manifest.json"), tc);
  const ModelManifest& m = policy.manifest();
  Rng rng(1);
  std::vector<float> depth(static_cast<size_t>(m.depth.frames) * m.depth.out_height *
                           m.depth.out_width);
  std::vector<float> lidar(m.lidarSize()), feats(m.feature_dim), state(5);  // all LiDAR frames
  for (float& x : depth) x = static_cast<float>(rng.uniform());
  for (float& x : lidar) x = static_cast<float>(rng.uniform());
  for (float& x : state) x = static_cast<float>(rng.uniform());
  std::vector<double> enc_ms, act_ms;
  for (int i = 0; i < iters + 50; ++i) {
    const auto t0 = Clock::now();
    if (m.usesDepth()) policy.encodeDepth(depth.data(), feats.data());
    const auto t1 = Clock::now();
    policy.act(lidar.data(), feats.data(), state.data());
    const auto t2 = Clock::now();
    if (i < 50) continue;  // warm-up
    enc_ms.push_back(std::chrono::duration<double, std::milli>(t1 - t0).count());
    act_ms.push_back(std::chrono::duration<double, std::milli>(t2 - t1).count());
  }
  auto pct = [](std::vector<double> v, double q) {
    std::sort(v.begin(), v.end());
    return v[static_cast<size_t>(q * (v.size() - 1))];
  };
  std::vector<double> total(enc_ms.size());
  for (size_t i = 0; i < total.size(); ++i) total[i] = enc_ms[i] + act_ms[i];
  std::printf("model %s (%s), %d decisions, %d LibTorch thread(s)\n", m.model_id.c_str(),
              m.sensors.c_str(), iters, tc.num_threads);
  std::printf("  depth CNN  p50 %.3f ms  p99 %.3f ms\n", pct(enc_ms, 0.5), pct(enc_ms, 0.99));
  std::printf("  actor      p50 %.3f ms  p99 %.3f ms\n", pct(act_ms, 0.5), pct(act_ms, 0.99));
  std::printf("  decision   p50 %.3f ms  p99 %.3f ms  (paper: 43 ms)\n", pct(total, 0.5),
              pct(total, 0.99));
  return 0;
}
