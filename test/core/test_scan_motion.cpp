#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "uav_fusion_nav/core/config_error.h"
#include "uav_fusion_nav/core/safety_checker.h"
#include "uav_fusion_nav/core/scan_motion.h"

namespace uav_fusion_nav {
namespace {

/// The half of a pole (centre cx, cy, radius r) that faces the origin, rings at z 1.2-1.8.
void pole(double cx, double cy, double r, std::vector<float>* xyz) {
  const double facing = std::atan2(-cy, -cx);
  for (double a = -1.5; a <= 1.5; a += 0.1) {
    for (double z = 1.2; z <= 1.8; z += 0.3) {
      xyz->insert(xyz->end(),
                  {static_cast<float>(cx + r * std::cos(facing + a)),
                   static_cast<float>(cy + r * std::sin(facing + a)), static_cast<float>(z)});
    }
  }
}

/// A wall along y = wall_y from x_from to x_to.
void wall(double wall_y, double x_from, double x_to, std::vector<float>* xyz) {
  for (double x = x_from; x <= x_to; x += 0.05)
    xyz->insert(xyz->end(), {float(x), float(wall_y), 1.5f});
}

double speedOf(const std::vector<float>& vxy, size_t i) {
  return std::hypot(vxy[2 * i], vxy[2 * i + 1]);
}

TEST(ScanMotion, AMovingPoleGetsItsVelocityAndStaticThingsNone) {
  ScanMotion m({});
  const double vx = 0.8, vy = -0.3, dt = 0.4;
  for (int k = 0; k < 3; ++k) {
    std::vector<float> xyz;
    pole(4.0 + vx * k * dt, 2.0 + vy * k * dt, 0.4, &xyz);  // points 0 .. 92: the walker
    const size_t walker = xyz.size() / 3;
    pole(3.0, -2.5, 0.5, &xyz);                     // a static pole
    wall(-4.0, -6.0 + k * dt, 6.0 + k * dt, &xyz);  // a wall whose visible part slides (UAV moving)
    xyz.insert(xyz.end(), {NAN, NAN, NAN});         // no return
    m.update(xyz.data(), xyz.size() / 3, 1.5, 0.6, 10.0 + k * dt);
    const std::vector<float>& v = m.velocities();
    ASSERT_EQ(v.size(), 2 * (xyz.size() / 3));
    if (k == 0) {  // nothing to compare with yet
      for (float f : v) EXPECT_EQ(f, 0.0f);
      continue;
    }
    for (size_t i = 0; i < walker; ++i) {
      EXPECT_NEAR(v[2 * i], vx, 0.05) << "scan " << k << " point " << i;
      EXPECT_NEAR(v[2 * i + 1], vy, 0.05);
    }
    for (size_t i = walker; i < xyz.size() / 3; ++i) EXPECT_EQ(speedOf(v, i), 0.0) << i;
    EXPECT_EQ(m.movingClusters(), 1);
  }
  m.reset();  // a new episode: the next scan has no velocity
  std::vector<float> xyz;
  pole(6.0, 0.0, 0.4, &xyz);
  m.update(xyz.data(), xyz.size() / 3, 1.5, 0.6, 20.0);
  for (float f : m.velocities()) EXPECT_EQ(f, 0.0f);
}

TEST(ScanMotion, ScansTooFarApartOrOffTheBandGiveNoVelocity) {
  ScanMotion m({});
  std::vector<float> a, b;
  pole(4.0, 0.0, 0.4, &a);
  pole(4.5, 0.0, 0.4, &b);
  m.update(a.data(), a.size() / 3, 1.5, 0.6, 0.0);
  m.update(b.data(), b.size() / 3, 1.5, 0.6, 2.0);  // 2 s later: beyond max_gap_s
  for (float f : m.velocities()) EXPECT_EQ(f, 0.0f);
  m.update(a.data(), a.size() / 3, 4.0, 0.6, 2.4);  // sensor 2.5 m above the points
  for (float f : m.velocities()) EXPECT_EQ(f, 0.0f);
  ScanMotionConfig off;
  off.enabled = false;
  ScanMotion none(off);
  none.update(a.data(), a.size() / 3, 1.5, 0.6, 0.0);
  none.update(b.data(), b.size() / 3, 1.5, 0.6, 0.4);
  for (float f : none.velocities()) EXPECT_EQ(f, 0.0f);
}

TEST(ScanMotion, InvalidConfigIsRefusedNamingTheField) {
  ScanMotionConfig c;
  c.cell_m = 0.0;
  try {
    ScanMotion m(c);
    FAIL();
  } catch (const ConfigError& e) {
    EXPECT_EQ(e.field(), "safety.motion.cell_m");
  }
  c = {};
  c.min_speed_mps = 3.0;  // above max_speed_mps
  EXPECT_THROW(ScanMotion{c}, ConfigError);
}

/// The checker's rollout clearance of `cmd` with the scan's points moving as `vxy` says.
double movingClearance(const SafetyChecker& sc, const UavState& s, const VelocityCommand& cmd,
                       const std::vector<float>& xyz, const std::vector<float>& vxy) {
  return sc.rolloutClearance(s, 1.5, cmd, {xyz.data(), xyz.size() / 3, 1.5, vxy.data()});
}

TEST(SafetyCheckerMotion, AnOncomingPoleRejectsACommandThatIsSafeIfItStoodStill) {
  SafetyChecker sc({}, UavConfig{});
  std::vector<float> xyz;
  pole(3.8, 0.0, 0.3, &xyz);  // 3.5 m ahead, closing at 2 m/s
  std::vector<float> vxy(2 * (xyz.size() / 3));
  for (size_t i = 0; i < vxy.size(); i += 2) vxy[i] = -2.0f;
  UavState s;
  s.v_mps = 1.0;
  const ScanPoints still{xyz.data(), xyz.size() / 3, 1.5};
  EXPECT_EQ(sc.check(s, 1.5, {1.0, 0.0}, still).action, SafetyAction::kPassed);
  const ScanPoints moving{xyz.data(), xyz.size() / 3, 1.5, vxy.data()};
  const SafetyResult r = sc.check(s, 1.5, {1.0, 0.0}, moving);
  EXPECT_NE(r.action, SafetyAction::kPassed);
  const double requested = movingClearance(sc, s, {1.0, 0.0}, xyz, vxy);
  EXPECT_LT(requested, sc.requiredClearance());
  EXPECT_GT(movingClearance(sc, s, r.applied, xyz, vxy), requested + 0.1);
  EXPECT_NEAR(r.min_clearance_m, movingClearance(sc, s, r.applied, xyz, vxy), 1e-9);
}

TEST(SafetyCheckerMotion, AHoveringUavEvadesAPoleThatStoppingWouldNotSave) {
  SafetyChecker sc({}, UavConfig{});
  std::vector<float> xyz;
  pole(2.6, 0.0, 0.3, &xyz);  // 2.3 m ahead, closing at 1.5 m/s
  std::vector<float> vxy(2 * (xyz.size() / 3));
  for (size_t i = 0; i < vxy.size(); i += 2) vxy[i] = -1.5f;
  const UavState hover;
  const double stop = movingClearance(sc, hover, {0.0, 0.0}, xyz, vxy);
  ASSERT_LT(stop, sc.requiredClearance());
  const SafetyResult r =
      sc.check(hover, 1.5, {0.0, 0.0}, {xyz.data(), xyz.size() / 3, 1.5, vxy.data()});
  EXPECT_EQ(r.action, SafetyAction::kModified);
  EXPECT_GT(movingClearance(sc, hover, r.applied, xyz, vxy), stop + 0.05);
}

TEST(SafetyCheckerMotion, MovingPointsStayOutOfTheMap) {
  SafetyChecker sc({}, UavConfig{});
  std::vector<float> xyz;
  pole(2.0, 0.0, 0.3, &xyz);
  const size_t n = xyz.size() / 3;
  std::vector<float> vxy(2 * n, 0.0f);
  for (size_t i = 0; i < 2 * n; i += 2) vxy[i] = 0.8f;
  sc.insertCloud(xyz.data(), n, 0, 0, 1.5, vxy.data());
  EXPECT_EQ(sc.occupiedVoxels(), 0u);
  std::fill(vxy.begin(), vxy.end(), 0.0f);
  sc.insertCloud(xyz.data(), n, 0, 0, 1.5, vxy.data());
  EXPECT_GT(sc.occupiedVoxels(), 0u);
}

}  // namespace
}  // namespace uav_fusion_nav
