#include "uav_fusion_nav/core/disturbances.h"

#include <cmath>
#include <limits>

namespace uav_fusion_nav {

void WindConfig::validate() const { validateFields(kWindFields, *this, "wind."); }

void OdometryDriftConfig::validate() const {
  validateFields(kOdometryDriftFields, *this, "odometry.");
}

GaussMarkov::GaussMarkov(double intensity, double tau_s, double dt_s) {
  if (tau_s <= 0.0) {  // random walk: variance intensity^2 t
    phi_ = 1.0;
    q_ = intensity * std::sqrt(dt_s);
  } else {  // exact discretisation of dx = -x / tau dt + intensity dW
    phi_ = std::exp(-dt_s / tau_s);
    q_ = intensity * std::sqrt(0.5 * tau_s * (1.0 - phi_ * phi_));
  }
}

double GaussMarkov::stationaryStd() const {
  if (phi_ >= 1.0) return q_ > 0.0 ? std::numeric_limits<double>::infinity() : 0.0;
  return q_ / std::sqrt(1.0 - phi_ * phi_);
}

WindProcess::WindProcess(const WindConfig& config, double mass_kg, double dt_s)
    : config_(config),
      mass_kg_(mass_kg),
      decay_(std::exp(-dt_s / config.rejection_time_s)),
      // gusts of standard deviation gust_std: intensity gust_std sqrt(2 / tau)
      gust_x_(config.gust_std_mps * std::sqrt(2.0 / config.gust_time_s), config.gust_time_s, dt_s),
      gust_y_(config.gust_std_mps * std::sqrt(2.0 / config.gust_time_s), config.gust_time_s, dt_s) {
  config_.validate();
}

void WindProcess::reset(Rng& rng) {
  const double direction = rng.uniform(-3.14159265358979323846, 3.14159265358979323846);
  mean_x_ = config_.mean_mps * std::cos(direction);
  mean_y_ = config_.mean_mps * std::sin(direction);
  gust_x_.reset(config_.gust_std_mps * rng.normal());
  gust_y_.reset(config_.gust_std_mps * rng.normal());
  drift_x_ = drift_y_ = 0.0;
}

void WindProcess::step(Rng& rng) {
  gust_x_.step(rng);
  gust_y_.step(rng);
  // dv/dt = a - v / tau_r with the step's acceleration a = drag w / m held: exact over dt.
  const double gain = config_.drag_kg_s / mass_kg_ * config_.rejection_time_s * (1.0 - decay_);
  drift_x_ = decay_ * drift_x_ + gain * windX();
  drift_y_ = decay_ * drift_y_ + gain * windY();
}

OdometryDrift::OdometryDrift(const OdometryDriftConfig& config, double dt_s)
    : config_(config),
      x_(config.position_walk_m_sqrt_s, config.correlation_time_s, dt_s),
      y_(config.position_walk_m_sqrt_s, config.correlation_time_s, dt_s),
      yaw_(config.yaw_walk_rad_sqrt_s, config.correlation_time_s, dt_s) {
  config_.validate();
}

void OdometryDrift::reset() {
  x_.reset(0.0);
  y_.reset(0.0);
  yaw_.reset(0.0);
}

void OdometryDrift::step(Rng& rng) {
  x_.step(rng);
  y_.step(rng);
  yaw_.step(rng);
}

}  // namespace uav_fusion_nav
