// Perception can see what the policy must avoid: a thin pole (radius 0.05 m) at 1-8 m and low
// obstacles whose top is just above flight altitude, or between it and the UAV's underside, show
// up in the policy's LiDAR bins (after down-sampling) at their true range and bearing, with the
// shipped sensor configuration.
#include <gtest/gtest.h>

#include <cmath>

#include "test_helpers.h"

namespace uav_fusion_nav {
namespace {

using testing::cylinder;

/// The bin of the shipped 128-bin layout that holds body-frame bearing `bearing_rad`.
int binOf(const SimConfig& cfg, double bearing_rad) {
  const double width = 2.0 * M_PI / cfg.lidar_bins.num_bins;
  double a = bearing_rad - cfg.lidar_bins.angle_min_rad;
  a = std::fmod(a + 4.0 * M_PI, 2.0 * M_PI);
  return static_cast<int>(a / width) % cfg.lidar_bins.num_bins;
}

/// Puts one cylinder at range `d` and bearing 30 deg left of the UAV's heading (the UAV at the
/// origin, heading +x to the goal) and returns the bins in metres.
std::vector<float> binsWith(const SimConfig& cfg, double d, double radius, double height) {
  const double b = 30.0 * M_PI / 180.0;
  Scenario s = testing::fixedScenario({cylinder(d * std::cos(b), d * std::sin(b), radius, height)},
                                      0.0, 0.0, 10.0, 0.0);
  Simulator sim(cfg, s);
  sim.reset(0, 0);
  return sim.observationBuilder().binsM();
}

TEST(Perception, ThinPoleIsInTheLidarBinsFromOneToEightMetres) {
  const SimConfig cfg = testing::noiselessConfig();
  const int bin = binOf(cfg, 30.0 * M_PI / 180.0);
  for (double d = 1.0; d <= 8.0 + 1e-9; d += 0.25) {
    const std::vector<float> bins = binsWith(cfg, d, 0.05, 5.0);
    // The pole's bin (or its neighbour, at a bin edge) reads its surface range.
    const float r =
        std::min({bins[bin], bins[(bin + 1) % bins.size()], bins[(bin + 127) % bins.size()]});
    EXPECT_NEAR(r, d - 0.05, 0.05) << "pole at " << d << " m";
  }
}

TEST(Perception, LowObstaclesAreInTheLidarBins) {
  const SimConfig cfg = testing::noiselessConfig();
  ASSERT_DOUBLE_EQ(cfg.uav.altitude_m, 1.5);
  const int bin = binOf(cfg, 30.0 * M_PI / 180.0);
  // 1.6 m: top just above flight altitude; 1.3 m: below it, but above the UAV's underside
  // (altitude - radius = 1.2 m), so the sphere would hit it.
  for (double height : {1.6, 1.3}) {
    for (double d = 1.5; d <= 8.0 + 1e-9; d += 0.5) {
      const std::vector<float> bins = binsWith(cfg, d, 0.3, height);
      const float r =
          std::min({bins[bin], bins[(bin + 1) % bins.size()], bins[(bin + 127) % bins.size()]});
      EXPECT_LT(r, d) << "height " << height << " m at " << d << " m";
      EXPECT_GT(r, d - 0.3 - 0.1) << "height " << height << " m at " << d << " m";
    }
  }
}

TEST(Perception, AnObstacleBelowTheUavIsNotAnObstacle) {
  // A 0.8 m block cannot touch the UAV at 1.5 m (underside 1.2 m) and must not read as one: the
  // bins' height band starts at altitude - 0.5 m.
  const SimConfig cfg = testing::noiselessConfig();
  const std::vector<float> bins = binsWith(cfg, 3.0, 0.3, 0.8);
  for (float r : bins) EXPECT_FLOAT_EQ(r, static_cast<float>(cfg.lidar_bins.max_range_m));
}

}  // namespace
}  // namespace uav_fusion_nav
