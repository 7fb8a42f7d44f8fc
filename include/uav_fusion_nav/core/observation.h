// The policy's observation: depth stack, LiDAR bins (the latest scan, or the K latest with
// observation.lidar_frames) and the 5-vector [d, sin, cos, v, w], each min-max normalised with
// fixed ranges to [0, 1]. The layout (docs/simulator.md) is what the model manifest records; the
// simulator and the nodelets both build it with these functions.
#pragma once

#include <pcl/point_cloud.h>
#include <pcl/point_types.h>

#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "uav_fusion_nav/core/depth_preprocessor.h"
#include "uav_fusion_nav/core/geometry.h"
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

/// The action convention of the policy and the env, in one place: an action (a_v, a_w) in
/// [-1, 1]^2 (clamped) -> the command (a_v * v_max_mps, a_w * w_max_radps).
VelocityCommand actionToCommand(const StateNormalization& n, double a_v, double a_w);
/// The inverse for a command within the limits: action[0..1] = (v / v_max, w / w_max) as float.
void commandToAction(const StateNormalization& n, const VelocityCommand& c, float* action);

/// Writes [d, sin(theta), cos(theta), v, w] normalised to [0, 1] (clamped) into out[5].
/// theta_diff_rad is the bearing of the goal relative to the heading (positive to the left).
void normalizeState(const StateNormalization& n, double d_m, double theta_diff_rad, double v_mps,
                    double w_radps, float* out);

/// Distance and heading error to a goal, from a planar pose.
void goalGeometry(double x_m, double y_m, double yaw_rad, double goal_x_m, double goal_y_m,
                  double* d_m, double* theta_diff_rad);

constexpr int kMaxLidarFrames = 16;  //!< most scans a LiDAR history holds

/// Throws ConfigError naming `field` unless 1 <= frames <= kMaxLidarFrames.
void validateLidarFrames(const std::string& field, int frames);

/// The K most recent normalised scans (num_bins floats each), one per push, written oldest first
/// and newest last. The first push after construction or reset() fills all K slots with its scan,
/// as the depth stack's first frame does. A fixed ring sized at construction: push and write
/// never allocate. K = 1 holds just the latest scan. The simulator's observation and the policy
/// nodelet both keep their history in one of these.
class LidarHistory {
 public:
  /// Throws ConfigError ("observation.lidar_frames") unless 1 <= frames <= kMaxLidarFrames.
  LidarHistory(int num_bins, int frames);

  /// Appends one scan (num_bins normalised values), dropping the oldest.
  void push(const float* bins);
  /// Forgets every scan: the next push fills the history.
  void reset() { empty_ = true; }
  /// Copies frames() x numBins() floats, oldest scan first (zeros before the first push).
  void write(float* out) const;

  int frames() const { return frames_; }
  int numBins() const { return num_bins_; }
  int size() const { return frames_ * num_bins_; }
  bool empty() const { return empty_; }

 private:
  int num_bins_, frames_;
  std::vector<float> ring_;  // frames_ slots of num_bins_; slot newest_ is the latest scan
  int newest_ = 0;
  bool empty_ = true;
};

/// Builds the full observation from sensor data; the simulator's one source of observations.
class ObservationBuilder {
 public:
  /// `lidar_frames`: scans in the LiDAR part of the observation (observation.lidar_frames; 1 =
  /// the latest scan only, the paper's); invalid values throw ConfigError naming that field.
  ObservationBuilder(const LidarDownsamplerConfig& lidar, const DepthPreprocessorConfig& depth,
                     const StateNormalization& state, int lidar_frames = 1);

  /// LiDAR points as xyz triples in base_link (level, body centre): bins and min range; the
  /// normalised bins become the newest frame of the LiDAR history (one frame per call: the
  /// simulator calls it once per observation, i.e. per decision).
  void setLidarXyz(const float* xyz, size_t num_points);
  /// Depth image (CV_32FC1 metres or CV_16UC1 millimetres), pushed onto the 4-frame stack.
  void pushDepth(const cv::Mat& depth) { depth_.push(depth); }
  void setState(double d_m, double theta_diff_rad, double v_mps, double w_radps);
  /// A new episode: the next depth frame fills the stack and the next scan the LiDAR history.
  void reset() {
    depth_.reset();
    history_.reset();
  }

  size_t depthSize() const { return depth_.stackSize(); }
  /// Floats of the LiDAR part: lidar_frames x num_bins, oldest scan first.
  int lidarSize() const { return history_.size(); }
  int lidarFrames() const { return history_.frames(); }
  /// Copies the observation into caller-owned arrays (any pointer may be null to skip it).
  void write(float* depth, float* lidar, float* state) const;
  /// Minimum of the newest scan's bins in metres (d_o of the reward and the collision test).
  float minRange() const { return min_range_m_; }
  /// The newest scan's bins in metres.
  const std::vector<float>& binsM() const { return bins_m_; }

 private:
  LidarDownsampler lidar_;
  DepthPreprocessor depth_;
  StateNormalization state_norm_;
  std::vector<float> bins_m_, bins_norm_;
  LidarHistory history_;
  float state_[kStateSize] = {0, 0, 0, 0, 0};
  float min_range_m_ = 0.f;
};

}  // namespace uav_fusion_nav
