#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "test_helpers.h"
#include "uav_fusion_nav/core/config_error.h"
#include "uav_fusion_nav/core/rng.h"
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
  // A short wall 1.5 m ahead: holding 1 m/s for 0.4 s and then braking ends 0.6 m ahead, within
  // d_coll = 1 m of it.
  const auto pts = wall(1.5, -0.6, 0.6);
  sc.insertCloud(pts.data(), pts.size() / 3, 0, 0, 1.5);
  EXPECT_GT(sc.occupiedVoxels(), 5u);
  UavState s;
  s.v_mps = 1.0;
  const SafetyResult r = sc.check(s, 1.5, {1.0, 0.0});
  EXPECT_NE(r.action, SafetyAction::kPassed);
  EXPECT_DOUBLE_EQ(sc.requiredClearance(), 1.0);  // the sim's d_coll
  EXPECT_GE(r.min_clearance_m, 1.0 - 1e-9);
  EXPECT_GE(sc.rolloutClearance(s, 1.5, r.applied), 1.0 - 1e-9);
  EXPECT_LT(sc.rolloutClearance(s, 1.5, {1.0, 0.0}), 1.0);
}

TEST(SafetyChecker, FlyingPastAWallOutsideDcollIsLeftAlone) {
  // A wall parallel to the flight, 1.35 m to the left: the command keeps d_coll, so it passes.
  auto sideWall = [](float y, double x_from = -3.0) {
    std::vector<float> pts;
    for (double x = x_from; x <= 6; x += 0.05)
      for (double z = 1.0; z <= 2.0; z += 0.1) pts.insert(pts.end(), {float(x), y, float(z)});
    return pts;
  };
  SafetyChecker sc({}, UavConfig{});
  const auto side = sideWall(1.35f);
  sc.insertCloud(side.data(), side.size() / 3, 0, 0, 1.5);
  UavState s;
  s.v_mps = 1.0;
  ASSERT_GT(sc.occupiedVoxels(), 20u);  // the wall is in the map
  EXPECT_EQ(sc.check(s, 1.5, {1.0, 0.0}).action, SafetyAction::kPassed);
  // A wall 0.95 m to the side that begins 1 m ahead (1.3 m away now): holding 1 m/s for 0.4 s and
  // braking ends 0.35 m short of its end, 0.97 m from it, so the command is not safe.
  SafetyChecker near({}, UavConfig{});
  const auto close = sideWall(0.95f, 1.0);
  near.insertCloud(close.data(), close.size() / 3, 0, 0, 1.5);
  EXPECT_NE(near.check(s, 1.5, {1.0, 0.0}).action, SafetyAction::kPassed);
}

TEST(SafetyChecker, ResetForgetsTheMap) {
  SafetyChecker sc({}, UavConfig{});
  const auto pts = wall(1.2);
  sc.insertCloud(pts.data(), pts.size() / 3, 0, 0, 1.5);
  ASSERT_GT(sc.occupiedVoxels(), 0u);
  ASSERT_NE(sc.check(UavState{}, 1.5, {1.0, 0.0}).action, SafetyAction::kPassed);
  sc.reset();
  EXPECT_EQ(sc.occupiedVoxels(), 0u);
  EXPECT_EQ(sc.check(UavState{}, 1.5, {1.0, 0.0}).action, SafetyAction::kPassed);
  sc.releaseRetired();  // empties the old map: the new one is unchanged by it
  EXPECT_EQ(sc.occupiedVoxels(), 0u);
  EXPECT_EQ(sc.check(UavState{}, 1.5, {1.0, 0.0}).action, SafetyAction::kPassed);
  // Two resets without a release between: the map is still empty (not the one set aside).
  for (int i = 0; i < 3; ++i) {
    sc.insertCloud(pts.data(), pts.size() / 3, 0, 0, 1.5);
    ASSERT_GT(sc.occupiedVoxels(), 0u);
    sc.reset();
    EXPECT_EQ(sc.occupiedVoxels(), 0u) << "reset " << i;
  }
}

