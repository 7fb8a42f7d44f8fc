// Exact ray casting against vertical prisms on a ground plane.
//
// Every obstacle is a vertical prism, the ground is the plane z = 0 and the sensors are level, so
// all rays that share a horizontal direction (a LiDAR azimuth column, a pinhole camera's pixel
// column) cross the same 2-D footprint intervals. One 2-D intersection per (column, obstacle)
// serves every elevation in the column: this is what makes the simulator fast. test_ray_caster
// checks it against ODE's own ray geoms on the same world.
#pragma once

#include <vector>

#include "uav_fusion_nav/core/geometry.h"

namespace uav_fusion_nav {

/// A fan of rays from one origin: column c points along the world-frame horizontal unit vector
/// (cos_az[c], sin_az[c]); ray (c, r) rises by slope(c, r) metres per metre of horizontal travel.
struct RayFan {
  int columns = 0;
  int rows = 0;
  const double* cos_az = nullptr;  //!< [columns]
  const double* sin_az = nullptr;  //!< [columns]
  const double* slopes = nullptr;  //!< [rows] if !slopes_per_column, else [columns * rows]
  bool slopes_per_column = false;
  double slope(int c, int r) const { return slopes[slopes_per_column ? c * rows + r : r]; }
};

/// Casts the fan from (ox, oy, oz) against `obstacles` and the ground. Writes, for ray (c, r), the
/// horizontal distance in metres to the first surface hit into h_out[c * rows + r], or +inf when
/// nothing lies within max_horizontal_m. Allocation-free.
void castFan(const std::vector<Obstacle>& obstacles, double ox, double oy, double oz,
             const RayFan& fan, double max_horizontal_m, float* h_out);

}  // namespace uav_fusion_nav
