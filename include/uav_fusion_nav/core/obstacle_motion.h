// Moving obstacles: the trajectory of one obstacle as a function of episode time, so that every
// sensor, the ODE world, the collision judge and the oracle read the same position at the same
// instant (and the oracle any future one). Two primitives cover the scenario keys' motions:
// a shuttle (constant velocity, reflecting inside an oriented rectangle: bounce, crossing, head-on,
// overtaking) and random waypoints (straight legs to uniform points of a region, a speed drawn per
// leg). Both are deterministic: the waypoints come from the episode's own random stream.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#include "uav_fusion_nav/core/rng.h"

namespace uav_fusion_nav {

/// Position and velocity of a moving obstacle's footprint centre, world frame (m, m/s).
struct MotionState {
  double x_m = 0.0, y_m = 0.0, vx_mps = 0.0, vy_mps = 0.0;
};

class ObstacleMotion {
 public:
  enum class Kind { kShuttle, kWaypoints };

  /// Constant velocity (vu, vn) in the frame (centre, unit axis (ux, uy), normal (-uy, ux)),
  /// reflecting at |u| = half_u and |n| = half_n; starts at (u0, n0) of that frame.
  static ObstacleMotion shuttle(size_t obstacle, double cx, double cy, double ux, double uy,
                                double half_u, double half_n, double u0, double n0, double vu,
                                double vn);
  /// Straight legs from (x0, y0) to uniform points of [x_min, x_max] x [y_min, y_max], each at a
  /// speed uniform in [speed_lo, speed_hi], drawn from `rng` as the legs are needed.
  static ObstacleMotion waypoints(size_t obstacle, double x0, double y0, double x_min, double x_max,
                                  double y_min, double y_max, double speed_lo, double speed_hi,
                                  const Rng& rng);

  /// The state at `t_s` seconds after the episode's start (t_s < 0 reads as 0). Waypoint legs are
  /// drawn on first need, in order, so the result does not depend on which times were asked
  /// before: the oracle may look ahead without changing what the sensors see.
  MotionState at(double t_s) const;

  Kind kind() const { return kind_; }
  /// Index of the obstacle in Episode::obstacles that this trajectory moves.
  size_t obstacle() const { return obstacle_; }
  /// m/s, the largest speed the trajectory reaches.
  double maxSpeed() const;

 private:
  struct Leg {
    double t0_s, x0, y0, vx, vy, duration_s;
  };
  void extendTo(double t_s) const;

  Kind kind_ = Kind::kShuttle;
  size_t obstacle_ = 0;
  // shuttle
  double cx_ = 0, cy_ = 0, ux_ = 1, uy_ = 0, half_u_ = 0, half_n_ = 0, u0_ = 0, n0_ = 0, vu_ = 0,
         vn_ = 0;
  // waypoints: the legs drawn so far (an episode's trajectory, a cache of a pure function of time)
  double x_min_ = 0, x_max_ = 0, y_min_ = 0, y_max_ = 0, speed_lo_ = 0, speed_hi_ = 0;
  mutable Rng rng_;
  mutable std::vector<Leg> legs_;
};

/// Reflects `p0 + v t` into [-half, half] (a triangle wave); `v_out` gets the signed velocity.
double reflectInto(double p0, double v, double t, double half, double* v_out);

}  // namespace uav_fusion_nav