TEST(SafetyChecker, TheMapAfterAResetHasTheConfiguredSensorModel) {
  // A strong miss (prob_miss 0.1, not OctoMap's default 0.4): one beam through a voxel hit once
  // frees it. The wall at 1.2 m, then beams through it to 3 m: nothing stays occupied, before
  // and after a reset (the new map must carry the config too), with the old map released or not.
  SafetyConfig c;
  c.prob_miss = 0.1;
  SafetyChecker sc(c, UavConfig{});
  const auto near = wall(1.2, -1.0, 1.0), far = wall(3.0, -4.0, 4.0);  // far: wider in angle
  for (int round = 0; round < 3; ++round) {
    SCOPED_TRACE(round);
    sc.insertCloud(near.data(), near.size() / 3, 0, 0, 1.5);
    ASSERT_GT(sc.occupiedVoxels(), 0u);
    const size_t with_far_only = [&] {
      SafetyChecker fresh(c, UavConfig{});
      fresh.insertCloud(far.data(), far.size() / 3, 0, 0, 1.5);
      return fresh.occupiedVoxels();
    }();
    sc.insertCloud(far.data(), far.size() / 3, 0, 0, 1.5);
    EXPECT_EQ(sc.occupiedVoxels(), with_far_only);  // the near wall was cleared by the misses
    sc.reset();
    if (round == 1) sc.releaseRetired();
  }
}

TEST(SafetyChecker, PlanarMapIsOneLayerAndKeepsWhatLiesLowInTheBand) {
  // A low obstacle 1.5 m ahead whose top (1.1 m) is 0.4 m below the sensor: only points under
  // the sensor plane see it. Mapped onto the plane (planar) or in 3D, it blocks the command alike.
  std::vector<float> low;
  for (double y = -0.6; y <= 0.6; y += 0.05)
    for (double z = 1.0; z <= 1.1; z += 0.05) low.insert(low.end(), {1.5f, float(y), float(z)});
  const auto pts = wall(1.5, -0.6, 0.6);
  size_t voxels[2];
  for (const bool planar : {true, false}) {
    SCOPED_TRACE(planar ? "planar" : "3d");
    SafetyConfig c;
    c.planar = planar;
    SafetyChecker sc(c, UavConfig{});
    sc.insertCloud(low.data(), low.size() / 3, 0, 0, 1.5);
    UavState s;
    s.v_mps = 1.0;
    EXPECT_NE(sc.check(s, 1.5, {1.0, 0.0}).action, SafetyAction::kPassed);
    sc.reset();
    sc.insertCloud(pts.data(), pts.size() / 3, 0, 0, 1.5);  // the wall spans z 1.0-2.0
    voxels[planar ? 0 : 1] = sc.occupiedVoxels();
  }
  // 1.2 m of wall at 0.1 m: about 13 voxels in one layer, about ten times that in 3D
  EXPECT_LE(voxels[0], 16u);
  EXPECT_GE(voxels[1], 5 * voxels[0]);
}

