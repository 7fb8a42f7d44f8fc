// Obstacles as vertical prisms standing on the ground, and exact 2-D ray intersection with them.
#pragma once

#include <cmath>
#include <string>

namespace uav_fusion_nav {

/// Velocity command in physical units: forward speed (m/s) and yaw rate (rad/s, positive left).
struct VelocityCommand {
  double v_mps = 0.0, w_radps = 0.0;
};

enum class ObstacleShape { kCylinder, kBox };

/// A vertical prism on the ground (z from 0 to height_m), world frame (ENU, metres, radians).
struct Obstacle {
  ObstacleShape shape = ObstacleShape::kCylinder;
  double x_m = 0.0, y_m = 0.0;  //!< metres, centre of the footprint
  double radius_m = 0.5;        //!< metres, cylinders
  double size_x_m = 1.0;        //!< metres, box extent along its own x axis
  double size_y_m = 1.0;        //!< metres, box extent along its own y axis
  double yaw_rad = 0.0;         //!< radians, box orientation
  double height_m = 5.0;        //!< metres, top of the prism

  /// Radius of the smallest circle around (x_m, y_m) containing the footprint.
  double boundingRadius() const {
    return shape == ObstacleShape::kCylinder ? radius_m : 0.5 * std::hypot(size_x_m, size_y_m);
  }
  /// Signed horizontal distance from (px, py) to the footprint boundary (negative inside).
  double signedDistance(double px, double py) const;
};

const char* shapeName(ObstacleShape shape);

/// Intersects the 2-D ray p + t * (dx, dy), |(dx, dy)| = 1, with the obstacle's footprint.
/// Returns false if it misses; otherwise the entry and exit parameters (t_in may be negative when
/// the origin is inside the footprint).
bool intersectFootprint(const Obstacle& o, double px, double py, double dx, double dy, double* t_in,
                        double* t_out);

/// Wraps an angle to [-pi, pi).
inline double wrapAngle(double a) {
  constexpr double kPi = 3.14159265358979323846;
  a = std::fmod(a + kPi, 2.0 * kPi);
  if (a < 0) a += 2.0 * kPi;
  return a - kPi;
}

}  // namespace uav_fusion_nav
