#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "test_helpers.h"
#include "uav_fusion_nav/core/config_error.h"
#include "uav_fusion_nav/core/safety_checker.h"

namespace uav_fusion_nav {
namespace {

/// A wall of points across x = wall_x (y in [-3, 3], z in [1, 2]) seen from the origin at 1.5 m.
std::vector<float> wall(double wall_x, double y_min = -3.0, double y_max = 3.0) {
  std::vector<float> xyz;
  for (double y = y_min; y <= y_max; y += 0.05) {
    for (double z = 1.0; z <= 2.0; z += 0.1) {
      xyz.push_back(static_cast<float>(wall_x));
      xyz.push_back(static_cast<float>(y));
      xyz.push_back(static_cast<float>(z));
    }
  }
  return xyz;
}

TEST(SafetyChecker, FreeSpacePassesTheCommandUnchanged) {
  SafetyChecker sc({}, UavConfig{});
  const SafetyResult r = sc.check(UavState{}, 1.5, {1.0, 0.2});
  EXPECT_EQ(r.action, SafetyAction::kPassed);
  EXPECT_DOUBLE_EQ(r.applied.v_mps, 1.0);
  EXPECT_DOUBLE_EQ(r.applied.w_radps, 0.2);
  EXPECT_TRUE(std::isinf(r.min_clearance_m));
}

TEST(SafetyChecker, WallAheadChangesTheCommandAndTheResultIsFree) {
  SafetyChecker sc({}, UavConfig{});
  const auto pts = wall(1.6, -0.6, 0.6);  // a short wall 1.6 m ahead
  sc.insertCloud(pts.data(), pts.size() / 3, 0, 0, 1.5);
  EXPECT_GT(sc.occupiedVoxels(), 5u);
  UavState s;
  s.v_mps = 1.0;
  const SafetyResult r = sc.check(s, 1.5, {1.0, 0.0});
  EXPECT_NE(r.action, SafetyAction::kPassed);
  EXPECT_GE(r.min_clearance_m, 0.5 - 1e-9);  // body 0.3 + margin 0.2
  EXPECT_GE(sc.rolloutClearance(s, 1.5, r.applied), 0.5 - 1e-9);
  EXPECT_LT(sc.rolloutClearance(s, 1.5, {1.0, 0.0}), 0.5);
}

TEST(SafetyChecker, BoxedInStopsAndBypassPasses) {
  SafetyConfig c;
  SafetyChecker sc(c, UavConfig{});
  // Closer than body radius + margin on every side: even turning in place is unsafe.
  for (double x : {0.55, -0.55}) {
    const auto pts = wall(x);
    sc.insertCloud(pts.data(), pts.size() / 3, 0, 0, 1.5);
  }
  std::vector<float> side;
  for (double y : {0.55, -0.55})
    for (double x = -3; x <= 3; x += 0.05) side.insert(side.end(), {float(x), float(y), 1.5f});
  sc.insertCloud(side.data(), side.size() / 3, 0, 0, 1.5);
  EXPECT_EQ(sc.check(UavState{}, 1.5, {1.0, 0.0}).action, SafetyAction::kStopped);
  EXPECT_DOUBLE_EQ(sc.check(UavState{}, 1.5, {1.0, 0.0}).applied.v_mps, 0.0);
  c.enabled = false;
  SafetyChecker bypass(c, UavConfig{});
  EXPECT_EQ(bypass.check(UavState{}, 1.5, {1.0, 0.0}).action, SafetyAction::kBypass);
}

TEST(SafetyChecker, PointsOutsideTheAltitudeBandAreIgnored) {
  SafetyChecker sc({}, UavConfig{});
  std::vector<float> ground;
  for (double x = 0.5; x < 4; x += 0.05) ground.insert(ground.end(), {float(x), 0.f, 0.f});
  sc.insertCloud(ground.data(), ground.size() / 3, 0, 0, 1.5);
  EXPECT_EQ(sc.check(UavState{}, 1.5, {1.0, 0.0}).action, SafetyAction::kPassed);
}

TEST(SafetyChecker, InvalidConfigIsRefused) {
  SafetyConfig c;
  c.resolution_m = 0.0;
  EXPECT_THROW(SafetyChecker(c, UavConfig{}), ConfigError);
  c = SafetyConfig{};
  c.speed_scales.clear();
  EXPECT_THROW(SafetyChecker(c, UavConfig{}), ConfigError);
}

}  // namespace
}  // namespace uav_fusion_nav
