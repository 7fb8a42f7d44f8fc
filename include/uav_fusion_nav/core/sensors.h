// Ray-cast sensors: a VLP-16-like LiDAR and a D435-like depth camera, over the exact fan caster.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#include "uav_fusion_nav/core/config_fields.h"
#include "uav_fusion_nav/core/geometry.h"
#include "uav_fusion_nav/core/rng.h"

namespace uav_fusion_nav {

/// Pose of a sensor on the body (base_link: x forward, y left, z up). Sensors are mounted level
/// (no roll or pitch): that is what lets the exact caster serve a whole column with one 2-D test.
struct SensorMount {
  double x_m = 0.0;      //!< metres, forward of the body centre
  double y_m = 0.0;      //!< metres, left of the body centre
  double z_m = 0.0;      //!< metres, above the body centre
  double yaw_rad = 0.0;  //!< radians, about z
  void validate(const char* prefix) const;
};

/// A mount's fields, once (lidar.mount.KEY and camera.mount.KEY in the sim config).
inline constexpr NumberField<SensorMount> kSensorMountFields[] = {
    {"x_m", &SensorMount::x_m, -5.0, 5.0, "m"},
    {"y_m", &SensorMount::y_m, -5.0, 5.0, "m"},
    {"z_m", &SensorMount::z_m, -5.0, 5.0, "m"},
    {"yaw_rad", &SensorMount::yaw_rad, -7.0, 7.0, "rad"},
};

/// A rigid transform of points (rotation, row-major, and translation, in metres), applied in
/// double and rounded to float once per coordinate: t + R p, summed in the order t, then x, y, z.
/// The simulator moves its LiDAR points to base_link with the mount's, and the lidar_downsample
/// nodelet the clouds it receives with the one tf gives, so that both paths bin the same floats
/// (tf2::doTransform sums in float, whose rounding put the bins an ulp apart).
struct PointTransform {
  double r[9] = {1, 0, 0, 0, 1, 0, 0, 0, 1};
  double t[3] = {0, 0, 0};
  /// A unit quaternion (x, y, z, w) and a translation, as a geometry_msgs/Transform carries them.
  static PointTransform fromQuaternion(double qx, double qy, double qz, double qw, double tx,
                                       double ty, double tz);
  /// Sensor frame -> body frame of a mount: its yaw as the quaternion the sim publishes on tf
  /// (tf2's setRPY(0, 0, yaw): (0, 0, sin(yaw / 2), cos(yaw / 2))), then its offset.
  static PointTransform fromMount(const SensorMount& m);
  /// `n` xyz triples (x0 y0 z0 x1 ...) from `in` to `out` (the same array is allowed).
  void apply(const float* in, size_t n, float* out) const;
};

/// World pose of a level sensor: position and heading.
struct SensorPose {
  double x_m, y_m, z_m, yaw_rad;
};

struct LidarConfig {
  int rings = 16;                       //!< laser rings, evenly spaced in elevation
  double elevation_min_deg = -15.0;     //!< degrees, lowest ring
  double elevation_max_deg = 15.0;      //!< degrees, highest ring
  double azimuth_resolution_deg = 1.0;  //!< degrees between columns (VLP-16: 0.1-0.4)
  double range_min_m = 0.1;             //!< metres, closer returns are dropped
  double range_max_m = 100.0;           //!< metres, farther returns are dropped
  double noise_std_m = 0.03;            //!< metres, Gaussian range noise (VLP-16: +-3 cm)
  double noise_std_per_m = 0.0;         //!< metres of noise std per metre of range
  double noise_std_per_m2 = 0.0;        //!< 1/m: noise std per square metre of range
  double dropout_prob = 0.0;            //!< probability that a return is lost
  double latency_s = 0.0;  //!< s: a scan shows the world this long before it is delivered
  SensorMount mount{0.0, 0.0, 0.1, 0.0};
  void validate() const;
  int columns() const;
  /// metres: the range noise's standard deviation at `range_m` (noise_std_m + noise_std_per_m r
  /// + noise_std_per_m2 r^2).
  double noiseStd(double range_m) const {
    return noise_std_m + noise_std_per_m * range_m + noise_std_per_m2 * range_m * range_m;
  }
  bool noisy() const {
    return noise_std_m > 0.0 || noise_std_per_m > 0.0 || noise_std_per_m2 > 0.0;
  }
};

/// The LiDAR's fields, once (lidar.KEY in the sim config): its validation and parser iterate the
/// two tables (the ring count first), then the mount's; by hand after them: with more than one
/// ring, elevation_max_deg must exceed elevation_min_deg.
inline constexpr NumberField<LidarConfig, int> kLidarIntFields[] = {
    {"rings", &LidarConfig::rings, 1, 128, "1"},
};
inline constexpr NumberField<LidarConfig> kLidarFields[] = {
    {"elevation_min_deg", &LidarConfig::elevation_min_deg, -89.0, 89.0, "deg"},
    {"elevation_max_deg", &LidarConfig::elevation_max_deg, -89.0, 89.0, "deg", Bound::kClosed,
     &LidarConfig::elevation_min_deg},
    {"azimuth_resolution_deg", &LidarConfig::azimuth_resolution_deg, 0.05, 45.0, "deg"},
    {"range_min_m", &LidarConfig::range_min_m, 0.0, 10.0, "m"},
    {"range_max_m", &LidarConfig::range_max_m, 0.0, kNoUpperBound, "m", Bound::kAbove,
     &LidarConfig::range_min_m},
    {"noise_std_m", &LidarConfig::noise_std_m, 0.0, 1.0, "m"},
    {"noise_std_per_m", &LidarConfig::noise_std_per_m, 0.0, 0.1, "m/m"},
    {"noise_std_per_m2", &LidarConfig::noise_std_per_m2, 0.0, 0.01, "1/m"},
    {"dropout_prob", &LidarConfig::dropout_prob, 0.0, 1.0, "1"},
    {"latency_s", &LidarConfig::latency_s, 0.0, 2.0, "s"},
};

/// One LiDAR return in the sensor frame (x forward, y left, z up), as velodyne_points carries it.
struct LidarPoint {
  float x, y, z;
  float intensity;  //!< 100 for obstacles, 20 for the ground (no reflectivity model)
  uint16_t ring;    //!< 0 = lowest elevation
};

class Lidar {
 public:
  explicit Lidar(const LidarConfig& config);
  /// Renders one scan from `pose`. `out` is cleared and refilled (capacity reserved once).
  void render(const std::vector<Obstacle>& obstacles, const SensorPose& pose, Rng& rng,
              std::vector<LidarPoint>* out);
  const LidarConfig& config() const { return config_; }

