// The policy's observation: depth stack, LiDAR bins (the latest scan, or the K latest with
// observation.lidar_frames) and the state vector [d, sin, cos, v, w] (followed, with
// observation.track_lags, by where the UAV was those decisions ago), each min-max normalised with
// fixed ranges to [0, 1]. The layout (docs/simulator.md) is what the model manifest records; the
// simulator and the nodelets both build it with these functions.
#pragma once

#include <pcl/point_cloud.h>
#include <pcl/point_types.h>

#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "uav_fusion_nav/core/config_fields.h"
#include "uav_fusion_nav/core/depth_preprocessor.h"
#include "uav_fusion_nav/core/geometry.h"
#include "uav_fusion_nav/core/lidar_downsampler.h"

namespace uav_fusion_nav {

/// Floats of the goal-and-motion part of the state: [d, sin, cos, v, w].
constexpr int kMotionStateSize = 5;
constexpr int kMaxTrackLags = 8;  //!< most lags the track memory holds
constexpr int kMaxTrackLag = 64;  //!< decisions: the longest lag

/// The goal guide (observation.guide, GoalGuide): the state's goal part [d, sin, cos] read along
/// a path planned on the obstacles the LiDAR has returned so far in the episode instead of the
/// straight line to the goal. Disabled (the default), the state is the paper's.
struct GoalGuideConfig {
  bool enabled = false;
  double resolution_m = 0.15;          //!< metres per cell of the perceived map
  double clearance_m = 1.05;           //!< metres the path keeps from returns (d_coll + 0.05)
  double preferred_clearance_m = 1.6;  //!< metres: closer than this costs extra (stays mid-gap)
  double clearance_weight = 2.0;       //!< path-cost weight of a clearance shortfall
  double boundary_margin_m = 0.5;      //!< metres the path keeps inside the geofence
  double lookahead_m = 1.0;            //!< metres along the path to the point whose bearing is read
  /// Throws ConfigError naming the field (observation.guide.*) when out of range.
  void validate() const;
  bool operator==(const GoalGuideConfig& o) const;
  bool operator!=(const GoalGuideConfig& o) const { return !(*this == o); }
};

/// The goal guide's numeric fields, once (with `enabled`, the config's only other field): the
/// key (observation.guide.KEY in the sim config, observation.state.guide.KEY in a manifest, the
/// Python dict's), the member, the valid range and the unit. Its parser, validation, manifest
/// writer and reader, comparison and bindings all iterate this table.
inline constexpr NumberField<GoalGuideConfig> kGoalGuideFields[] = {
    {"resolution_m", &GoalGuideConfig::resolution_m, 0.05, 1.0, "m"},
    {"clearance_m", &GoalGuideConfig::clearance_m, 0.0, 10.0, "m"},
    {"preferred_clearance_m", &GoalGuideConfig::preferred_clearance_m, 0.0, 20.0, "m"},
    {"clearance_weight", &GoalGuideConfig::clearance_weight, 0.0, 1000.0, "1"},
    {"boundary_margin_m", &GoalGuideConfig::boundary_margin_m, 0.0, 10.0, "m"},
    {"lookahead_m", &GoalGuideConfig::lookahead_m, 0.1, 50.0, "m"},
};

/// The state vector's layout and fixed ranges.
struct StateNormalization {
  double distance_max_m = 30.0;  //!< metres: d in [0, distance_max_m] -> [0, 1]
  double v_max_mps = 1.0;        //!< m/s: v in [-v_max, v_max] -> [0, 1]
  double w_max_radps = 1.0;      //!< rad/s: w in [-w_max, w_max] -> [0, 1]
  /// Track memory (observation.track_lags; empty = the paper's 5-vector): for each lag k, in
  /// increasing order, the position the UAV had k decisions ago in the current body frame
  /// (forward, left), two floats after the motion part.
  std::vector<int> track_lags;
  /// metres per decision at full speed (v_max x decision period): lag k's displacement is
  /// normalised by k x track_step_m, the farthest the UAV can fly in k decisions.
  double track_step_m = 0.4;
  /// What the goal part [d, sin, cos] measures: the straight line, or the guide's path.
  GoalGuideConfig guide;
  /// Floats of the state: 5 + 2 per lag.
  int size() const { return kMotionStateSize + 2 * static_cast<int>(track_lags.size()); }
  /// Throws ConfigError naming the field (observation.* for the track) when out of range.
  void validate() const;
};
/// The state normalisation's scalar fields, once (errors name observation.KEY; in the sim config
/// only distance_max_m is its own key, the others follow from uav.*); track_lags and guide are
/// checked beside the table.
inline constexpr NumberField<StateNormalization> kStateNormalizationFields[] = {
    {"distance_max_m", &StateNormalization::distance_max_m, 1.0, 10000.0, "m"},
    {"v_max_mps", &StateNormalization::v_max_mps, 0.01, 50.0, "m/s"},
    {"w_max_radps", &StateNormalization::w_max_radps, 0.01, 20.0, "rad/s"},
    {"track_step_m", &StateNormalization::track_step_m, 1e-3, 100.0, "m"},
};

/// The action convention of the policy and the env, in one place: an action (a_v, a_w) in
/// [-1, 1]^2 (clamped) -> the command (a_v * v_max_mps, a_w * w_max_radps).
VelocityCommand actionToCommand(const StateNormalization& n, double a_v, double a_w);
/// The inverse for a command within the limits: action[0..1] = (v / v_max, w / w_max) as float.
void commandToAction(const StateNormalization& n, const VelocityCommand& c, float* action);

/// Writes [d, sin(theta), cos(theta), v, w] normalised to [0, 1] (clamped) into out[0..4].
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

/// The state vector of one decision after another: the motion part (normalizeState) and the track
/// memory, a fixed ring of the last kMaxTrackLag + 1 positions (one per set(); never allocates
/// after construction). Before an episode has flown k decisions, lag k reads its first position,
/// as the LiDAR history's first scan stands in for the ones before it. The simulator's observation
/// and the decision nodelets both keep their state in one of these.
class StateVector {
 public:
  /// Throws ConfigError naming the field unless `norm` is valid.
  explicit StateVector(const StateNormalization& norm);
  /// A new episode: the next position fills the track.
  void reset() { count_ = 0; }
  /// One decision: goal geometry and speeds (as normalizeState), and the planar pose in any fixed
  /// world frame (odometry's or the simulator's; only displacements in the body frame enter).
  void set(double d_m, double theta_diff_rad, double v_mps, double w_radps, double x_m, double y_m,
           double yaw_rad);
  const float* data() const { return values_.data(); }
  int size() const { return static_cast<int>(values_.size()); }

