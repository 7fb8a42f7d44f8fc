// sensors.h (mount poses, point transforms, sensor -> world points, camera intrinsics) and
// reward.h's validation: the conventions the observation, the safety filter's map and the
// CameraInfo rely on.
#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include "test_helpers.h"
#include "uav_fusion_nav/core/config_error.h"
#include "uav_fusion_nav/core/reward.h"
#include "uav_fusion_nav/core/sensors.h"

namespace uav_fusion_nav {
namespace {

using testing::refusedField;

constexpr double kPi = 3.14159265358979323846;

TEST(Sensors, MountPoseRotatesTheOffsetWithTheBody) {
  const SensorMount m{0.2, 0.1, 0.3, 0.5};                       // forward, left, up, yaw
  const SensorPose p = sensorPose(m, 1.0, 2.0, 1.5, 0.5 * kPi);  // body facing +y
  EXPECT_NEAR(p.x_m, 1.0 - 0.1, 1e-12);                          // "left" of a body facing +y is -x
  EXPECT_NEAR(p.y_m, 2.0 + 0.2, 1e-12);                          // "forward" is +y
  EXPECT_NEAR(p.z_m, 1.8, 1e-12);
  EXPECT_NEAR(p.yaw_rad, 0.5 * kPi + 0.5, 1e-12);
}

TEST(Sensors, LidarPointsGoToTheWorldFrame) {
  const SensorPose pose{1.0, 2.0, 1.6, 0.5 * kPi};
  const std::vector<LidarPoint> pts{{1.0f, 0.0f, 0.0f, 100.0f, 0}, {0.0f, 2.0f, -0.5f, 20.0f, 1}};
  std::vector<float> xyz{9.f, 9.f};  // cleared first
  lidarToWorld(pose, pts, &xyz);
  ASSERT_EQ(xyz.size(), 6u);
  EXPECT_NEAR(xyz[0], 1.0, 1e-6);  // 1 m ahead of a sensor facing +y
  EXPECT_NEAR(xyz[1], 3.0, 1e-6);
  EXPECT_NEAR(xyz[2], 1.6, 1e-6);
  EXPECT_NEAR(xyz[3], -1.0, 1e-6);  // 2 m to its left: -x
  EXPECT_NEAR(xyz[4], 2.0, 1e-6);
  EXPECT_NEAR(xyz[5], 1.1, 1e-6);
}

TEST(Sensors, PointTransformSumsInDoubleAndRoundsOnce) {
  // t + R p in double, one rounding per coordinate: what the simulator gives its LiDAR points and
  // the nodelets the clouds they receive (docs/design.md: the ROS path's floats)
  const PointTransform up = PointTransform::fromMount({0.0, 0.0, 0.1, 0.0});
  const PointTransform turned = PointTransform::fromMount({0.2, -0.1, 0.1, 0.5 * kPi});
  float in[3 * 50], out[3 * 50], moved[3 * 50];
  for (int i = 0; i < 50; ++i) {
    in[3 * i] = 0.37f * i - 7.f;
    in[3 * i + 1] = 0.011f * i * i - 3.f;
    in[3 * i + 2] = 0.0173f * i - 0.4f;
  }
  up.apply(in, 50, out);
  for (int i = 0; i < 150; ++i) {
    const double want = (i % 3 == 2 ? 0.1 : 0.0) + static_cast<double>(in[i]);
    ASSERT_EQ(out[i], static_cast<float>(want)) << i;
  }
  turned.apply(in, 50, moved);
  for (int i = 0; i < 50; ++i) {  // facing +y: forward is +y, left is -x
    EXPECT_NEAR(moved[3 * i], 0.2 - in[3 * i + 1], 1e-5);
    EXPECT_NEAR(moved[3 * i + 1], -0.1 + in[3 * i], 1e-5);
    EXPECT_EQ(moved[3 * i + 2], out[3 * i + 2]);
  }
  // the mount's transform is its tf quaternion's (setRPY(0, 0, yaw)), to the last bit
  const double h = 0.25 * kPi;
  const PointTransform q =
      PointTransform::fromQuaternion(0, 0, std::sin(h), std::cos(h), 0.2, -0.1, 0.1);
  for (int k = 0; k < 9; ++k) EXPECT_EQ(q.r[k], turned.r[k]) << k;
  const PointTransform identity = PointTransform::fromQuaternion(0, 0, 0, 1, 0, 0, 0);
  for (int k = 0; k < 9; ++k) EXPECT_EQ(identity.r[k], k % 4 == 0 ? 1.0 : 0.0) << k;
  up.apply(in, 50, in);  // in place
  for (int i = 0; i < 150; ++i) ASSERT_EQ(in[i], out[i]) << i;
}

TEST(Sensors, CameraIntrinsicsFollowTheFieldOfView) {
  DepthCameraConfig c;
  c.width = 96;
  c.height = 64;
  c.hfov_deg = 90.0;
  c.vfov_deg = 60.0;
  EXPECT_NEAR(c.fx(), 48.0, 1e-9);                                 // 48 / tan(45 deg)
  EXPECT_NEAR(c.fy(), 32.0 / std::tan(30.0 * kPi / 180.0), 1e-9);  // 55.43
  EXPECT_DOUBLE_EQ(c.cx(), 48.0);
  EXPECT_DOUBLE_EQ(c.cy(), 32.0);
}

TEST(Reward, InvalidConfigNamesTheField) {
  EpisodeConfig e;
  e.d_pre_m = e.d_coll_m;  // the pre-collision band must be wider than d_coll
  EXPECT_EQ(refusedField([&] { e.validate(); }), "episode.d_pre_m");
  e = EpisodeConfig{};
  e.max_decisions = 0;
  EXPECT_EQ(refusedField([&] { e.validate(); }), "episode.max_decisions");
  RewardConfig r;
  r.c_time = -0.01;
  EXPECT_EQ(refusedField([&] { r.validate(); }), "reward.c_time");
  r = RewardConfig{};
  r.collision_penalty = std::nan("");
  EXPECT_EQ(refusedField([&] { r.validate(); }), "reward.collision_penalty");
  EXPECT_EQ(refusedField([&] { RewardConfig{}.validate(); }), "(accepted)");
  DepthCameraConfig c;
  c.range_max_m = c.range_min_m;
  EXPECT_EQ(refusedField([&] { c.validate(); }), "camera.range_max_m");
  c = DepthCameraConfig{};
  c.mount.yaw_rad = 8.0;
  EXPECT_EQ(refusedField([&] { c.validate(); }), "camera.mount.yaw_rad");
}

}  // namespace
}  // namespace uav_fusion_nav
