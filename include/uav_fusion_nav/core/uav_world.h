// The UAV and its obstacles in ODE: a rigid body held at constant altitude by a plane-2D joint,
// driven by the joint's velocity motors under acceleration limits, and ODE collision geoms for the
// obstacles (contact with the UAV's sphere ends the episode).
#pragma once

#include <ode/ode.h>

#include <vector>

#include "uav_fusion_nav/core/config_fields.h"
#include "uav_fusion_nav/core/geometry.h"

namespace uav_fusion_nav {

struct UavConfig {
  double mass_kg = 1.5;               //!< kilograms
  double radius_m = 0.3;              //!< metres, collision sphere
  double altitude_m = 1.5;            //!< metres above the ground, held constant
  double v_max_mps = 1.0;             //!< m/s, |commanded forward speed| limit (paper eq. 2)
  double w_max_radps = 1.0;           //!< rad/s, |commanded yaw rate| limit
  double accel_max_mps2 = 2.0;        //!< m/s^2, forward acceleration limit of the low-level loop
  double yaw_accel_max_radps2 = 4.0;  //!< rad/s^2, yaw acceleration limit
  double dt_s = 0.1;                  //!< seconds per physics step
  int steps_per_decision = 4;         //!< physics steps one action is held for (0.4 s decisions)
  /// s: first-order lag of the velocity loop (0: it reaches the rate-limited target in one step)
  double velocity_lag_s = 0.0;
  /// s: a command takes effect this long after it is given (rounded to physics steps; the
  /// vehicle holds zero before the first one arrives)
  double command_delay_s = 0.0;
  void validate() const;
  /// Physics steps of command delay.
  int commandDelaySteps() const;
  double decisionPeriod() const { return dt_s * steps_per_decision; }
};
/// The UAV's numeric fields, once (uav.KEY in the sim config): its validation and parser iterate
/// these tables; altitude_m is bounded below by radius_m.
inline constexpr NumberField<UavConfig> kUavFields[] = {
    {"mass_kg", &UavConfig::mass_kg, 0.01, 1000.0, "kg"},
    {"radius_m", &UavConfig::radius_m, 0.01, 5.0, "m"},
    {"altitude_m", &UavConfig::altitude_m, 0.0, 100.0, "m", Bound::kClosed, &UavConfig::radius_m},
    {"v_max_mps", &UavConfig::v_max_mps, 0.01, 50.0, "m/s"},
    {"w_max_radps", &UavConfig::w_max_radps, 0.01, 20.0, "rad/s"},
    {"accel_max_mps2", &UavConfig::accel_max_mps2, 0.01, 100.0, "m/s^2"},
    {"yaw_accel_max_radps2", &UavConfig::yaw_accel_max_radps2, 0.01, 100.0, "rad/s^2"},
    {"dt_s", &UavConfig::dt_s, 0.001, 1.0, "s"},
    {"velocity_lag_s", &UavConfig::velocity_lag_s, 0.0, 10.0, "s"},
    {"command_delay_s", &UavConfig::command_delay_s, 0.0, 10.0, "s"},
};
inline constexpr NumberField<UavConfig, int> kUavIntFields[] = {
    {"steps_per_decision", &UavConfig::steps_per_decision, 1, 1000, "1"},
};

/// Planar state of the UAV: position (m), yaw (rad), forward speed (m/s), yaw rate (rad/s).
struct UavState {
  double x_m = 0, y_m = 0, yaw_rad = 0, v_mps = 0, w_radps = 0;
};

/// One physics step of the discrete model that the ODE body realises: speeds move toward the
/// (clamped) command, lagged by velocity_lag_s where set, by at most accel * dt, then
/// x += v' cos(yaw) dt, yaw += w' dt. Planners that
/// roll out trajectories (DWA, the safety filter) use this; test_uav_world checks ODE against it.
UavState predictStep(const UavConfig& c, const UavState& s, double v_cmd, double w_cmd);

class UavWorld {
 public:
  explicit UavWorld(const UavConfig& config);
  ~UavWorld();
  UavWorld(const UavWorld&) = delete;
  UavWorld& operator=(const UavWorld&) = delete;

  /// Replaces the obstacle geoms (and keeps the ground plane at z = 0): `obstacles` static,
  /// `moving` on kinematic bodies, placed where they stand (moveObstacle moves them).
  void setObstacles(const std::vector<Obstacle>& obstacles,
                    const std::vector<Obstacle>& moving = {});
  /// Puts moving obstacle `k` (in setObstacles' `moving`) at (x, y) with velocity (vx, vy),
  /// world frame, m and m/s.
  void moveObstacle(size_t k, double x_m, double y_m, double vx_mps, double vy_mps);
  /// Puts the UAV at rest at (x, y) with heading yaw.
  void resetUav(double x_m, double y_m, double yaw_rad);
  /// One physics step toward the command (clamped to the limits). Returns true on ODE contact
  /// between the UAV's sphere and an obstacle: advance(), then contact().
  bool step(double v_cmd, double w_cmd);
  /// One physics step toward the command, the body also pushed at (push_x, push_y) m/s (world
  /// frame: the velocity a disturbance adds, which the loop does not track as its own).
  void advance(double v_cmd, double w_cmd, double push_x_mps, double push_y_mps);
  /// Whether the UAV's sphere touches an obstacle now.
  bool contact() const;
  UavState state() const;
  double altitude() const { return config_.altitude_m; }

  /// ODE's own ray cast (world frame, unit direction): distance to the first obstacle or ground
  /// hit, +inf if none within max_length_m. For validating the exact caster, not for speed.
  double castRay(double ox, double oy, double oz, double dx, double dy, double dz,
                 double max_length_m) const;

 private:
  UavConfig config_;
  dWorldID world_ = nullptr;
  dThreadingImplementationID threading_ = nullptr;
  dSpaceID space_ = nullptr;
  dBodyID body_ = nullptr;
  dGeomID uav_geom_ = nullptr;
  dGeomID ground_ = nullptr;
  dJointID plane_ = nullptr;
  struct MovingGeom {
    dBodyID body;
    dGeomID geom;
    double z;  // ODE z of the centre
  };
  void clearMoving();
  std::vector<dGeomID> obstacle_geoms_;
  std::vector<MovingGeom> moving_;
  double v_ = 0.0;           // realised forward speed of the last step (m/s)
  double push_along_ = 0.0;  // the last step's push along the heading (m/s)
};

}  // namespace uav_fusion_nav
