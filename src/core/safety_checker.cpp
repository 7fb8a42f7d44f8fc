#include "uav_fusion_nav/core/safety_checker.h"

#include <octomap/OcTree.h>

#include <algorithm>
#include <cmath>
#include <limits>

#include "uav_fusion_nav/core/config_error.h"

namespace uav_fusion_nav {

void SafetyConfig::validate() const {
  validateFields(kSafetyFields, *this, "safety.");
  if (speed_scales.empty())
    throw ConfigError("safety.speed_scales", "at least one scale is needed");
  for (double s : speed_scales) requireInRange("safety.speed_scales", s, 0.0, 1.0);
  if (yaw_offsets_radps.empty())
    throw ConfigError("safety.yaw_offsets_radps", "at least one offset is needed");
  for (double w : yaw_offsets_radps) requireInRange("safety.yaw_offsets_radps", w, -10.0, 10.0);
}

SafetyChecker::SafetyChecker(const SafetyConfig& config, const UavConfig& uav)
    : config_(config), uav_(uav) {
  config_.validate();
  uav_.validate();
  tree_ = newTree();
  spare_ = newTree();
  // A rollout never flies faster than v_max: held for the horizon, then at most v_max / a_max of
  // braking (one physics step of slack for the discretisation).
  const double travel =
      uav_.v_max_mps * (config_.horizon_s + uav_.v_max_mps / uav_.accel_max_mps2 + 2 * uav_.dt_s);
  reach_m_ = travel + requiredClearance() + config_.resolution_m;
  rollout_s_ = config_.horizon_s + uav_.v_max_mps / uav_.accel_max_mps2 + 2 * uav_.dt_s;
  // Keys of x - reach and x + reach differ by at most ceil(2 reach / resolution) (+1 of rounding).
  window_ = static_cast<int>(std::ceil(2 * reach_m_ / config_.resolution_m)) + 2;
  col_of_.assign(static_cast<size_t>(window_) * window_, 0);
  near_.reserve(8192);
  cols_.reserve(8192);
  pts_.reserve(16384);  // a VLP-16 scan at 0.4 deg has 14,400 points
  scan_.reserve(16384);
  scan_col_.reserve(16384);
  movers_.reserve(16384);
}

SafetyChecker::~SafetyChecker() = default;

std::unique_ptr<octomap::OcTree> SafetyChecker::newTree() const {
  auto tree = std::make_unique<octomap::OcTree>(config_.resolution_m);
  tree->setProbHit(config_.prob_hit);
  tree->setProbMiss(config_.prob_miss);
  tree->setClampingThresMin(config_.clamping_min);
  tree->setClampingThresMax(config_.clamping_max);
  return tree;
}

bool SafetyChecker::mappedZ(float x, float y, double oz, float* z) const {
  if (!std::isfinite(x) || !std::isfinite(y) || !std::isfinite(*z)) return false;
  if (std::abs(*z - oz) > config_.band_m)
    return false;  // only what a constant-altitude flight can hit
  if (config_.planar) *z = static_cast<float>(oz);
  return true;
}

void SafetyChecker::insertCloud(const float* xyz, size_t n, double ox, double oy, double oz,
                                const float* vxy) {
  octomap::Pointcloud cloud;
  cloud.reserve(n);
  for (size_t i = 0; i < n; ++i) {
    if (vxy && (vxy[2 * i] != 0.0f || vxy[2 * i + 1] != 0.0f)) continue;
    const float x = xyz[3 * i], y = xyz[3 * i + 1];
    float z = xyz[3 * i + 2];
    if (mappedZ(x, y, oz, &z)) cloud.push_back(x, y, z);
  }
  // lazy_eval: inner nodes are not refreshed per voxel (the clearance query reads leaves only)
  tree_->insertPointCloud(cloud, octomap::point3d(ox, oy, oz), config_.max_range_m, true, true);
}

void SafetyChecker::reset() {
  // Deleting a map's nodes takes about a millisecond, and a new OcTree allocates and zeroes a
  // 600 kB ray buffer: the spare map, emptied after the last reset, takes over; the old one is
  // emptied by releaseRetired().
  std::swap(tree_, spare_);
  tree_->clear();  // nothing to delete unless releaseRetired() was not called since
  spare_dirty_ = true;
}

void SafetyChecker::releaseRetired() {
  if (!spare_dirty_) return;
  spare_->clear();
  spare_dirty_ = false;
}

double SafetyChecker::requiredClearance() const {
  return std::max(config_.min_clearance_m, uav_.radius_m) + config_.margin_m;
}

size_t SafetyChecker::occupiedVoxels() const {
  size_t n = 0;
  for (auto it = tree_->begin_leafs(); it != tree_->end_leafs(); ++it)
    n += tree_->isNodeOccupied(*it);
  return n;
}

void SafetyChecker::gatherNear(double x, double y, double altitude_m,
                               const ScanPoints& scan) const {
  near_.clear();
  pts_.clear();
  scan_.clear();
  scan_col_.clear();
  cols_.clear();
  movers_.clear();
  const double res = config_.resolution_m, h = 0.5 * res;
  const octomap::key_type kx0 = tree_->coordToKey(x - reach_m_);
  const octomap::key_type ky0 = tree_->coordToKey(y - reach_m_);
  auto column = [&](octomap::key_type kx, octomap::key_type ky) -> int {
    const int i = static_cast<int>(kx) - kx0, j = static_cast<int>(ky) - ky0;
    return i >= 0 && j >= 0 && i < window_ && j < window_ ? i * window_ + j : -1;
  };
  // The scan's points within reach that insertCloud maps, grouped by voxel column (counting sort
  // over the columns they fall in): each column becomes one cell of near_ whose footprint bounds
  // its points' clearance from below.
  if (scan.xyz) {
    const double oz = scan.origin_z_m;
    for (size_t i = 0; i < scan.num_points; ++i) {
      const float px = scan.xyz[3 * i], py = scan.xyz[3 * i + 1];
      float pz = scan.xyz[3 * i + 2];
      if (scan.vxy && (scan.vxy[2 * i] != 0.0f || scan.vxy[2 * i + 1] != 0.0f)) {
        // A moving point: within reach of the rollout at any instant of it (finite values only).
        const double vx = scan.vxy[2 * i], vy = scan.vxy[2 * i + 1];
        const double r = reach_m_ + std::hypot(vx, vy) * rollout_s_;
        if (!(std::abs(px - x) <= r && std::abs(py - y) <= r) || !std::isfinite(vx) ||
            !std::isfinite(vy) || !mappedZ(px, py, oz, &pz) ||
            std::abs(pz - altitude_m) > config_.band_m)
          continue;
        movers_.push_back({px, py, vx, vy});
        continue;
      }
      // Within reach (NaN fails the comparison), and mapped by insertCloud at the z it maps.
      if (!(std::abs(px - x) <= reach_m_ && std::abs(py - y) <= reach_m_)) continue;
      if (!mappedZ(px, py, oz, &pz)) continue;
      const double z = pz;
      if (std::abs(z - altitude_m) > config_.band_m) continue;  // as the box query below
      octomap::OcTreeKey key;
      if (!tree_->coordToKeyChecked(px, py, z, key)) continue;
      const int c = column(key[0], key[1]);
      if (c < 0) continue;
      uint32_t& slot = col_of_[static_cast<size_t>(c)];
      if (slot == 0) {
        cols_.push_back({static_cast<uint32_t>(c), static_cast<uint32_t>(near_.size()), 0, 0});
        near_.push_back({tree_->keyToCoord(key[0]), tree_->keyToCoord(key[1]), h + 1e-6, 0, 0});
        slot = static_cast<uint32_t>(cols_.size());
      }
      ++cols_[slot - 1].count;
      scan_.push_back({px, py, key[2]});
      scan_col_.push_back(slot - 1);
    }
    uint32_t begin = 0;
    for (Column& col : cols_) {
      near_[col.cell].begin = near_[col.cell].end = col.fill = begin;
      begin += col.count;
    }
    pts_.resize(scan_.size());
    for (size_t i = 0; i < scan_.size(); ++i) {
      Column& col = cols_[scan_col_[i]];
      pts_[col.fill++] = scan_[i];
      ++near_[col.cell].end;
    }
  }
  // Occupied voxels the scan has a point in are its points' cells already; the others (remembered,
  // or larger leaves) count with their footprint.
  const octomap::point3d lo(x - reach_m_, y - reach_m_, altitude_m - config_.band_m);
  const octomap::point3d hi(x + reach_m_, y + reach_m_, altitude_m + config_.band_m);
  const unsigned depth = tree_->getTreeDepth();
  for (auto it = tree_->begin_leafs_bbx(lo, hi); it != tree_->end_leafs_bbx(); ++it) {
    if (!tree_->isNodeOccupied(*it)) continue;
    if (!cols_.empty() && it.getDepth() == depth) {
      const octomap::OcTreeKey& key = it.getKey();
      const int c = column(key[0], key[1]);
      if (c >= 0 && col_of_[static_cast<size_t>(c)] != 0) {
        const Cell& cell = near_[cols_[col_of_[static_cast<size_t>(c)] - 1].cell];
        // Planar: one layer, the column is the voxel. 3D: a point in this very voxel.
        bool seen = config_.planar;
        for (uint32_t k = cell.begin; k < cell.end && !seen; ++k) seen = pts_[k].kz == key[2];
        if (seen) continue;
      }
    }
    near_.push_back({it.getX(), it.getY(), std::max(h, 0.5 * it.getSize()), 0, 0});
  }
  // Ready for the next check: the window's column slots back to empty.
  for (const Column& col : cols_) col_of_[col.slot] = 0;
}

double SafetyChecker::clearanceAt(double x, double y, double t_s) const {
  // Distance from the body centre to each cell's square footprint (errs low by up to a voxel
  // diagonal); for a column of scan points, that of its nearest point less scan_margin_m, read
  // only where the footprint (a lower bound of it) could beat the best so far.
  const double m = config_.scan_margin_m;
  double best = std::numeric_limits<double>::infinity(), best2 = best;
  for (const Cell& c : near_) {
    const double dx = std::max(0.0, std::abs(c.x - x) - c.half);
    const double dy = std::max(0.0, std::abs(c.y - y) - c.half);
    const double d2 = dx * dx + dy * dy;
    if (c.begin == c.end) {
      if (d2 < best2) {
        best2 = d2;
        best = std::sqrt(d2);
      }
      continue;
    }
    const double bound = best + m;
    if (d2 >= bound * bound) continue;
    double p2 = std::numeric_limits<double>::infinity();
    for (uint32_t k = c.begin; k < c.end; ++k) {
      const double ex = pts_[k].x - x, ey = pts_[k].y - y;
      p2 = std::min(p2, ex * ex + ey * ey);
    }
    const double d = std::max(0.0, std::sqrt(p2) - m);
    if (d < best) {
      best = d;
      best2 = d * d;
    }
  }
  if (!movers_.empty()) {
    double p2 = std::numeric_limits<double>::infinity();
    for (const Mover& p : movers_) {
      const double ex = p.x + p.vx * t_s - x, ey = p.y + p.vy * t_s - y;
      p2 = std::min(p2, ex * ex + ey * ey);
    }
    best = std::min(best, std::max(0.0, std::sqrt(p2) - m));
  }
  return best;
}

double SafetyChecker::rolloutClearanceNear(const UavState& state, const VelocityCommand& cmd,
                                           double* end_clearance) const {
  UavState s = state;
  double best = clearanceAt(s.x_m, s.y_m);
  const int steps = std::max(1, static_cast<int>(std::ceil(config_.horizon_s / uav_.dt_s)));
  const double dt = uav_.dt_s;
  for (int k = 0; k < steps; ++k) {
    s = predictStep(uav_, s, cmd.v_mps, cmd.w_radps);
    best = std::min(best, clearanceAt(s.x_m, s.y_m, (k + 1) * dt));
  }
  // The stop that must stay possible after it (the yaw rate is braked too).
  const int max_brake =
      static_cast<int>(std::ceil(uav_.v_max_mps / (uav_.accel_max_mps2 * uav_.dt_s))) + 1;
  int k = 0;
  for (; k < max_brake && std::abs(s.v_mps) > 1e-9; ++k) {
    s = predictStep(uav_, s, 0.0, 0.0);
    best = std::min(best, clearanceAt(s.x_m, s.y_m, (steps + k + 1) * dt));
  }
  // Moving points keep coming after the UAV has stopped: at rest, up to the longest rollout's end.
  for (int j = steps + k; !movers_.empty() && j * dt < rollout_s_; ++j)
    best = std::min(best, clearanceAt(s.x_m, s.y_m, (j + 1) * dt));
  if (end_clearance) {
    *end_clearance = clearanceAt(s.x_m, s.y_m, movers_.empty() ? 0.0 : rollout_s_);
  }
  return best;
}

double SafetyChecker::changeCost(const VelocityCommand& c, const VelocityCommand& requested) const {
  return std::abs(c.v_mps - requested.v_mps) / uav_.v_max_mps +
         std::abs(c.w_radps - requested.w_radps) / uav_.w_max_radps;
}

void SafetyChecker::settle(bool found, const UavState& state, SafetyResult* r) const {
  if (found) {
    const bool zero = r->applied.v_mps == 0.0 && r->applied.w_radps == 0.0;
    r->action = zero ? SafetyAction::kStopped : SafetyAction::kModified;
  } else {
    r->action = SafetyAction::kStopped;
    r->applied = VelocityCommand{};
    r->min_clearance_m = rolloutClearanceNear(state, r->applied);
  }
}

SafetyResult SafetyChecker::recover(const UavState& state, const VelocityCommand& requested,
                                    double need, SafetyResult r) const {
  // Of the candidates that come no closer (the nearest-change set and backing off), the one whose
  // manoeuvre ends farthest from the map; the nearer change breaks ties.
  double best_end = -1.0, best_cost = std::numeric_limits<double>::infinity();
  auto consider = [&](const VelocityCommand& c) {
    ++r.candidates_checked;
    double end = 0.0;
    const double clearance = rolloutClearanceNear(state, c, &end);
    if (clearance < need) return;
    const double cost = changeCost(c, requested);
    if (end > best_end + 1e-6 || (end > best_end - 1e-6 && cost < best_cost)) {
      best_end = end;
      best_cost = cost;
      r.applied = c;
      r.min_clearance_m = clearance;
    }
  };
  for (double dw : config_.yaw_offsets_radps) {
    const double w = std::clamp(requested.w_radps + dw, -uav_.w_max_radps, uav_.w_max_radps);
    for (double scale : config_.speed_scales) consider({scale * requested.v_mps, w});
    if (config_.reverse_mps > 0) consider({-config_.reverse_mps, w});
  }
  if (best_end < 0.0 && !movers_.empty()) return evade(state, requested, r);
  settle(best_end >= 0.0, state, &r);
  return r;
}

SafetyResult SafetyChecker::evade(const UavState& state, const VelocityCommand& requested,
                                  SafetyResult r) const {
  double best = -1.0, best_cost = std::numeric_limits<double>::infinity();
  auto consider = [&](const VelocityCommand& c) {
    ++r.candidates_checked;
    const double clearance = rolloutClearanceNear(state, c);
    const double cost = changeCost(c, requested);
    if (clearance > best + 1e-6 || (clearance > best - 1e-6 && cost < best_cost)) {
      best = clearance;
      best_cost = cost;
      r.applied = c;
      r.min_clearance_m = clearance;
    }
  };
  for (double dw : config_.yaw_offsets_radps) {
    const double w = std::clamp(requested.w_radps + dw, -uav_.w_max_radps, uav_.w_max_radps);
    for (double scale : config_.speed_scales) consider({scale * requested.v_mps, w});
    consider({uav_.v_max_mps, w});
    if (config_.reverse_mps > 0) consider({-config_.reverse_mps, w});
  }
  settle(true, state, &r);
  return r;
}

double SafetyChecker::rolloutClearance(const UavState& state, double altitude_m,
                                       const VelocityCommand& cmd, const ScanPoints& scan) const {
  gatherNear(state.x_m, state.y_m, altitude_m, scan);
  return rolloutClearanceNear(state, cmd);
}

SafetyResult SafetyChecker::check(const UavState& state, double altitude_m,
                                  const VelocityCommand& requested, const ScanPoints& scan) const {
  SafetyResult r;
  r.applied = requested;
  if (!config_.enabled) {
    r.action = SafetyAction::kBypass;
    return r;
  }
  // Inside the required clearance already (a map update can reveal an obstacle closer than the
  // last rollout saw, and the measured clearance errs low by up to a voxel): a command is then
  // safe if its rollout never comes closer than the UAV is now. Requiring the full clearance there
  // would reject every command, stopping included, and hold the UAV on the spot for the rest of
  // the episode.
  gatherNear(state.x_m, state.y_m, altitude_m, scan);
  const double now = clearanceAt(state.x_m, state.y_m);
  const double need = std::min(requiredClearance(), now);
  r.min_clearance_m = rolloutClearanceNear(state, requested);
  r.candidates_checked = 1;
  if (r.min_clearance_m >= need) return r;
  if (now < requiredClearance()) return recover(state, requested, need, r);
  // The nearest free candidate (changeCost).
  double best_cost = std::numeric_limits<double>::infinity();
  for (double scale : config_.speed_scales) {
    for (double dw : config_.yaw_offsets_radps) {
      const VelocityCommand c{
          scale * requested.v_mps,
          std::clamp(requested.w_radps + dw, -uav_.w_max_radps, uav_.w_max_radps)};
      const double cost = changeCost(c, requested);
      if (cost >= best_cost || (scale == 1.0 && dw == 0.0)) continue;
      ++r.candidates_checked;
      const double clearance = rolloutClearanceNear(state, c);
      if (clearance >= need) {
        best_cost = cost;
        r.applied = c;
        r.min_clearance_m = clearance;
      }
    }
  }
  if (!std::isfinite(best_cost) && !movers_.empty()) return evade(state, requested, r);
  settle(std::isfinite(best_cost), state, &r);
  return r;
}

}  // namespace uav_fusion_nav
