// What moves in a LiDAR scan: the scan's points near the flight altitude are clustered on a grid,
// each cluster is matched to the nearest cluster of the previous scan, and the displacement of
// their centroids over the time between the scans is the cluster's velocity (smoothed over
// scans). Clusters wider than max_extent_m (walls, rows of obstacles, whose visible part slides
// along them as the UAV moves) and those slower than min_speed_mps are static. The safety checker
// reads the velocities to roll moving points forward with its rollout (ScanPoints::vxy) and keeps
// them out of its map, so that a walker leaves no trail of occupied voxels.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#include "uav_fusion_nav/core/config_fields.h"

namespace uav_fusion_nav {

struct ScanMotionConfig {
  bool enabled = true;          //!< false: every point static (the filter of the static world)
  double cell_m = 0.3;          //!< m, clustering grid: points in touching cells are one cluster
  double max_speed_mps = 2.5;   //!< m/s, fastest obstacle matched between scans (the gate)
  double min_speed_mps = 0.25;  //!< m/s, slower clusters are static (centroid jitter, viewpoint)
  double max_extent_m = 1.6;    //!< m, wider clusters are static (walls, rows)
  double smoothing = 0.6;       //!< weight of the new measurement in the velocity estimate
  double max_gap_s = 1.0;       //!< s, scans farther apart start over (no velocity)
  void validate() const;
};

inline constexpr NumberField<ScanMotionConfig> kScanMotionFields[] = {
    {"cell_m", &ScanMotionConfig::cell_m, 0.05, 2.0, "m"},
    {"max_speed_mps", &ScanMotionConfig::max_speed_mps, 0.1, 20.0, "m/s"},
    {"min_speed_mps", &ScanMotionConfig::min_speed_mps, 0.0, 5.0, "m/s"},
    {"max_extent_m", &ScanMotionConfig::max_extent_m, 0.1, 20.0, "m"},
    {"smoothing", &ScanMotionConfig::smoothing, 0.05, 1.0, "1"},
    {"max_gap_s", &ScanMotionConfig::max_gap_s, 0.01, 10.0, "s"},
};

class ScanMotion {
 public:
  explicit ScanMotion(const ScanMotionConfig& config);
  /// Clusters the points of `xyz` (n triples, odom frame; NaN = no return) within +-band_m of
  /// `origin_z_m` and estimates each cluster's velocity from the scan before (stamp_s seconds,
  /// monotonic within an episode). velocities() then holds vx, vy per point (0 for static and
  /// unclustered points).
  void update(const float* xyz, size_t n, double origin_z_m, double band_m, double stamp_s);
  /// Forgets the previous scan (a new episode).
  void reset();
  const std::vector<float>& velocities() const { return vxy_; }
  /// Clusters of the latest scan that move (speed at least min_speed_mps).
  int movingClusters() const { return moving_; }
  const ScanMotionConfig& config() const { return config_; }

 private:
  struct Cluster {
    double cx, cy;  // centroid
    double vx, vy;  // smoothed velocity (m/s)
    double extent;  // bounding-box diagonal (m)
    int hits;       // scans it has been matched in a row
  };
  ScanMotionConfig config_;
  std::vector<Cluster> prev_, cur_;
  double prev_stamp_s_ = 0.0;
  bool has_prev_ = false;
  int moving_ = 0;
  // Scratch, reserved once.
  std::vector<float> vxy_;
  std::vector<uint64_t> keys_;  // (cell key << 32 | point index), sorted
  std::vector<int32_t> label_;  // per sorted entry: its cluster
  std::vector<uint32_t> stack_;
};

}  // namespace uav_fusion_nav
