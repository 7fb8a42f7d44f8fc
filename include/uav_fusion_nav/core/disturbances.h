// Disturbances of the world outside the paper, as random processes the simulator steps once per
// physics step: wind (a mean plus Ornstein-Uhlenbeck gusts, as a force the velocity loop must
// fight) and odometry drift (a random walk or Gauss-Markov error between the true pose and the
// one the stack's odometry reports, as GPS or VIO drift). All default off: a process whose
// parameters are zero draws nothing, so episodes without it are today's to the last bit.
#pragma once

#include "uav_fusion_nav/core/config_fields.h"
#include "uav_fusion_nav/core/rng.h"

namespace uav_fusion_nav {

/// Wind over the arena (uniform in space): a mean of `mean_mps` from a direction drawn per
/// episode, plus gusts, an Ornstein-Uhlenbeck process per horizontal axis. It pushes the body
/// with force drag_kg_s x wind velocity; the velocity loop cancels the velocity this force adds
/// with time constant rejection_time_s (a proportional loop: a steady wind W leaves a steady
/// drift of drag x W x rejection_time / mass).
struct WindConfig {
  double mean_mps = 0.0;          //!< m/s, mean wind speed (0: no mean wind)
  double gust_std_mps = 0.0;      //!< m/s, standard deviation of the gusts per axis (0: none)
  double gust_time_s = 2.0;       //!< s, correlation time of the gusts
  double drag_kg_s = 0.3;         //!< kg/s, force per m/s of wind
  double rejection_time_s = 0.5;  //!< s, time constant of the velocity loop against a push
  void validate() const;
  bool enabled() const { return mean_mps > 0.0 || gust_std_mps > 0.0; }
};
inline constexpr NumberField<WindConfig> kWindFields[] = {
    {"mean_mps", &WindConfig::mean_mps, 0.0, 30.0, "m/s"},
    {"gust_std_mps", &WindConfig::gust_std_mps, 0.0, 20.0, "m/s"},
    {"gust_time_s", &WindConfig::gust_time_s, 0.01, 1000.0, "s"},
    {"drag_kg_s", &WindConfig::drag_kg_s, 0.0, 100.0, "kg/s"},
    {"rejection_time_s", &WindConfig::rejection_time_s, 0.001, 100.0, "s"},
};

/// The odometry's error: position (per horizontal axis) and yaw follow a random walk of the
/// given intensity (correlation_time_s 0) or a first-order Gauss-Markov process with that
/// correlation time (stationary standard deviation intensity x sqrt(correlation_time / 2); PX4's
/// GPS model: 60 s). It starts at zero each episode.
struct OdometryDriftConfig {
  double position_walk_m_sqrt_s = 0.0;  //!< m/sqrt(s), random-walk intensity per axis
  double yaw_walk_rad_sqrt_s = 0.0;     //!< rad/sqrt(s), random-walk intensity of the heading
  double correlation_time_s = 0.0;      //!< s, 0 = a pure random walk
  void validate() const;
  bool enabled() const { return position_walk_m_sqrt_s > 0.0 || yaw_walk_rad_sqrt_s > 0.0; }
};
inline constexpr NumberField<OdometryDriftConfig> kOdometryDriftFields[] = {
    {"position_walk_m_sqrt_s", &OdometryDriftConfig::position_walk_m_sqrt_s, 0.0, 10.0,
     "m/sqrt(s)"},
    {"yaw_walk_rad_sqrt_s", &OdometryDriftConfig::yaw_walk_rad_sqrt_s, 0.0, 1.0, "rad/sqrt(s)"},
    {"correlation_time_s", &OdometryDriftConfig::correlation_time_s, 0.0, 1e5, "s"},
};

/// A scalar first-order Gauss-Markov process (a random walk when tau is 0), stepped exactly.
class GaussMarkov {
 public:
  GaussMarkov() = default;
  /// `intensity` per sqrt(second); `tau_s` 0 = random walk; `dt_s` the step.
  GaussMarkov(double intensity, double tau_s, double dt_s);
  /// Starts at `x0`.
  void reset(double x0) { x_ = x0; }
  double step(Rng& rng) { return x_ = phi_ * x_ + q_ * rng.normal(); }
  double value() const { return x_; }
  /// The stationary standard deviation (infinite for a random walk).
  double stationaryStd() const;

 private:
  double phi_ = 1.0, q_ = 0.0, x_ = 0.0;
};

/// The wind's state over one episode: its velocity (mean + gusts) and the drift velocity it has
/// added to the body that the velocity loop has not cancelled yet.
class WindProcess {
 public:
  WindProcess(const WindConfig& config, double mass_kg, double dt_s);
  /// A new episode: the mean's direction, the gusts drawn from their stationary distribution, no
  /// drift yet.
  void reset(Rng& rng);
  /// One physics step: the gusts move, then the drift responds to the step's force.
  void step(Rng& rng);
  double windX() const { return mean_x_ + gust_x_.value(); }  //!< m/s, world frame
  double windY() const { return mean_y_ + gust_y_.value(); }  //!< m/s
  double driftX() const { return drift_x_; }                  //!< m/s, velocity added to the body
  double driftY() const { return drift_y_; }                  //!< m/s
  const WindConfig& config() const { return config_; }

 private:
  WindConfig config_;
  double mass_kg_, decay_;
  double mean_x_ = 0.0, mean_y_ = 0.0, drift_x_ = 0.0, drift_y_ = 0.0;
  GaussMarkov gust_x_, gust_y_;
};

/// The odometry's error over one episode: position offsets (m) and heading offset (rad) added to
/// the truth.
class OdometryDrift {
 public:
  OdometryDrift(const OdometryDriftConfig& config, double dt_s);
  void reset();
  void step(Rng& rng);
  double dx() const { return x_.value(); }
  double dy() const { return y_.value(); }
  double dyaw() const { return yaw_.value(); }

 private:
  OdometryDriftConfig config_;
  GaussMarkov x_, y_, yaw_;
};

}  // namespace uav_fusion_nav
