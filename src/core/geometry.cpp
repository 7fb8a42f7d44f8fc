#include "uav_fusion_nav/core/geometry.h"

#include <algorithm>
#include <limits>

namespace uav_fusion_nav {

const char* shapeName(ObstacleShape shape) {
  return shape == ObstacleShape::kCylinder ? "cylinder" : "box";
}

double Obstacle::signedDistance(double px, double py) const {
  const double rx = px - x_m, ry = py - y_m;
  if (shape == ObstacleShape::kCylinder) return std::hypot(rx, ry) - radius_m;
  const double c = std::cos(yaw_rad), s = std::sin(yaw_rad);
  const double lx = std::abs(c * rx + s * ry) - 0.5 * size_x_m;
  const double ly = std::abs(-s * rx + c * ry) - 0.5 * size_y_m;
  const double outside = std::hypot(std::max(lx, 0.0), std::max(ly, 0.0));
  return outside + std::min(std::max(lx, ly), 0.0);
}

bool intersectFootprint(const Obstacle& o, double px, double py, double dx, double dy, double* t_in,
                        double* t_out) {
  const double rx = px - o.x_m, ry = py - o.y_m;
  if (o.shape == ObstacleShape::kCylinder) {
    // |r + t d|^2 = R^2, |d| = 1
    const double b = rx * dx + ry * dy;
    const double c = rx * rx + ry * ry - o.radius_m * o.radius_m;
    const double disc = b * b - c;
    if (disc < 0.0) return false;
    const double sq = std::sqrt(disc);
    *t_in = -b - sq;
    *t_out = -b + sq;
    return *t_out >= 0.0;
  }
  // Slab test in the box frame.
  const double c = std::cos(o.yaw_rad), s = std::sin(o.yaw_rad);
  const double lp[2] = {c * rx + s * ry, -s * rx + c * ry};
  const double ld[2] = {c * dx + s * dy, -s * dx + c * dy};
  const double half[2] = {0.5 * o.size_x_m, 0.5 * o.size_y_m};
  double lo = -std::numeric_limits<double>::infinity();
  double hi = std::numeric_limits<double>::infinity();
  for (int k = 0; k < 2; ++k) {
    if (std::abs(ld[k]) < 1e-12) {
      if (std::abs(lp[k]) > half[k]) return false;
      continue;
    }
    double t0 = (-half[k] - lp[k]) / ld[k];
    double t1 = (half[k] - lp[k]) / ld[k];
    if (t0 > t1) std::swap(t0, t1);
    lo = std::max(lo, t0);
    hi = std::min(hi, t1);
    if (lo > hi) return false;
  }
  *t_in = lo;
  *t_out = hi;
  return hi >= 0.0;
}

}  // namespace uav_fusion_nav
