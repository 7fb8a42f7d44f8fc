// Ray-cast sensors: a VLP-16-like LiDAR and a D435-like depth camera, over the exact fan caster.
#pragma once

#include <cstdint>
#include <vector>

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
  double dropout_prob = 0.0;            //!< probability that a return is lost
  SensorMount mount{0.0, 0.0, 0.1, 0.0};
  void validate() const;
  int columns() const;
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
  SensorMount mount{0.1, 0.0, 0.0, 0.0};
  void validate() const;
  double fx() const;  //!< focal length in pixels
  double fy() const;
  double cx() const { return 0.5 * width; }
  double cy() const { return 0.5 * height; }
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

/// Points of a level sensor at `pose` (sensor frame) as world xyz triples; `xyz` is cleared and
/// refilled (what the safety filter maps, without ROS: its gtest and bench).
void lidarToWorld(const SensorPose& pose, const std::vector<LidarPoint>& points,
                  std::vector<float>* xyz);

}  // namespace uav_fusion_nav
