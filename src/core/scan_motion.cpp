#include "uav_fusion_nav/core/scan_motion.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "uav_fusion_nav/core/config_error.h"

namespace uav_fusion_nav {

void ScanMotionConfig::validate() const {
  validateFields(kScanMotionFields, *this, "safety.motion.");
  if (min_speed_mps >= max_speed_mps)
    throw ConfigError("safety.motion.min_speed_mps", "must be below safety.motion.max_speed_mps (" +
                                                         std::to_string(max_speed_mps) + ")");
}

ScanMotion::ScanMotion(const ScanMotionConfig& config) : config_(config) {
  config_.validate();
  prev_.reserve(1024);
  cur_.reserve(1024);
  vxy_.reserve(2 * 16384);
  keys_.reserve(16384);
  label_.reserve(16384);
  stack_.reserve(16384);
}

void ScanMotion::reset() {
  prev_.clear();
  has_prev_ = false;
  moving_ = 0;
}

namespace {
constexpr int kCellBias = 1 << 15;  // cell indices as 16-bit unsigned: +-32768 cells
uint32_t cellKey(int ix, int iy) {
  return (static_cast<uint32_t>(ix + kCellBias) << 16) | static_cast<uint32_t>(iy + kCellBias);
}
}  // namespace

void ScanMotion::update(const float* xyz, size_t n, double origin_z_m, double band_m,
                        double stamp_s) {
  vxy_.assign(2 * n, 0.0f);
  cur_.clear();
  moving_ = 0;
  if (!config_.enabled) return;
  // The points a constant-altitude flight can meet, keyed by grid cell (sorted: a cell's points
  // are one run, and a neighbour cell is found by binary search).
  keys_.clear();
  const double inv = 1.0 / config_.cell_m;
  for (size_t i = 0; i < n; ++i) {
    const float x = xyz[3 * i], y = xyz[3 * i + 1], z = xyz[3 * i + 2];
    if (!std::isfinite(x) || !std::isfinite(y) || !std::isfinite(z)) continue;
    if (std::abs(z - origin_z_m) > band_m) continue;
    const double fx = std::floor(x * inv), fy = std::floor(y * inv);
    if (std::abs(fx) >= kCellBias - 1 || std::abs(fy) >= kCellBias - 1) continue;
    keys_.push_back(
        static_cast<uint64_t>(cellKey(static_cast<int>(fx), static_cast<int>(fy))) << 32 | i);
  }
  std::sort(keys_.begin(), keys_.end());
  // Connected cells (8-neighbourhood) by depth-first search over the sorted runs.
  label_.assign(keys_.size(), -1);
  auto runOf = [&](uint32_t cell) -> size_t {  // first entry of the cell's run, or size()
    const auto it = std::lower_bound(keys_.begin(), keys_.end(), static_cast<uint64_t>(cell) << 32);
    return it != keys_.end() && (*it >> 32) == cell ? static_cast<size_t>(it - keys_.begin())
                                                    : keys_.size();
  };
  for (size_t s = 0; s < keys_.size(); ++s) {
    if (label_[s] >= 0) continue;
    const int id = static_cast<int>(cur_.size());
    double sx = 0, sy = 0, x0 = 1e300, x1 = -1e300, y0 = 1e300, y1 = -1e300;
    size_t count = 0;
    stack_.clear();
    stack_.push_back(static_cast<uint32_t>(s));
    label_[s] = id;
    while (!stack_.empty()) {
      const size_t r = stack_.back();
      stack_.pop_back();
      const uint32_t cell = static_cast<uint32_t>(keys_[r] >> 32);
      // The whole run of this cell.
      for (size_t k = r; k < keys_.size() && (keys_[k] >> 32) == cell; ++k) {
        label_[k] = id;
        const size_t i = keys_[k] & 0xffffffffu;
        const double x = xyz[3 * i], y = xyz[3 * i + 1];
        sx += x;
        sy += y;
        x0 = std::min(x0, x), x1 = std::max(x1, x), y0 = std::min(y0, y), y1 = std::max(y1, y);
        ++count;
      }
      const int ix = static_cast<int>(cell >> 16) - kCellBias;
      const int iy = static_cast<int>(cell & 0xffffu) - kCellBias;
      for (int dx = -1; dx <= 1; ++dx) {
        for (int dy = -1; dy <= 1; ++dy) {
          if (dx == 0 && dy == 0) continue;
          const size_t q = runOf(cellKey(ix + dx, iy + dy));
          if (q < keys_.size() && label_[q] < 0) {
            label_[q] = id;
            stack_.push_back(static_cast<uint32_t>(q));
          }
        }
      }
    }
    cur_.push_back({sx / count, sy / count, 0.0, 0.0, std::hypot(x1 - x0, y1 - y0), 0});
  }
  // Each cluster's velocity: from the nearest cluster of the previous scan within the gate.
  const double dt = stamp_s - prev_stamp_s_;
  if (has_prev_ && dt > 0.0 && dt <= config_.max_gap_s) {
    const double gate = config_.max_speed_mps * dt + config_.cell_m;
    for (Cluster& c : cur_) {
      const Cluster* best = nullptr;
      double best_d = gate;
      for (const Cluster& p : prev_) {
        const double d = std::hypot(c.cx - p.cx, c.cy - p.cy);
        if (d < best_d) best_d = d, best = &p;
      }
      if (!best) continue;
      const double mx = (c.cx - best->cx) / dt, my = (c.cy - best->cy) / dt;
      const double a = best->hits > 0 ? config_.smoothing : 1.0;
      c.vx = a * mx + (1.0 - a) * best->vx;
      c.vy = a * my + (1.0 - a) * best->vy;
      c.hits = best->hits + 1;
    }
  }
  // Moving clusters' velocities onto their points.
  for (size_t k = 0; k < keys_.size(); ++k) {
    const Cluster& c = cur_[static_cast<size_t>(label_[k])];
    if (c.hits == 0 || c.extent > config_.max_extent_m ||
        std::hypot(c.vx, c.vy) < config_.min_speed_mps)
      continue;
    const size_t i = keys_[k] & 0xffffffffu;
    vxy_[2 * i] = static_cast<float>(c.vx);
    vxy_[2 * i + 1] = static_cast<float>(c.vy);
  }
  for (const Cluster& c : cur_) {
    moving_ += c.hits > 0 && c.extent <= config_.max_extent_m &&
               std::hypot(c.vx, c.vy) >= config_.min_speed_mps;
  }
  std::swap(prev_, cur_);
  prev_stamp_s_ = stamp_s;
  has_prev_ = true;
}

}  // namespace uav_fusion_nav
