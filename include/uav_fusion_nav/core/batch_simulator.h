// N simulators stepped together, writing into caller-owned arrays (numpy arrays from the Python
// bindings, without copies). Finished episodes reset automatically: the arrays then hold the new
// episode's first observation and the final observation goes to the final_* arrays.
#pragma once

#include <condition_variable>
#include <cstdint>
#include <functional>
#include <memory>
#include <mutex>
#include <thread>
#include <vector>

#include "uav_fusion_nav/core/simulator.h"

namespace uav_fusion_nav {

/// Caller-owned output arrays, C-contiguous, first dimension num_envs. All are required.
struct BatchBuffers {
  float* depth = nullptr;             //!< [N, frames, H, W]
  float* lidar = nullptr;             //!< [N, lidar_frames x bins], oldest scan first
  float* state = nullptr;             //!< [N, state size] (5 + 2 per track lag)
  float* reward = nullptr;            //!< [N]
  float* terms = nullptr;             //!< [N, 9] reward terms of the step (RewardBreakdown order)
  uint8_t* terminated = nullptr;      //!< [N] success, collision or out of bounds
  uint8_t* truncated = nullptr;       //!< [N] timeout
  uint8_t* outcome = nullptr;         //!< [N] Outcome of the step (0 while running)
  float* final_depth = nullptr;       //!< [N, frames, H, W] last observation of a finished episode
  float* final_lidar = nullptr;       //!< [N, lidar_frames x bins]
  float* final_state = nullptr;       //!< [N, state size]
  int32_t* steps = nullptr;           //!< [N] decisions of the (finished or running) episode
  float* episode_return = nullptr;    //!< [N] return of the (finished or running) episode
  uint64_t* episode_index = nullptr;  //!< [N] index of the episode now running
};

/// Runs fn(i) for i in [0, n) on a fixed set of worker threads (the caller's thread included).
class WorkerPool {
 public:
  explicit WorkerPool(int threads);
  ~WorkerPool();
  void run(int n, const std::function<void(int)>& fn);

 private:
  void loop(int worker);
  std::vector<std::thread> threads_;
  std::mutex mu_;
  std::condition_variable start_cv_, done_cv_;
  const std::function<void(int)>* fn_ = nullptr;
  int n_ = 0, generation_ = 0, pending_ = 0, workers_ = 1;
  bool stop_ = false;
};

class BatchSimulator {
 public:
  /// Env i runs episodes i, i + N, i + 2N, ... of `seed`, so a batch run is reproducible.
  BatchSimulator(const SimConfig& config, const Scenario& scenario, int num_envs,
                 int num_threads = 1);

  void bind(const BatchBuffers& buffers);
  /// Resets every env to its first episode of `seed` and writes the observations.
  void reset(uint64_t seed);
  /// actions: [N, 2] (v m/s, w rad/s). NaN/Inf actions throw before any env moves.
  void step(const float* actions);

  int numEnvs() const { return static_cast<int>(sims_.size()); }
  Simulator& env(int i) { return *sims_[i]; }
  size_t depthSize() const { return sims_[0]->observationBuilder().depthSize(); }
  int lidarSize() const { return sims_[0]->observationBuilder().lidarSize(); }
  int stateSize() const { return sims_[0]->observationBuilder().stateSize(); }

 private:
  void stepOne(int i, const float* actions);
  std::vector<std::unique_ptr<Simulator>> sims_;
  std::vector<uint64_t> episode_index_;
  uint64_t seed_ = 0;
  BatchBuffers buf_;
  bool bound_ = false, reset_ = false;
  WorkerPool pool_;
};

}  // namespace uav_fusion_nav
