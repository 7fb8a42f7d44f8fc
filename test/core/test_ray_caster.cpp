#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <vector>

#include "test_helpers.h"
#include "uav_fusion_nav/core/ray_caster.h"
#include "uav_fusion_nav/core/rng.h"
#include "uav_fusion_nav/core/sensors.h"
#include "uav_fusion_nav/core/uav_world.h"

namespace uav_fusion_nav {
namespace {

using testing::box;
using testing::cylinder;

/// Casts a single ray (horizontal direction az, slope k) with the fan caster.
float castOne(const std::vector<Obstacle>& obs, double ox, double oy, double oz, double az,
              double k, double max_h = 100.0) {
  const double c = std::cos(az), s = std::sin(az);
  RayFan fan{1, 1, &c, &s, &k, false};
  float h;
  castFan(obs, ox, oy, oz, fan, max_h, &h);
  return h;
}

TEST(RayCaster, HorizontalRayHitsCylinderAndBoxAtAnalyticDistance) {
  EXPECT_NEAR(castOne({cylinder(5, 0, 1)}, 0, 0, 1.5, 0.0, 0.0), 4.0, 1e-5);
  // Off-centre: chord entry at x = 5 - sqrt(1 - 0.6^2) = 4.2.
  EXPECT_NEAR(castOne({cylinder(5, 0.6, 1)}, 0, 0, 1.5, 0.0, 0.0), 4.2, 1e-5);
  // Box 2 x 1 at (0, 4), ray along +y hits its lower face at y = 3.5.
  EXPECT_NEAR(castOne({box(0, 4, 2, 1, 0)}, 0, 0, 1.5, M_PI / 2, 0.0), 3.5, 1e-5);
  // Rotated 45 deg unit-square box at (3, 0): nearest corner at 3 - sqrt(2)/2.
  EXPECT_NEAR(castOne({box(3, 0, 1, 1, M_PI / 4)}, 0, 0, 1.5, 0.0, 0.0), 3.0 - std::sqrt(0.5),
              1e-5);
  EXPECT_TRUE(std::isinf(castOne({cylinder(5, 0, 1)}, 0, 0, 1.5, M_PI, 0.0)));  // behind
  EXPECT_TRUE(std::isinf(castOne({cylinder(5, 3, 1)}, 0, 0, 1.5, 0.0, 0.0)));   // beside
}

TEST(RayCaster, GroundTopFaceAndOverflight) {
  // Descending 45 deg from 1.5 m: the ground at 1.5 m.
  EXPECT_NEAR(castOne({}, 0, 0, 1.5, 0.0, -1.0), 1.5, 1e-6);
  // A 1 m tall cylinder at x in [3, 5], seen from 2 m high, slope -0.25: z(3) = 1.25 > 1, so the
  // ray crosses the top height at t = (1 - 2) / -0.25 = 4, inside [3, 5]: hits the top face.
  EXPECT_NEAR(castOne({cylinder(4, 0, 1, 1.0)}, 0, 0, 2.0, 0.0, -0.25), 4.0, 1e-5);
  // Slope -0.1: z(5) = 1.5 > 1 all across, passes over; the ground is at t = 20.
  EXPECT_NEAR(castOne({cylinder(4, 0, 1, 1.0)}, 0, 0, 2.0, 0.0, -0.1), 20.0, 1e-4);
  // Rising ray over a short obstacle sees nothing.
  EXPECT_TRUE(std::isinf(castOne({cylinder(4, 0, 1, 1.0)}, 0, 0, 1.5, 0.0, 0.2)));
  // Beyond max range reads +inf.
  EXPECT_TRUE(std::isinf(castOne({cylinder(50, 0, 1)}, 0, 0, 1.5, 0.0, 0.0, 10.0)));
}

TEST(RayCaster, NearestOfSeveralObstaclesWins) {
  const std::vector<Obstacle> obs = {cylinder(8, 0, 1), box(4, 0, 1, 1, 0), cylinder(6, 0, 0.5)};
  EXPECT_NEAR(castOne(obs, 0, 0, 1.5, 0.0, 0.0), 3.5, 1e-5);
}

/// The exact caster against ODE's own ray geoms on random worlds, for LiDAR-like and camera-like
/// rays (many elevations, including ground and top-face hits).
TEST(RayCaster, AgreesWithOdeRaysOnRandomWorlds) {
  UavConfig uc;
  UavWorld world(uc);
  Rng rng(42);
  int compared = 0, hits = 0;
  for (int trial = 0; trial < 20; ++trial) {
    std::vector<Obstacle> obs;
    for (int i = 0; i < 15; ++i) {
      const double x = rng.uniform(-9, 9), y = rng.uniform(-6, 6), h = rng.uniform(0.5, 4.0);
      if (rng.uniform() < 0.5) {
        obs.push_back(cylinder(x, y, rng.uniform(0.2, 1.0), h));
      } else {
        obs.push_back(
            box(x, y, rng.uniform(0.3, 2.0), rng.uniform(0.3, 2.0), rng.uniform(-3, 3), h));
      }
    }
    world.setObstacles(obs);
    const double ox = rng.uniform(-11, -9), oy = rng.uniform(-5, 5), oz = rng.uniform(1.0, 3.0);
    for (int k = 0; k < 200; ++k) {
      const double az = rng.uniform(-M_PI, M_PI), el = rng.uniform(-0.5, 0.3);
      const double slope = std::tan(el);
      const float h = castOne(obs, ox, oy, oz, az, slope, 60.0);
      const double d = std::cos(el);
      const double ode =
          world.castRay(ox, oy, oz, std::cos(az) * d, std::sin(az) * d, std::sin(el), 80.0);
      const double ours = std::isinf(h) ? std::numeric_limits<double>::infinity() : h / d;
      ++compared;
      if (std::isinf(ours) || ours > 60.0 / d) {
        EXPECT_TRUE(std::isinf(ode) || ode > 60.0 / d - 1e-3) << "trial " << trial << " ray " << k;
        continue;
      }
      ++hits;
      EXPECT_NEAR(ours, ode, 2e-4)
          << "trial " << trial << " ray " << k << " az " << az << " el " << el;
    }
  }
  EXPECT_EQ(compared, 4000);
  EXPECT_GT(hits, 2000);  // most rays hit an obstacle or the ground, so the comparison has teeth
}

TEST(Sensors, LidarSeesWallAtItsRangeOnEveryRingThatHitsIt) {
  LidarConfig c;
  c.noise_std_m = 0.0;
  c.azimuth_resolution_deg = 2.0;
  Lidar lidar(c);
  Rng rng(1);
  std::vector<LidarPoint> pts;
  // A wide, tall box 3 m ahead.
  lidar.render({box(3.5, 0, 1, 20, 0, 10)}, {0, 0, 1.5, 0}, rng, &pts);
  int ahead = 0;
  for (const auto& p : pts) {
    if (std::abs(std::atan2(p.y, p.x)) < 0.02 && p.intensity == 100.f) {
      EXPECT_NEAR(p.x, 3.0, 1e-4);
      ++ahead;
    }
  }
  // The two columns at +-1 deg straddle the heading; all 16 rings of each hit the wall (the -15 deg
  // ring would reach the ground only at 5.6 m, beyond the wall).
  EXPECT_EQ(ahead, 32);
}

TEST(Sensors, LidarNoiseAndDropoutStatistics) {
  LidarConfig c;
  c.noise_std_m = 0.05;
  c.dropout_prob = 0.25;
  c.rings = 1;
  c.elevation_min_deg = c.elevation_max_deg = 0.0;
  c.azimuth_resolution_deg = 0.1;
  Lidar lidar(c);
  Rng rng(7);
  std::vector<LidarPoint> pts;
  // A square room of walls 5 m from the origin.
  const std::vector<Obstacle> room = {box(5.5, 0, 1, 30, 0, 10), box(-5.5, 0, 1, 30, 0, 10),
                                      box(0, 5.5, 30, 1, 0, 10), box(0, -5.5, 30, 1, 0, 10)};
  double sum = 0, sum2 = 0;
  int n = 0;
  for (int rep = 0; rep < 5; ++rep) {
    lidar.render(room, {0, 0, 1.5, 0}, rng, &pts);
    for (const auto& p : pts) {
      const double a = std::atan2(p.y, p.x);
      const double expected = 5.0 / std::max(std::abs(std::cos(a)), std::abs(std::sin(a)));
      const double err = std::hypot(p.x, p.y) - expected;
      sum += err;
      sum2 += err * err;
      ++n;
    }
  }
  const int rays = 5 * c.columns();
  EXPECT_NEAR(static_cast<double>(n) / rays, 0.75, 0.02);  // dropout
  const double mean = sum / n, std = std::sqrt(sum2 / n - mean * mean);
  EXPECT_NEAR(mean, 0.0, 0.003);
  EXPECT_NEAR(std, 0.05, 0.003);
}

TEST(Sensors, DepthCameraReportsOpticalDepthAndInvalidPixels) {
  DepthCameraConfig c;
  c.width = 32;
  c.height = 24;
  DepthCamera cam(c);
  Rng rng(1);
  std::vector<float> depth(c.width * c.height);
  // A wall 4 m ahead, perpendicular to the optical axis: every pixel that sees it reads z = 4.
  cam.render({box(4.5, 0, 1, 40, 0, 20)}, {0, 0, 1.5, 0}, rng, depth.data());
  int wall = 0, ground = 0;
  for (int v = 0; v < c.height; ++v) {
    for (int u = 0; u < c.width; ++u) {
      const float z = depth[v * c.width + u];
      if (std::abs(z - 4.0f) < 1e-4)
        ++wall;
      else if (z > 0.f && z < 4.0f)
        ++ground;  // lower rows see the floor before the wall
    }
  }
  EXPECT_GT(wall, c.width * c.height / 2);
  EXPECT_GT(ground, 0);
  // Nothing within range: the sky reads 0 (invalid), like a D435.
  cam.render({}, {0, 0, 100.0, 0}, rng, depth.data());
  for (float z : depth) EXPECT_EQ(z, 0.f);
}

}  // namespace
}  // namespace uav_fusion_nav