 private:
  LidarConfig config_;
  int columns_;
  std::vector<double> az_, local_cos_, local_sin_;  // column azimuths in the sensor frame
  std::vector<double> cos_az_, sin_az_;             // the same in the world frame, per render
  std::vector<double> slopes_, inv_cos_el_;         // per ring
  std::vector<float> h_;
};

struct DepthCameraConfig {
  int width = 96;                  //!< pixels
  int height = 64;                 //!< pixels
  double hfov_deg = 87.0;          //!< degrees, horizontal field of view (D435 depth)
  double vfov_deg = 58.0;          //!< degrees, vertical field of view
  double range_min_m = 0.3;        //!< metres, closer surfaces read 0 (invalid), as on a D435
  double range_max_m = 10.0;       //!< metres, farther surfaces read 0 (invalid)
  double noise_std_at_1m_m = 0.0;  //!< metres at 1 m depth; std grows with depth squared (stereo)
  double latency_s = 0.0;          //!< s: an image shows the world this long before it is delivered
  SensorMount mount{0.1, 0.0, 0.0, 0.0};
  void validate() const;
  double fx() const;  //!< focal length in pixels
  double fy() const;
  double cx() const { return 0.5 * width; }
  double cy() const { return 0.5 * height; }
};

/// The depth camera's fields, once (camera.KEY in the sim config): its validation and parser
/// iterate the two tables (the image size first), then the mount's.
inline constexpr NumberField<DepthCameraConfig, int> kDepthCameraIntFields[] = {
    {"width", &DepthCameraConfig::width, 4, 4096, "px"},
    {"height", &DepthCameraConfig::height, 4, 4096, "px"},
};
inline constexpr NumberField<DepthCameraConfig> kDepthCameraFields[] = {
    {"hfov_deg", &DepthCameraConfig::hfov_deg, 1.0, 170.0, "deg"},
    {"vfov_deg", &DepthCameraConfig::vfov_deg, 1.0, 170.0, "deg"},
    {"range_min_m", &DepthCameraConfig::range_min_m, 0.0, 10.0, "m"},
    {"range_max_m", &DepthCameraConfig::range_max_m, 0.0, kNoUpperBound, "m", Bound::kAbove,
     &DepthCameraConfig::range_min_m},
    {"noise_std_at_1m_m", &DepthCameraConfig::noise_std_at_1m_m, 0.0, 1.0, "m"},
    {"latency_s", &DepthCameraConfig::latency_s, 0.0, 2.0, "s"},
};

class DepthCamera {
 public:
  explicit DepthCamera(const DepthCameraConfig& config);
  /// Renders a row-major float depth image in metres (z along the optical axis; 0 = invalid) into
  /// `depth` (width * height floats).
  void render(const std::vector<Obstacle>& obstacles, const SensorPose& pose, Rng& rng,
              float* depth);
  const DepthCameraConfig& config() const { return config_; }

 private:
  DepthCameraConfig config_;
  std::vector<double> col_angle_, cos_az_, sin_az_, slopes_, depth_per_h_;
  std::vector<float> h_;
};

/// World pose of a sensor mounted on a body at (x, y, z, yaw).
SensorPose sensorPose(const SensorMount& mount, double x_m, double y_m, double z_m, double yaw_rad);

/// LiDAR points (sensor frame) moved by `to`, as xyz triples; `xyz` is resized and refilled (no
/// allocation once it holds enough). The simulator's LiDAR points in base_link.
void lidarXyz(const std::vector<LidarPoint>& points, const PointTransform& to,
              std::vector<float>* xyz);

/// Points of a level sensor at `pose` (sensor frame) as world xyz triples; `xyz` is resized and
/// refilled (what the safety filter maps, without ROS: its gtest and bench).
void lidarToWorld(const SensorPose& pose, const std::vector<LidarPoint>& points,
                  std::vector<float>* xyz);

}  // namespace uav_fusion_nav