 private:
  StateNormalization norm_;
  std::vector<float> values_;
  std::vector<double> ring_;  // 2 x (kMaxTrackLag + 1) positions; slot newest_ is this decision's
  int newest_ = 0, count_ = 0;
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
  /// The state of this decision (StateVector::set): once per observation, after reset() the
  /// episode's first.
  void setState(double d_m, double theta_diff_rad, double v_mps, double w_radps, double x_m,
                double y_m, double yaw_rad) {
    state_.set(d_m, theta_diff_rad, v_mps, w_radps, x_m, y_m, yaw_rad);
  }
  /// A new episode: the next depth frame fills the stack, the next scan the LiDAR history and the
  /// next position the track memory.
  void reset() {
    depth_.reset();
    history_.reset();
    state_.reset();
  }

  size_t depthSize() const { return depth_.stackSize(); }
  /// Floats of the LiDAR part: lidar_frames x num_bins, oldest scan first.
  int lidarSize() const { return history_.size(); }
  int lidarFrames() const { return history_.frames(); }
  /// Floats of the state: 5 + 2 per track lag.
  int stateSize() const { return state_.size(); }
  /// Copies the observation into caller-owned arrays (any pointer may be null to skip it).
  void write(float* depth, float* lidar, float* state) const;
  /// Minimum of the newest scan's bins in metres (d_o of the reward and the collision test).
  float minRange() const { return min_range_m_; }
  /// The newest scan's bins in metres.
  const std::vector<float>& binsM() const { return bins_m_; }

 private:
  LidarDownsampler lidar_;
  DepthPreprocessor depth_;
  std::vector<float> bins_m_, bins_norm_;
  LidarHistory history_;
  StateVector state_;
  float min_range_m_ = 0.f;
};

}  // namespace uav_fusion_nav
