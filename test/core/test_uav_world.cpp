#include <gtest/gtest.h>

#include <cmath>

#include "test_helpers.h"
#include "uav_fusion_nav/core/config_error.h"
#include "uav_fusion_nav/core/rng.h"
#include "uav_fusion_nav/core/uav_world.h"

namespace uav_fusion_nav {
namespace {

TEST(UavWorld, OdeRealisesTheDiscreteKinematicModel) {
  UavConfig c;
  UavWorld world(c);
  world.resetUav(1.0, -2.0, 0.3);
  UavState model = world.state();
  Rng rng(3);
  for (int k = 0; k < 400; ++k) {
    const double v = rng.uniform(-1.5, 1.5), w = rng.uniform(-1.5, 1.5);  // beyond the limits too
    world.step(v, w);
    model = predictStep(c, model, v, w);
    const UavState s = world.state();
    ASSERT_NEAR(s.x_m, model.x_m, 1e-6) << "step " << k;
    ASSERT_NEAR(s.y_m, model.y_m, 1e-6) << "step " << k;
    ASSERT_NEAR(wrapAngle(s.yaw_rad - model.yaw_rad), 0.0, 1e-6) << "step " << k;
    ASSERT_NEAR(s.v_mps, model.v_mps, 1e-6) << "step " << k;
    ASSERT_NEAR(s.w_radps, model.w_radps, 1e-6) << "step " << k;
  }
}

TEST(UavWorld, SpeedsRespectLimitsAndAccelerationLimits) {
  UavConfig c;
  UavWorld world(c);
  world.resetUav(0, 0, 0);
  double v_prev = 0, w_prev = 0;
  for (int k = 0; k < 20; ++k) {
    world.step(5.0, -5.0);  // far beyond v_max and w_max
    const UavState s = world.state();
    EXPECT_LE(std::abs(s.v_mps), c.v_max_mps + 1e-9);
    EXPECT_LE(std::abs(s.w_radps), c.w_max_radps + 1e-9);
    EXPECT_LE(std::abs(s.v_mps - v_prev), c.accel_max_mps2 * c.dt_s + 1e-9);
    EXPECT_LE(std::abs(s.w_radps - w_prev), c.yaw_accel_max_radps2 * c.dt_s + 1e-9);
    v_prev = s.v_mps;
    w_prev = s.w_radps;
  }
  EXPECT_NEAR(v_prev, c.v_max_mps, 1e-9);
  EXPECT_NEAR(w_prev, -c.w_max_radps, 1e-9);
}

TEST(UavWorld, StraightFlightCoversSpeedTimesTime) {
  UavConfig c;
  UavWorld world(c);
  world.resetUav(0, 0, M_PI / 2);  // facing +y
  for (int k = 0; k < 50; ++k) world.step(1.0, 0.0);
  const UavState s = world.state();
  // 5 s at 1 m/s minus the ramp-up (0.5 s to full speed at 2 m/s^2 in 0.1 s steps: 0.2 m lost).
  EXPECT_NEAR(s.x_m, 0.0, 1e-9);
  EXPECT_NEAR(s.y_m, 5.0 - 0.2, 1e-6);
}

TEST(UavWorld, OdeContactWithObstacleIsReported) {
  UavConfig c;
  UavWorld world(c);
  world.setObstacles({testing::cylinder(1.0, 0.0, 0.5)});
  world.resetUav(0, 0, 0);  // 0.5 m from the surface, sphere radius 0.3: free
  EXPECT_FALSE(world.step(0.0, 0.0));
  bool contact = false;
  for (int k = 0; k < 10 && !contact; ++k) contact = world.step(1.0, 0.0);
  EXPECT_TRUE(contact);
  EXPECT_LT(world.state().x_m, 0.4);  // reported as soon as the sphere touches (x > 0.2)
}

TEST(UavWorld, InvalidConfigIsRefused) {
  UavConfig c;
  c.dt_s = 0.0;
  EXPECT_THROW(UavWorld{c}, ConfigError);
  c = UavConfig{};
  c.altitude_m = 0.1;  // below the body radius
  EXPECT_THROW(UavWorld{c}, ConfigError);
}

}  // namespace
}  // namespace uav_fusion_nav