TEST(SafetyChecker, WithPerfectSensingNoCollisionGetsThrough) {
  // A reckless decision maker (full speed, random yaw rates) behind the checker, which maps the
  // simulator's own LiDAR clouds and checks against the latest one's points: over many cluttered
  // episodes, not one collision, with the band mapped on the sensor plane (the default) and in 3D.
  for (const bool planar : {true, false}) {
    SCOPED_TRACE(planar ? "planar" : "3d");
    SimConfig cfg = testing::noiselessConfig();
    const Scenario scenario = loadScenario(testing::sourcePath("scenarios/broad/clutter.yaml"));
    Simulator sim(cfg, scenario);
    SafetyConfig sc_cfg;
    sc_cfg.planar = planar;
    sc_cfg.min_clearance_m = cfg.episode.d_coll_m;
    sc_cfg.scan_margin_m = 2 * cfg.lidar.noise_std_m;  // as the nodelet: 0, the points are exact
    SafetyChecker checker(sc_cfg, cfg.uav);
    Rng rng(42);
    std::vector<float> xyz;
    int collisions = 0, modified = 0, decisions = 0;
    for (uint64_t ep = 0; ep < 12; ++ep) {
      sim.reset(7, ep);
      checker.reset();
      StepResult r;
      do {
        const UavState u = sim.uavState();
        const SensorPose pose =
            sensorPose(cfg.lidar.mount, u.x_m, u.y_m, cfg.uav.altitude_m, u.yaw_rad);
        lidarToWorld(pose, sim.lidarPoints(), &xyz);
        checker.insertCloud(xyz.data(), xyz.size() / 3, pose.x_m, pose.y_m, pose.z_m);
        // The scan passed as the nodelet passes it: exact where it sees, footprints elsewhere.
        const ScanPoints scan{xyz.data(), xyz.size() / 3, pose.z_m};
        const SafetyResult s =
            checker.check(u, cfg.uav.altitude_m, {1.0, rng.uniform(-1.0, 1.0)}, scan);
        modified += s.action != SafetyAction::kPassed;
        ++decisions;
        r = sim.step(s.applied.v_mps, s.applied.w_radps);
      } while (!r.terminated && !r.truncated);
      collisions += r.outcome == Outcome::kCollision;
    }
    EXPECT_EQ(collisions, 0);
    EXPECT_GT(modified, 0);          // it did have to act
    EXPECT_LT(modified, decisions);  // and not on every decision
  }
}

TEST(SafetyChecker, InsideTheClearanceItMayLeaveButNotCloseIn) {
  // A wall 0.95 m to the left (measured nearer still, up to a voxel): the UAV hovers inside the
  // 1 m it must keep, as after a map update. Flying along or away from the wall is allowed;
  // turning into it is not. Before this rule every command, stopping included, was unsafe here
  // and the UAV stood still for the rest of the episode (validation/forest, ROS path).
  std::vector<float> side;
  for (double x = -3; x <= 6; x += 0.05)
    for (double z = 1.0; z <= 2.0; z += 0.1) side.insert(side.end(), {float(x), 0.95f, float(z)});
  SafetyChecker sc({}, UavConfig{});
  sc.insertCloud(side.data(), side.size() / 3, 0, 0, 1.5);
  const UavState at_rest;
  const double now = sc.rolloutClearance(at_rest, 1.5, {0.0, 0.0});
  ASSERT_LT(now, sc.requiredClearance());
  EXPECT_EQ(sc.check(at_rest, 1.5, {1.0, 0.0}).action, SafetyAction::kPassed);   // along it
  EXPECT_EQ(sc.check(at_rest, 1.5, {1.0, -1.0}).action, SafetyAction::kPassed);  // away
  const SafetyResult into = sc.check(at_rest, 1.5, {1.0, 1.0});
  EXPECT_EQ(into.action, SafetyAction::kModified);
  EXPECT_GE(sc.rolloutClearance(at_rest, 1.5, into.applied), now);
  EXPECT_LT(sc.rolloutClearance(at_rest, 1.5, {1.0, 1.0}), now);
}

TEST(SafetyChecker, InsideTheClearanceFacingAPoleItBacksOff) {
  // A pole 0.9 m straight ahead (as after a map update): every forward command closes in and
  // turning in place leaves the UAV where it is. The filter backs off (reverse_mps) instead of
  // holding the UAV there while the policy keeps asking to go forward.
  std::vector<float> pole;
  for (double a = 0; a < 6.283; a += 0.1)
    for (double z = 1.0; z <= 2.0; z += 0.1)
      pole.insert(pole.end(), {float(1.0 + 0.1 * std::cos(a)), float(0.1 * std::sin(a)), float(z)});
  SafetyChecker sc({}, UavConfig{});
  sc.insertCloud(pole.data(), pole.size() / 3, 0, 0, 1.5);
  const UavState at_rest;
  const double now = sc.rolloutClearance(at_rest, 1.5, {0.0, 0.0});
  ASSERT_LT(now, sc.requiredClearance());
  const SafetyResult r = sc.check(at_rest, 1.5, {1.0, 0.2});
  EXPECT_EQ(r.action, SafetyAction::kModified);
  EXPECT_LT(r.applied.v_mps, 0.0);
  EXPECT_GE(r.min_clearance_m, now);
  SafetyConfig no_reverse;
  no_reverse.reverse_mps = 0.0;
  SafetyChecker held(no_reverse, UavConfig{});
  held.insertCloud(pole.data(), pole.size() / 3, 0, 0, 1.5);
  EXPECT_GE(held.check(at_rest, 1.5, {1.0, 0.2}).applied.v_mps, 0.0);  // without it: no escape back
}

