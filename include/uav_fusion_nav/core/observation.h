// The policy's observation: depth stack, LiDAR bins and the 5-vector [d, sin, cos, v, w], each
// min-max normalised with fixed ranges to [0, 1]. The layout (docs/simulator.md) is what the model
// manifest records; the simulator and the nodelets both build it with these functions.
#pragma once

#include <pcl/point_cloud.h>
#include <pcl/point_types.h>

#include <opencv2/core.hpp>
#include <vector>

#include "uav_fusion_nav/core/depth_preprocessor.h"
#include "uav_fusion_nav/core/lidar_downsampler.h"

namespace uav_fusion_nav {

/// Fixed ranges of the state vector.
struct StateNormalization {
  double distance_max_m = 30.0;  //!< metres: d in [0, distance_max_m] -> [0, 1]
  double v_max_mps = 1.0;        //!< m/s: v in [-v_max, v_max] -> [0, 1]
  double w_max_radps = 1.0;      //!< rad/s: w in [-w_max, w_max] -> [0, 1]
  void validate() const;
};

constexpr int kStateSize = 5;

/// Writes [d, sin(theta), cos(theta), v, w] normalised to [0, 1] (clamped) into out[5].
/// theta_diff_rad is the bearing of the goal relative to the heading (positive to the left).
void normalizeState(const StateNormalization& n, double d_m, double theta_diff_rad, double v_mps,
                    double w_radps, float* out);

/// Distance and heading error to a goal, from a planar pose.
void goalGeometry(double x_m, double y_m, double yaw_rad, double goal_x_m, double goal_y_m,
                  double* d_m, double* theta_diff_rad);

/// Builds the full observation from sensor data; the simulator's one source of observations.
class ObservationBuilder {
 public:
  ObservationBuilder(const LidarDownsamplerConfig& lidar, const DepthPreprocessorConfig& depth,
                     const StateNormalization& state);

  /// LiDAR points as xyz triples in base_link (level, body centre): bins and min range.
  void setLidarXyz(const float* xyz, size_t num_points);
  /// Depth image (CV_32FC1 metres or CV_16UC1 millimetres), pushed onto the 4-frame stack.
  void pushDepth(const cv::Mat& depth) { depth_.push(depth); }
  void setState(double d_m, double theta_diff_rad, double v_mps, double w_radps);
  void reset() { depth_.reset(); }

  size_t depthSize() const { return depth_.stackSize(); }
  int lidarSize() const { return lidar_.config().num_bins; }
  /// Copies the observation into caller-owned arrays (any pointer may be null to skip it).
  void write(float* depth, float* lidar, float* state) const;
  /// Minimum of the LiDAR bins in metres (d_o of the reward and the collision test).
  float minRange() const { return min_range_m_; }
  const std::vector<float>& binsM() const { return bins_m_; }

 private:
  LidarDownsampler lidar_;
  DepthPreprocessor depth_;
  StateNormalization state_norm_;
  std::vector<float> bins_m_, bins_norm_;
  float state_[kStateSize] = {0, 0, 0, 0, 0};
  float min_range_m_ = 0.f;
};

}  // namespace uav_fusion_nav
