#include "uav_fusion_nav/core/ray_caster.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace uav_fusion_nav {

void castFan(const std::vector<Obstacle>& obstacles, double ox, double oy, double oz,
             const RayFan& fan, double max_horizontal_m, float* h_out) {
  constexpr float kInf = std::numeric_limits<float>::infinity();
  for (int c = 0; c < fan.columns; ++c) {
    const double dx = fan.cos_az[c], dy = fan.sin_az[c];
    float* h = h_out + static_cast<size_t>(c) * fan.rows;
    // The ground, for rays that descend.
    for (int r = 0; r < fan.rows; ++r) {
      const double k = fan.slope(c, r);
      h[r] = (k < 0.0 && oz >= 0.0) ? static_cast<float>(oz / -k) : kInf;
    }
    for (const Obstacle& o : obstacles) {
      // Broad phase: the footprint's bounding circle must touch the ray's half-line.
      const double rx = o.x_m - ox, ry = o.y_m - oy, rb = o.boundingRadius();
      if (std::abs(dx * ry - dy * rx) > rb || dx * rx + dy * ry < -rb) continue;
      double t_in, t_out;
      if (!intersectFootprint(o, ox, oy, dx, dy, &t_in, &t_out)) continue;
      t_in = std::max(t_in, 0.0);
      if (t_in > max_horizontal_m) continue;
      for (int r = 0; r < fan.rows; ++r) {
        const double k = fan.slope(c, r);
        const double z_in = oz + k * t_in;
        double hit;
        if (z_in >= 0.0 && z_in <= o.height_m) {
          hit = t_in;  // the side wall
        } else if (z_in > o.height_m && k < 0.0) {
          const double t_top = (o.height_m - oz) / k;  // crosses the top face's height
          if (t_top > t_out) continue;
          hit = std::max(t_top, t_in);
        } else {
          continue;  // passes above, or reached the ground first
        }
        h[r] = std::min(h[r], static_cast<float>(hit));
      }
    }
    for (int r = 0; r < fan.rows; ++r) {
      if (h[r] > max_horizontal_m) h[r] = kInf;
    }
  }
}

}  // namespace uav_fusion_nav