/// Points on a pole of radius r centred at (cx, cy), z in [1, 2] (every 0.01 rad around it).
std::vector<float> pole(double cx, double cy, double r = 0.1) {
  std::vector<float> pts;
  for (double a = 0; a < 6.283; a += 0.01)
    for (double z = 1.0; z <= 2.0; z += 0.1)
      pts.insert(pts.end(), {float(cx + r * std::cos(a)), float(cy + r * std::sin(a)), float(z)});
  return pts;
}

TEST(SafetyChecker, WhereTheScanSeesThePoleTheClearanceIsExact) {
  // Flying past a pole whose surface comes to 1.05 m (abeam at the end of the manoeuvre): its
  // nearest points lie at y = 1.09, in the voxel row [1.0, 1.1), whose footprint is 0.96 m from
  // the path. Against the footprint the UAV is inside d_coll already and the command closes in
  // (so it is changed, and with a policy that keeps asking for it, the UAV is held: validation/
  // forest timed out so); against the scan's points it keeps 1.05 m and passes.
  SafetyConfig c;
  c.scan_margin_m = 0.0;  // noiseless points
  SafetyChecker sc(c, UavConfig{});
  const auto pts = pole(0.30, 1.19);
  sc.insertCloud(pts.data(), pts.size() / 3, 0.04, 0.04, 1.5);
  const ScanPoints scan{pts.data(), pts.size() / 3, 1.5};
  UavState s;
  s.x_m = s.y_m = 0.04;
  s.v_mps = 0.5;
  const VelocityCommand past{0.5, 0.0};
  const double exact = sc.rolloutClearance(s, 1.5, past, scan);
  EXPECT_NEAR(exact, 1.05, 0.005);
  EXPECT_GT(sc.rolloutClearance(s, 1.5, {0.0, 0.0}, scan), exact + 0.02);  // it does close in
  const SafetyResult r = sc.check(s, 1.5, past, scan);
  EXPECT_EQ(r.action, SafetyAction::kPassed);
  EXPECT_NEAR(r.min_clearance_m, exact, 1e-9);
  // Without the scan: the footprints, already inside the clearance, and the command is changed.
  EXPECT_LT(sc.rolloutClearance(s, 1.5, {0.0, 0.0}), 1.0);
  EXPECT_NEAR(sc.rolloutClearance(s, 1.5, past), 0.96, 0.005);
  EXPECT_NE(sc.check(s, 1.5, past).action, SafetyAction::kPassed);
  // scan_margin_m is taken off the points' clearance (not off the footprints').
  c.scan_margin_m = 0.03;
  SafetyChecker noisy(c, UavConfig{});
  noisy.insertCloud(pts.data(), pts.size() / 3, 0.04, 0.04, 1.5);
  EXPECT_NEAR(noisy.rolloutClearance(s, 1.5, past, scan), exact - 0.03, 1e-6);
  EXPECT_EQ(noisy.check(s, 1.5, past, scan).action, SafetyAction::kPassed);
  EXPECT_NEAR(noisy.rolloutClearance(s, 1.5, past), 0.96, 0.005);
}

