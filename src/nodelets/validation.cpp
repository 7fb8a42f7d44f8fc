#include "uav_fusion_nav/ros/validation.h"

#include <sensor_msgs/image_encodings.h>

#include <algorithm>
#include <cmath>
#include <cstdarg>
#include <cstdint>
#include <cstdio>

namespace uav_fusion_nav {
namespace validation {

namespace {

Defect defect(const char* cause, const char* fmt, ...) __attribute__((format(printf, 2, 3)));
Defect defect(const char* cause, const char* fmt, ...) {
  char buf[320];
  va_list args;
  va_start(args, fmt);
  std::vsnprintf(buf, sizeof(buf), fmt, args);
  va_end(args);
  return Defect{cause, buf};
}

Result checkHeader(const std_msgs::Header& h) {
  if (h.frame_id.empty()) return defect(kFrame, "empty frame_id; expected the sensor's frame");
  if (h.stamp.isZero()) return defect(kStamp, "zero stamp; expected the acquisition time");
  return std::nullopt;
}

const char* datatypeName(uint8_t t) {
  static const char* const names[] = {"?",     "INT8",   "UINT8",   "INT16",  "UINT16",
                                      "INT32", "UINT32", "FLOAT32", "FLOAT64"};
  return t <= sensor_msgs::PointField::FLOAT64 ? names[t] : "?";
}

/// Bytes of one element of a PointField datatype; 0 for an unknown one.
size_t datatypeSize(uint8_t t) {
  using F = sensor_msgs::PointField;
  switch (t) {
    case F::INT8:
    case F::UINT8:
      return 1;
    case F::INT16:
    case F::UINT16:
      return 2;
    case F::INT32:
    case F::UINT32:
    case F::FLOAT32:
      return 4;
    case F::FLOAT64:
      return 8;
    default:
      return 0;
  }
}

std::string fieldNames(const sensor_msgs::PointCloud2& msg) {
  std::string s;
  for (const auto& f : msg.fields) s += (s.empty() ? "" : ", ") + f.name;
  return s.empty() ? "none" : s;
}

/// The first non-finite value of `n` named values, as a defect.
template <size_t N>
Result firstNonFinite(const char* what, const char* const (&names)[N], const double (&v)[N]) {
  for (size_t i = 0; i < N; ++i) {
    if (!std::isfinite(v[i])) {
      return defect(kNonFinite, "%s %s is %g; expected a finite value", what, names[i], v[i]);
    }
  }
  return std::nullopt;
}

}  // namespace

Result checkPointCloud(const sensor_msgs::PointCloud2& msg) {
  if (auto d = checkHeader(msg.header)) return d;
  if (msg.is_bigendian) {
    return defect(kBigEndian, "big-endian cloud; only little-endian clouds are read");
  }
  if (msg.point_step == 0) return defect(kLayout, "point_step is 0");
  for (const char* name : {"x", "y", "z"}) {
    const sensor_msgs::PointField* field = nullptr;
    int found = 0;
    for (const auto& f : msg.fields) {
      if (f.name == name) {
        field = &f;
        ++found;
      }
    }
    if (found == 0) {
      return defect(kMissingField, "no field '%s' (fields: %s); expected FLOAT32 x, y, z", name,
                    fieldNames(msg).c_str());
    }
    if (found > 1) {
      return defect(kDuplicateField, "field '%s' appears %d times; expected once", name, found);
    }
    if (field->datatype != sensor_msgs::PointField::FLOAT32) {
      return defect(kFieldType, "field '%s' is %s (datatype %u); expected FLOAT32", name,
                    datatypeName(field->datatype), field->datatype);
    }
    if (field->count != 1) {
      return defect(kFieldType, "field '%s' has count %u; expected 1", name, field->count);
    }
  }
  for (const auto& f : msg.fields) {
    const size_t size = datatypeSize(f.datatype);
    if (size == 0) {
      return defect(kFieldType, "field '%s' has unknown datatype %u", f.name.c_str(), f.datatype);
    }
    const uint64_t end = static_cast<uint64_t>(f.offset) + size * std::max<uint32_t>(f.count, 1);
    if (end > msg.point_step) {
      return defect(kLayout, "field '%s' (offset %u, %u x %zu bytes) ends beyond point_step %u",
                    f.name.c_str(), f.offset, f.count, size, msg.point_step);
    }
  }
  // Rows must be packed: the PointCloud2 iterators (tf2::doTransform, which the safety filter
  // calls) step point_step at a time through all of data until they meet its end, ignoring
  // row_step, so row padding is read as points and, when data is not a multiple of point_step, read
  // past its end (found by fuzz_pointcloud: a heap-buffer-overflow).
  const uint64_t row = static_cast<uint64_t>(msg.width) * msg.point_step;
  if (msg.row_step != row) {
    return defect(kLayout, "row_step %u != width %u x point_step %u; expected packed rows",
                  msg.row_step, msg.width, msg.point_step);
  }
  // Rows without data: readers (pcl::fromROSMsg) walk every row, so width 0 with a height of
  // 2e9 took over 10 s (found by fuzz_pointcloud). An empty cloud is one row of none.
  if (msg.width == 0 && msg.height > 1) {
    return defect(kSize, "width 0 with height %u; an empty cloud has height 0 or 1", msg.height);
  }
  const uint64_t expected = static_cast<uint64_t>(msg.row_step) * msg.height;
  if (msg.data.size() != expected) {
    return defect(kSize, "data has %zu bytes; expected row_step %u x height %u = %llu",
                  msg.data.size(), msg.row_step, msg.height,
                  static_cast<unsigned long long>(expected));
  }
  return std::nullopt;
}

Result checkDepthImage(const sensor_msgs::Image& msg) {
  namespace enc = sensor_msgs::image_encodings;
  if (auto d = checkHeader(msg.header)) return d;
  size_t pixel = 0;
  if (msg.encoding == enc::TYPE_32FC1) pixel = 4;
  if (msg.encoding == enc::TYPE_16UC1) pixel = 2;
  if (pixel == 0) {
    return defect(kEncoding, "encoding '%s'; expected 32FC1 (metres) or 16UC1 (millimetres)",
                  msg.encoding.c_str());
  }
  if (msg.is_bigendian) {
    return defect(kBigEndian, "big-endian image; only little-endian images are read");
  }
  if (msg.width == 0 || msg.height == 0) {
    return defect(kSize, "zero size %u x %u", msg.width, msg.height);
  }
  if (msg.step < msg.width * pixel || msg.step % pixel != 0) {
    return defect(kLayout, "step %u; expected a multiple of %zu bytes >= width %u x %zu", msg.step,
                  pixel, msg.width, pixel);
  }
  const uint64_t expected = static_cast<uint64_t>(msg.step) * msg.height;
  if (msg.data.size() != expected) {
    return defect(kSize, "data has %zu bytes; expected step %u x height %u = %llu", msg.data.size(),
                  msg.step, msg.height, static_cast<unsigned long long>(expected));
  }
  return std::nullopt;
}

Result checkOdometry(const nav_msgs::Odometry& msg, const std::string& frame) {
  if (auto d = checkHeader(msg.header)) return d;
  if (!frame.empty() && msg.header.frame_id != frame) {
    return defect(kFrame, "frame_id '%s'; expected '%s'", msg.header.frame_id.c_str(),
                  frame.c_str());
  }
  const auto& p = msg.pose.pose.position;
  const auto& q = msg.pose.pose.orientation;
  const auto& v = msg.twist.twist.linear;
  const auto& w = msg.twist.twist.angular;
  static const char* const pose_names[] = {"position.x",    "position.y",    "position.z",
                                           "orientation.x", "orientation.y", "orientation.z",
                                           "orientation.w"};
  if (auto d = firstNonFinite("pose", pose_names, {p.x, p.y, p.z, q.x, q.y, q.z, q.w})) return d;
  static const char* const twist_names[] = {"linear.x",  "linear.y",  "linear.z",
                                            "angular.x", "angular.y", "angular.z"};
  if (auto d = firstNonFinite("twist", twist_names, {v.x, v.y, v.z, w.x, w.y, w.z})) return d;
  const double norm = std::sqrt(q.x * q.x + q.y * q.y + q.z * q.z + q.w * q.w);
  if (std::abs(norm - 1.0) > kQuaternionTolerance) {
    return defect(kQuaternion, "orientation has norm %g; expected a unit quaternion (+-%g)", norm,
                  kQuaternionTolerance);
  }
  return std::nullopt;
}

Result checkGoal(const geometry_msgs::PoseStamped& msg) {
  if (msg.header.frame_id.empty()) return defect(kFrame, "empty frame_id; expected e.g. 'odom'");
  const auto& p = msg.pose.position;
  const auto& q = msg.pose.orientation;
  static const char* const names[] = {"position.x",    "position.y",    "position.z",
                                      "orientation.x", "orientation.y", "orientation.z",
                                      "orientation.w"};
  return firstNonFinite("goal", names, {p.x, p.y, p.z, q.x, q.y, q.z, q.w});
}

Result checkScan(const sensor_msgs::LaserScan& msg, int num_bins, double bin0_start_rad) {
  if (auto d = checkHeader(msg.header)) return d;
  if (static_cast<int64_t>(msg.ranges.size()) != num_bins) {
    return defect(kSize, "%zu ranges; expected %d", msg.ranges.size(), num_bins);
  }
  static const char* const names[] = {"angle_min", "angle_max", "angle_increment", "range_min",
                                      "range_max"};
  if (auto d = firstNonFinite(
          "scan", names,
          {msg.angle_min, msg.angle_max, msg.angle_increment, msg.range_min, msg.range_max})) {
    return d;
  }
  if (!(msg.range_max > 0.0f)) {
    return defect(kValue, "range_max %g; expected > 0", msg.range_max);
  }
  const double increment = 2.0 * M_PI / num_bins;
  const double first_beam = bin0_start_rad + 0.5 * increment;
  if (std::abs(msg.angle_increment - increment) > 1e-4 ||
      std::abs(msg.angle_min - first_beam) > 1e-4) {
    return defect(kLayout,
                  "angle_min %.6f, angle_increment %.6f rad; expected %.6f, %.6f (%d bins over 360 "
                  "deg, bin 0 from %.6f rad)",
                  msg.angle_min, msg.angle_increment, first_beam, increment, num_bins,
                  bin0_start_rad);
  }
  for (size_t i = 0; i < msg.ranges.size(); ++i) {
    const float r = msg.ranges[i];
    if (!std::isfinite(r)) {
      return defect(kNonFinite, "range %zu is %g; expected finite (no return reads range_max)", i,
                    r);
    }
    if (r < 0.0f) return defect(kValue, "range %zu is %g; expected >= 0", i, r);
  }
  return std::nullopt;
}

Result checkDepthFeatures(const DepthFeatures& msg, const std::string& model_id, size_t dim) {
  if (msg.header.stamp.isZero()) {
    return defect(kStamp, "zero stamp; expected the depth image's stamp");
  }
  if (msg.model_id != model_id) {
    return defect(kModel, "model_id '%s'; expected '%s'", msg.model_id.c_str(), model_id.c_str());
  }
  if (msg.features.size() != dim) {
    return defect(kSize, "%zu features; expected %zu", msg.features.size(), dim);
  }
  for (size_t i = 0; i < msg.features.size(); ++i) {
    if (!std::isfinite(msg.features[i])) {
      return defect(kNonFinite, "feature %zu is %g; expected finite", i, msg.features[i]);
    }
  }
  return std::nullopt;
}

Result checkTwist(const geometry_msgs::Twist& msg) {
  static const char* const names[] = {"linear.x",  "linear.y",  "linear.z",
                                      "angular.x", "angular.y", "angular.z"};
  return firstNonFinite(
      "command", names,
      {msg.linear.x, msg.linear.y, msg.linear.z, msg.angular.x, msg.angular.y, msg.angular.z});
}

Result checkEpisode(const EpisodeStatus& msg) {
  if (msg.header.stamp.isZero()) return defect(kStamp, "zero stamp; expected the sim step's time");
  if (msg.outcome > EpisodeStatus::TIMEOUT) {
    return defect(kValue, "outcome %u; expected RUNNING..TIMEOUT (0..%u)", msg.outcome,
                  EpisodeStatus::TIMEOUT);
  }
  const auto& a = msg.arena;
  const bool unknown = a[0] == 0.0 && a[1] == 0.0 && a[2] == 0.0 && a[3] == 0.0;
  if (!unknown && !(std::isfinite(a[0]) && std::isfinite(a[1]) && std::isfinite(a[2]) &&
                    std::isfinite(a[3]) && a[0] < a[1] && a[2] < a[3])) {
    return defect(kValue, "arena [%g, %g, %g, %g]; expected finite x_min < x_max, y_min < y_max",
                  a[0], a[1], a[2], a[3]);
  }
  return std::nullopt;
}

}  // namespace validation
}  // namespace uav_fusion_nav
