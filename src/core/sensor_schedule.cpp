#include "uav_fusion_nav/core/sensor_schedule.h"

#include <algorithm>
#include <cmath>

#include "uav_fusion_nav/core/config_error.h"

namespace uav_fusion_nav {

namespace {
constexpr double kSameTickS = 1e-6;  // seconds: closer events are one tick
}  // namespace

void SensorRatesConfig::validate() const { validateFields(kSensorRatesFields, *this, ""); }

SensorSchedule::SensorSchedule(double physics_dt_s, const SensorRatesConfig& rates) {
  requireGreater("physics_dt_s", physics_dt_s, 0.0);
  rates.validate();
  period_s_[kPhysics] = physics_dt_s;
  period_s_[kOdom] = 1.0 / rates.odom_rate_hz;
  period_s_[kLidar] = 1.0 / rates.lidar_rate_hz;
  period_s_[kCamera] = 1.0 / rates.camera_rate_hz;
  restart(0.0);
}

void SensorSchedule::restart(double t0_s) {
  t0_s_ = t0_s;
  std::fill(n_, n_ + kStreams, int64_t{1});
}

double SensorSchedule::nextTime() const {
  double t = time(0);
  for (int s = 1; s < kStreams; ++s) t = std::min(t, time(s));
  return t;
}

SensorSchedule::Tick SensorSchedule::pop() {
  Tick tick;
  tick.time_s = nextTime();
  bool* due[kStreams] = {&tick.physics, &tick.odom, &tick.lidar, &tick.camera};
  for (int s = 0; s < kStreams; ++s) {
    if (time(s) - tick.time_s < kSameTickS) {
      *due[s] = true;
      ++n_[s];
    }
  }
  return tick;
}

}  // namespace uav_fusion_nav
