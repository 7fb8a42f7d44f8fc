// LiDAR point cloud -> fixed number of angular bins of minimum horizontal range.
//
// Used by the simulator's observation builder (training) and by the lidar_downsample nodelet
// (deployment), so the policy sees the same numbers in both.
#pragma once

#include <pcl/point_cloud.h>
#include <pcl/point_types.h>

#include <string>
#include <vector>

#include "uav_fusion_nav/core/config_fields.h"

namespace uav_fusion_nav {

struct LidarDownsamplerConfig {
  int num_bins = 128;  //!< angular bins over 360 deg; bin 0 starts at angle_min_rad
  double angle_min_rad = -3.14159265358979323846;  //!< radians, start of bin 0 (ccw from +x)
  double min_range_m = 0.1;    //!< metres, returns closer than this are dropped (self-hits)
  double max_range_m = 10.0;   //!< metres, farther returns are dropped; empty bins read this
  double z_min_m = -0.5;       //!< metres, lower edge of the height band kept (cloud frame)
  double z_max_m = 0.5;        //!< metres, upper edge of the height band kept (cloud frame)
  double voxel_leaf_m = 0.05;  //!< metres, PCL VoxelGrid leaf size; 0 disables the voxel filter

  /// Throws ConfigError naming the first invalid field, as `prefix` + key (the nodelet's private
  /// parameters have none; the sim config's section is "lidar_bins.").
  void validate(const std::string& prefix = "") const;
};
/// The binning's numeric fields, once (the lidar_downsample nodelet's private parameters,
/// lidar_bins.KEY in the sim config); max_range_m lies above min_range_m, z_max_m above z_min_m.
inline constexpr NumberField<LidarDownsamplerConfig, int> kLidarBinsIntFields[] = {
    {"num_bins", &LidarDownsamplerConfig::num_bins, 4, 4096, "1"},
};
inline constexpr NumberField<LidarDownsamplerConfig> kLidarBinsFields[] = {
    {"angle_min_rad", &LidarDownsamplerConfig::angle_min_rad, -6.28318530717958647692,
     6.28318530717958647692, "rad"},
    {"min_range_m", &LidarDownsamplerConfig::min_range_m, 0.0, 1000.0, "m"},
    {"max_range_m", &LidarDownsamplerConfig::max_range_m, 0.0, kNoUpperBound, "m", Bound::kAbove,
     &LidarDownsamplerConfig::min_range_m},
    {"z_min_m", &LidarDownsamplerConfig::z_min_m, -100.0, 100.0, "m"},
    {"z_max_m", &LidarDownsamplerConfig::z_max_m, 0.0, kNoUpperBound, "m", Bound::kAbove,
     &LidarDownsamplerConfig::z_min_m},
    {"voxel_leaf_m", &LidarDownsamplerConfig::voxel_leaf_m, 0.0, 10.0, "m"},
};

/// Counts of what the last compute() call kept and dropped, for logs and diagnostics.
struct LidarDownsampleStats {
  size_t input_points = 0;
  size_t non_finite = 0;    //!< NaN/Inf coordinates
  size_t out_of_band = 0;   //!< outside [z_min_m, z_max_m]
  size_t out_of_range = 0;  //!< horizontal range outside [min_range_m, max_range_m]
  size_t after_voxel = 0;   //!< points binned
};

class LidarDownsampler {
 public:
  explicit LidarDownsampler(const LidarDownsamplerConfig& config);

  /// Bins `cloud` (in a frame whose xy-plane is horizontal, x forward, z up) into
  /// `config().num_bins` minimum horizontal ranges in metres, written to `ranges_m`.
  /// Empty bins read max_range_m. Reuses internal buffers: no allocation once warmed up.
  const LidarDownsampleStats& compute(const pcl::PointCloud<pcl::PointXYZ>& cloud, float* ranges_m);

  /// compute() on xyz triples (x0 y0 z0 x1 ...), copied into a PCL cloud held here (no allocation
  /// once warmed up): the lidar_downsample nodelet's path, voxel filter included.
  const LidarDownsampleStats& computeCloud(const float* xyz, size_t num_points, float* ranges_m);
  /// Same binning on raw xyz triples (x0 y0 z0 x1 ...), without the voxel filter. The simulator
  /// uses this on its ray-cast points, where every point already lies on a distinct ray.
  const LidarDownsampleStats& computeXyz(const float* xyz, size_t num_points, float* ranges_m);

  /// Bin index of the direction (x, y), in [0, num_bins).
  int binOf(float x, float y) const;

  /// Maps ranges in metres to [0, 1] with the fixed range [0, max_range_m]; NaN (no return) reads
  /// 1, +Inf 1 and -Inf 0.
  void normalize(const float* ranges_m, float* out) const;

  const LidarDownsamplerConfig& config() const { return config_; }

 private:
  /// Finite, inside the height band and the range limits; counts rejections in stats_.
  bool accept(float x, float y, float z, double* r2);
  void binFiltered(float* ranges_m);

  LidarDownsamplerConfig config_;
  double bin_width_rad_;
  pcl::PointCloud<pcl::PointXYZ> input_;  // computeCloud()'s points
  pcl::PointCloud<pcl::PointXYZ>::Ptr filtered_;
  pcl::PointCloud<pcl::PointXYZ>::Ptr voxelized_;
  LidarDownsampleStats stats_;
};

}  // namespace uav_fusion_nav
