#include "uav_fusion_nav/core/batch_simulator.h"

#include <cmath>
#include <stdexcept>
#include <string>

#include "uav_fusion_nav/core/config_error.h"

namespace uav_fusion_nav {

WorkerPool::WorkerPool(int threads) : workers_(std::max(1, threads)) {
  for (int w = 1; w < workers_; ++w) threads_.emplace_back(&WorkerPool::loop, this, w);
}

WorkerPool::~WorkerPool() {
  {
    std::lock_guard<std::mutex> lock(mu_);
    stop_ = true;
  }
  start_cv_.notify_all();
  for (auto& t : threads_) t.join();
}

void WorkerPool::run(int n, const std::function<void(int)>& fn) {
  if (workers_ == 1 || n <= 1) {
    for (int i = 0; i < n; ++i) fn(i);
    return;
  }
  {
    std::lock_guard<std::mutex> lock(mu_);
    fn_ = &fn;
    n_ = n;
    pending_ = workers_ - 1;
    ++generation_;
  }
  start_cv_.notify_all();
  for (int i = 0; i < n; i += workers_) fn(i);  // worker 0 is the caller
  std::unique_lock<std::mutex> lock(mu_);
  done_cv_.wait(lock, [this] { return pending_ == 0; });
}

void WorkerPool::loop(int worker) {
  int seen = 0;
  for (;;) {
    std::unique_lock<std::mutex> lock(mu_);
    start_cv_.wait(lock, [&] { return stop_ || generation_ != seen; });
    if (stop_) return;
    seen = generation_;
    const auto* fn = fn_;
    const int n = n_;
    lock.unlock();
    for (int i = worker; i < n; i += workers_) (*fn)(i);
    lock.lock();
    if (--pending_ == 0) done_cv_.notify_one();
  }
}

BatchSimulator::BatchSimulator(const SimConfig& config, const Scenario& scenario, int num_envs,
                               int num_threads)
    : pool_(num_threads) {
  requireInRange("num_envs", num_envs, 1, 4096);
  requireInRange("num_threads", num_threads, 1, 256);
  for (int i = 0; i < num_envs; ++i) sims_.push_back(std::make_unique<Simulator>(config, scenario));
  episode_index_.resize(num_envs);
}

void BatchSimulator::bind(const BatchBuffers& b) {
  const void* all[] = {b.depth,       b.lidar,     b.state,          b.reward,       b.terms,
                       b.terminated,  b.truncated, b.outcome,        b.final_depth,  b.final_lidar,
                       b.final_state, b.steps,     b.episode_return, b.episode_index};
  for (const void* p : all) {
    if (!p) throw std::invalid_argument("BatchSimulator::bind: every buffer is required");
  }
  buf_ = b;
  bound_ = true;
}

void BatchSimulator::reset(uint64_t seed) {
  if (!bound_) throw std::logic_error("BatchSimulator::reset: call bind() first");
  seed_ = seed;
  reset_ = true;
  const int n = numEnvs();
  const size_t ds = depthSize(), ls = lidarSize(), ss = stateSize();
  pool_.run(n, [&](int i) {
    episode_index_[i] = i;
    sims_[i]->reset(seed_, episode_index_[i]);
    sims_[i]->observation(buf_.depth + i * ds, buf_.lidar + i * ls, buf_.state + i * ss);
    buf_.reward[i] = 0.f;
    for (int k = 0; k < RewardBreakdown::kCount; ++k)
      buf_.terms[i * RewardBreakdown::kCount + k] = 0.f;
    buf_.terminated[i] = buf_.truncated[i] = buf_.outcome[i] = 0;
    buf_.steps[i] = 0;
    buf_.episode_return[i] = 0.f;
    buf_.episode_index[i] = episode_index_[i];
  });
}

void BatchSimulator::step(const float* actions) {
  if (!bound_ || !reset_)
    throw std::logic_error("BatchSimulator::step: call bind() and reset() first");
  const int n = numEnvs();
  for (int i = 0; i < 2 * n; ++i) {
    if (!std::isfinite(actions[i])) {
      throw std::invalid_argument("BatchSimulator::step: action of env " + std::to_string(i / 2) +
                                  " is not finite");
    }
  }
  pool_.run(n, [&](int i) { stepOne(i, actions); });
}

void BatchSimulator::stepOne(int i, const float* actions) {
  Simulator& sim = *sims_[i];
  const size_t ds = depthSize(), ls = lidarSize(), ss = stateSize();
  const StepResult r = sim.step(actions[2 * i], actions[2 * i + 1]);
  buf_.reward[i] = static_cast<float>(r.reward);
  for (int k = 0; k < RewardBreakdown::kCount; ++k) {
    buf_.terms[i * RewardBreakdown::kCount + k] = static_cast<float>(r.terms[k]);
  }
  buf_.terminated[i] = r.terminated;
  buf_.truncated[i] = r.truncated;
  buf_.outcome[i] = static_cast<uint8_t>(r.outcome);
  buf_.steps[i] = sim.stepCount();
  buf_.episode_return[i] = static_cast<float>(sim.episodeReturn());
  if (r.terminated || r.truncated) {
    sim.observation(buf_.final_depth + i * ds, buf_.final_lidar + i * ls,
                    buf_.final_state + i * ss);
    episode_index_[i] += numEnvs();
    sim.reset(seed_, episode_index_[i]);
  }
  buf_.episode_index[i] = episode_index_[i];
  sim.observation(buf_.depth + i * ds, buf_.lidar + i * ls, buf_.state + i * ss);
}

}  // namespace uav_fusion_nav
