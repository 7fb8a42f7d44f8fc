// One validator per message type the nodelets subscribe to, shared by every subscriber of that
// type. Each returns nothing for a usable message, else a Defect: a short cause (counted per topic)
// and a sentence saying what was wrong and what was expected. They check what a reader relies on
// (field names, datatypes, offsets, sizes, encodings, frames, stamps, finiteness) in constant time
// per message, never point by point: NaN points in a cloud and NaN / 0 pixels in a depth image are
// "no return", which the core handles.
#pragma once

#include <geometry_msgs/PoseStamped.h>
#include <geometry_msgs/Twist.h>
#include <nav_msgs/Odometry.h>
#include <sensor_msgs/Image.h>
#include <sensor_msgs/LaserScan.h>
#include <sensor_msgs/PointCloud2.h>

#include <cstddef>
#include <optional>
#include <string>

#include "uav_fusion_nav/DepthFeatures.h"
#include "uav_fusion_nav/EpisodeStatus.h"

namespace uav_fusion_nav {
namespace validation {

/// What was wrong with a message.
struct Defect {
  std::string cause;   //!< short key, one of the k* constants below (counted per topic)
  std::string detail;  //!< what was wrong and what was expected
};
/// Empty when the message is usable.
using Result = std::optional<Defect>;

// Causes (the keys drops are counted under).
inline constexpr const char* kFrame = "frame";                 //!< empty or unexpected frame_id
inline constexpr const char* kStamp = "stamp";                 //!< zero stamp
inline constexpr const char* kBigEndian = "big_endian";        //!< is_bigendian set
inline constexpr const char* kMissingField = "missing_field";  //!< x, y or z absent
inline constexpr const char* kDuplicateField = "duplicate_field";
inline constexpr const char* kFieldType = "field_type";  //!< datatype or count
inline constexpr const char* kLayout = "layout";         //!< offsets, point_step, row_step, step
inline constexpr const char* kSize = "size";             //!< data size, zero size, lengths
inline constexpr const char* kEncoding = "encoding";
inline constexpr const char* kNonFinite = "non_finite";   //!< NaN or Inf
inline constexpr const char* kQuaternion = "quaternion";  //!< not a unit quaternion
inline constexpr const char* kModel = "model_id";
inline constexpr const char* kValue = "value";               //!< finite but out of range
inline constexpr const char* kException = "exception";       //!< thrown by a callback
inline constexpr const char* kNoTransform = "no_transform";  //!< tf could not place it
inline constexpr const char* kOutOfOrder = "out_of_order";   //!< older than a message already used

/// A quaternion whose norm differs from 1 by more than this is refused.
inline constexpr double kQuaternionTolerance = 1e-3;

/// velodyne_points: exactly one x, y and z field each, FLOAT32 with count 1; every field of a known
/// datatype inside point_step; point_step > 0; row_step == width * point_step (packed rows: the
/// PointCloud2 iterators ignore row_step); data size == row_step * height; no height > 1 when
/// width is 0; little-endian; a frame and a stamp.
Result checkPointCloud(const sensor_msgs::PointCloud2& msg);

/// A depth image: 32FC1 (metres) or 16UC1 (millimetres); width and height > 0; step >= width *
/// pixel size and a multiple of it; data size == step * height; little-endian; a frame and a stamp.
Result checkDepthImage(const sensor_msgs::Image& msg);

/// Odometry: frame_id == `frame` (any non-empty one if `frame` is empty), finite pose and twist,
/// a unit quaternion, a stamp. The covariances are not read.
Result checkOdometry(const nav_msgs::Odometry& msg, const std::string& frame);

/// A goal: a frame, finite position and orientation. The orientation is not used, so it need not
/// be a unit quaternion (`rostopic pub` sends all zeros).
Result checkGoal(const geometry_msgs::PoseStamped& msg);

/// scan_128: `num_bins` finite ranges >= 0, finite angles and range_min, finite range_max > 0, a
/// frame and a stamp; and the bin layout the decider was built for: `num_bins` beams over 360 deg,
/// the first (angle_min, a beam's centre) half a bin after `bin0_start_rad` (the downsampler's
/// angle_min_rad), within 1e-4 rad. A scan of another layout would put every range in the wrong
/// bin of the observation.
Result checkScan(const sensor_msgs::LaserScan& msg, int num_bins, double bin0_start_rad);

/// depth_features of the model `model_id` with `dim` finite values and a stamp (the frame is the
/// camera's and not used).
Result checkDepthFeatures(const DepthFeatures& msg, const std::string& model_id, size_t dim);

/// A velocity command (cmd_vel_raw, cmd_vel): all six components finite.
Result checkTwist(const geometry_msgs::Twist& msg);

/// An episode status of the sim: a known outcome and a stamp.
Result checkEpisode(const EpisodeStatus& msg);

}  // namespace validation
}  // namespace uav_fusion_nav
