#include <gtest/gtest.h>

#include <cmath>

#include "uav_fusion_nav/core/config_error.h"
#include "uav_fusion_nav/core/sensor_schedule.h"

namespace uav_fusion_nav {
namespace {

TEST(SensorSchedule, EachStreamAtItsRateOnItsOwnGridPhysicsFirst) {
  SensorSchedule s(0.1, SensorRatesConfig{});  // 10 / 30 / 50 Hz, physics 0.1 s
  s.restart(3.0);
  int physics = 0, odom = 0, lidar = 0, camera = 0;
  double last = 3.0;
  while (s.nextTime() <= 13.0 + 1e-9) {  // 10 s
    const SensorSchedule::Tick t = s.pop();
    ASSERT_GT(t.time_s, last);
    last = t.time_s;
    ASSERT_TRUE(t.physics || t.odom || t.lidar || t.camera);
    physics += t.physics;
    odom += t.odom;
    lidar += t.lidar;
    camera += t.camera;
    const double rel = t.time_s - 3.0;
    // No drift: every event on its grid.
    if (t.physics) {
      EXPECT_NEAR(rel * 10.0, std::round(rel * 10.0), 1e-9);
    }
    if (t.camera) {
      EXPECT_NEAR(rel * 30.0, std::round(rel * 30.0), 1e-9);
    }
    if (t.odom) {
      EXPECT_NEAR(rel * 50.0, std::round(rel * 50.0), 1e-9);
    }
    // The LiDAR's samples are the physics steps' instants: one tick (a sample sees the step).
    EXPECT_EQ(t.lidar, t.physics);
  }
  EXPECT_EQ(physics, 100);
  EXPECT_EQ(lidar, 100);
  EXPECT_EQ(camera, 300);
  EXPECT_EQ(odom, 500);
}

TEST(SensorSchedule, RestartStartsAfterTheNewOrigin) {
  SensorRatesConfig r;
  r.odom_rate_hz = 20.0;
  SensorSchedule s(0.1, r);
  for (int i = 0; i < 7; ++i) s.pop();
  s.restart(10.4);  // an episode's start: every sensor was just sampled there
  const SensorSchedule::Tick t = s.pop();
  EXPECT_NEAR(t.time_s, 10.4 + 1.0 / 30.0, 1e-12);
  EXPECT_TRUE(t.camera);
  EXPECT_FALSE(t.physics || t.odom || t.lidar);
  const SensorSchedule::Tick u = s.pop();
  EXPECT_NEAR(u.time_s, 10.45, 1e-12);
  EXPECT_TRUE(u.odom);
}

TEST(SensorSchedule, BadRatesAreNamed) {
  SensorRatesConfig r;
  r.camera_rate_hz = 0.0;
  try {
    SensorSchedule s(0.1, r);
    FAIL() << "accepted camera_rate_hz 0";
  } catch (const ConfigError& e) {
    EXPECT_EQ(e.field(), "camera_rate_hz");
  }
  r = SensorRatesConfig{};
  r.odom_rate_hz = std::nan("");
  EXPECT_THROW(r.validate(), ConfigError);
  r = SensorRatesConfig{};
  r.lidar_rate_hz = 5000.0;
  EXPECT_THROW(r.validate(), ConfigError);
  EXPECT_THROW(SensorSchedule(0.0, SensorRatesConfig{}), ConfigError);
}

}  // namespace
}  // namespace uav_fusion_nav
