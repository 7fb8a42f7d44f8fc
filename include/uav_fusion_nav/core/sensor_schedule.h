// When a free-running simulator steps its physics and samples each sensor, in sim time: the ROS
// sim's free mode publishes the LiDAR, the depth camera and odometry at rates of their own while
// the physics keeps the core's step (uav.dt_s).
#pragma once

#include <cstdint>

#include "uav_fusion_nav/core/config_fields.h"

namespace uav_fusion_nav {

/// Publication rates of the sensors (the ROS sim's free mode); a sample between physics steps
/// shows the state of the last one.
struct SensorRatesConfig {
  double lidar_rate_hz = 10.0;   //!< Hz: point clouds
  double camera_rate_hz = 30.0;  //!< Hz: depth images (and camera_info)
  double odom_rate_hz = 50.0;    //!< Hz: odometry (and odom -> base_link)
  /// Each rate in [0.1, 1000] Hz; throws ConfigError naming the field.
  void validate() const;
};
/// The rates, once (the sim nodelet's private parameters).
inline constexpr NumberField<SensorRatesConfig> kSensorRatesFields[] = {
    {"lidar_rate_hz", &SensorRatesConfig::lidar_rate_hz, 0.1, 1000.0, "Hz"},
    {"camera_rate_hz", &SensorRatesConfig::camera_rate_hz, 0.1, 1000.0, "Hz"},
    {"odom_rate_hz", &SensorRatesConfig::odom_rate_hz, 0.1, 1000.0, "Hz"},
};

/// The events of one episode from its start t0 (where every sensor has just been sampled):
/// physics step k at t0 + k dt and sample n of a sensor at t0 + n / rate, each computed from its
/// index (no rounding accumulates). Events less than 1 us apart are one tick, the physics step
/// first, so a sample at a physics step's time sees the state after it.
class SensorSchedule {
 public:
  /// One instant and what is due at it.
  struct Tick {
    double time_s = 0.0;  //!< seconds of sim time
    bool physics = false, odom = false, lidar = false, camera = false;
  };

  /// `physics_dt_s` > 0 (seconds); `rates` is validated (ConfigError).
  SensorSchedule(double physics_dt_s, const SensorRatesConfig& rates);
  /// Starts over at t0_s: the next events are the first after it.
  void restart(double t0_s);
  /// Sim time of the next tick.
  double nextTime() const;
  /// The next tick; the schedule moves past it.
  Tick pop();

 private:
  enum { kPhysics, kOdom, kLidar, kCamera, kStreams };
  double time(int stream) const {
    return t0_s_ + static_cast<double>(n_[stream]) * period_s_[stream];
  }

  double t0_s_ = 0.0;
  double period_s_[kStreams];
  int64_t n_[kStreams];
};

}  // namespace uav_fusion_nav