TEST(SafetyChecker, RememberedVoxelsTheScanHasNoPointInKeepTheirFootprint) {
  // A pole 0.9 m ahead was mapped by an earlier cloud; the latest one only sees a wall behind the
  // UAV (its rays do not cross the pole). The pole still counts, with its footprint.
  for (const bool planar : {true, false}) {
    SCOPED_TRACE(planar ? "planar" : "3d");
    SafetyConfig c;
    c.planar = planar;
    c.scan_margin_m = 0.0;
    SafetyChecker sc(c, UavConfig{});
    const auto ahead = pole(1.04, 0.0);  // surface at x = 0.94, in the voxel [0.9, 1.0)
    sc.insertCloud(ahead.data(), ahead.size() / 3, 0, 0, 1.5);
    const auto behind = wall(-2.0, -0.5, 0.5);
    sc.insertCloud(behind.data(), behind.size() / 3, 0, 0, 1.5);
    const ScanPoints scan{behind.data(), behind.size() / 3, 1.5};
    const UavState at_rest;
    EXPECT_NEAR(sc.rolloutClearance(at_rest, 1.5, {0.0, 0.0}, scan), 0.9, 1e-6);  // the footprint
    EXPECT_NE(sc.check(at_rest, 1.5, {1.0, 0.0}, scan).action, SafetyAction::kPassed);
  }
  // 3D: a voxel counts as seen only if the scan has a point in that voxel, not just in its column.
  // Low in the band (z 1.1), an obstacle was mapped at x = 1.09; the latest scan has points in
  // the same column at x = 1.099 but at the sensor's height. The remembered voxel keeps its
  // footprint, 0.96 m from the UAV, not the scan's 1.059 m.
  SafetyConfig c3;
  c3.planar = false;
  c3.scan_margin_m = 0.0;
  SafetyChecker sc(c3, UavConfig{});
  std::vector<float> low, high;
  for (double y = -0.02; y <= 0.02; y += 0.01) {
    low.insert(low.end(), {1.09f, float(y), 1.1f});
    high.insert(high.end(), {1.099f, float(y), 1.5f});
  }
  sc.insertCloud(low.data(), low.size() / 3, 0.04, 0.0, 1.5);
  sc.insertCloud(high.data(), high.size() / 3, 0.04, 0.0, 1.5);
  UavState s;
  s.x_m = 0.04;
  const ScanPoints scan{high.data(), high.size() / 3, 1.5};
  EXPECT_NEAR(sc.rolloutClearance(s, 1.5, {0.0, 0.0}, scan), 0.96, 1e-6);
  // Where the scan does see into the voxel, its points replace the footprint.
  SafetyChecker seen(c3, UavConfig{});
  seen.insertCloud(high.data(), high.size() / 3, 0.04, 0.0, 1.5);
  EXPECT_NEAR(seen.rolloutClearance(s, 1.5, {0.0, 0.0}, scan), 1.059, 1e-5);
  EXPECT_NEAR(seen.rolloutClearance(s, 1.5, {0.0, 0.0}), 0.96, 1e-6);
}

TEST(SafetyChecker, ScanPointsNotYetMappedCount) {
  // Points of the scan whose voxel is not occupied in the map (here: never inserted) count too.
  SafetyConfig c;
  c.scan_margin_m = 0.0;
  SafetyChecker sc(c, UavConfig{});
  const auto pts = pole(1.04, 0.0);
  const ScanPoints scan{pts.data(), pts.size() / 3, 1.5};
  const UavState at_rest;
  EXPECT_NEAR(sc.rolloutClearance(at_rest, 1.5, {0.0, 0.0}, scan), 0.94, 1e-5);
  EXPECT_NE(sc.check(at_rest, 1.5, {1.0, 0.0}, scan).action, SafetyAction::kPassed);
  EXPECT_EQ(sc.check(at_rest, 1.5, {1.0, 0.0}).action, SafetyAction::kPassed);  // the map is empty
  // Points outside the band (as insertCloud filters them) and non-finite ones do not.
  std::vector<float> ignored{1.0f, 0.0f, 0.5f, 1.0f, 0.0f, std::nanf("")};
  EXPECT_TRUE(std::isinf(sc.rolloutClearance(at_rest, 1.5, {0.0, 0.0}, {ignored.data(), 2, 1.5})));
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
