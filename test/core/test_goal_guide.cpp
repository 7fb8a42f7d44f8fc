// The goal guide (observation.guide): the state's goal part along a path planned on the LiDAR
// returns seen so far. In the open it is the straight line; behind a wall it points at the
// opening the scan shows; what it has seen stays in the map until the episode ends; with no path
// on the map it falls back to the straight line; its settings are named when invalid.
#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include "test_helpers.h"
#include "uav_fusion_nav/core/config_error.h"
#include "uav_fusion_nav/core/goal_guide.h"
#include "uav_fusion_nav/core/grid_path.h"
#include "uav_fusion_nav/core/simulator.h"

namespace uav_fusion_nav {
namespace {

using testing::fixedScenario;
using testing::noiselessConfig;

const Region kArena{-12.0, 12.0, -6.5, 6.5};

std::vector<Obstacle> wallAcross(double o0, double o1) {
  return testing::wallAcross(kArena, o0, o1);
}

SimConfig guidedConfig() {
  SimConfig c = noiselessConfig();
  c.guide.enabled = true;
  return c;
}

/// The scan (bins in metres) the UAV takes at the episode's start in `obstacles`.
std::vector<float> firstScan(const std::vector<Obstacle>& obstacles, double sx, double sy,
                             double gx, double gy) {
  Simulator sim(noiselessConfig(), fixedScenario(obstacles, sx, sy, gx, gy));
  sim.reset(0, 0);
  return sim.observationBuilder().binsM();
}

TEST(GoalGuide, OpenSpaceIsTheStraightLine) {
  const SimConfig c = guidedConfig();
  GoalGuide guide(c.guide, c.lidar_bins);
  guide.reset(kArena);
  const std::vector<float> empty(c.lidar_bins.num_bins,
                                 static_cast<float>(c.lidar_bins.max_range_m));
  double d = 0, theta = 0, d0 = 0, theta0 = 0;
  guide.update(empty.data(), -8.0, -2.0, 0.7, 9.0, 3.0, &d, &theta);
  goalGeometry(-8.0, -2.0, 0.7, 9.0, 3.0, &d0, &theta0);
  EXPECT_TRUE(guide.guided());
  EXPECT_NEAR(d, d0, 1e-9);
  EXPECT_NEAR(theta, theta0, 1e-9);
}

TEST(GoalGuide, BearingTurnsTowardsTheOpeningTheScanShows) {
  const SimConfig c = guidedConfig();
  const auto wall = wallAcross(3.0, 6.0);  // the opening is up and to the left of the UAV
  const std::vector<float> scan = firstScan(wall, -5.0, 0.0, 6.0, 0.0);
  GoalGuide guide(c.guide, c.lidar_bins);
  guide.reset(kArena);
  double d = 0, theta = 0;
  guide.update(scan.data(), -5.0, 0.0, 0.0, 6.0, 0.0, &d, &theta);
  ASSERT_TRUE(guide.guided());
  // Through the opening (centre y = 4.5): about 6.7 m + 7.5 m, against 11 m straight ahead.
  EXPECT_GT(d, 13.5);
  EXPECT_LT(d, 15.5);
  EXPECT_GT(theta, 0.45);  // turned left, towards the opening (atan2(4.5, 5) = 0.73)
  EXPECT_LT(theta, 1.1);
  // Every point of the path keeps the guide's clearance from the wall (one cell of slack).
  const GridPath& path = guide.path();
  for (size_t k = 0; k + 1 < path.waypoints.size(); ++k) {
    for (int i = 0; i <= 40; ++i) {
      const double t = i / 40.0;
      const double x = path.waypoints[k].x + t * (path.waypoints[k + 1].x - path.waypoints[k].x);
      const double y = path.waypoints[k].y + t * (path.waypoints[k + 1].y - path.waypoints[k].y);
      double clear = 1e9;
      for (const Obstacle& o : wall) clear = std::min(clear, o.signedDistance(x, y));
      EXPECT_GE(clear, c.guide.clearance_m - c.guide.resolution_m) << x << ", " << y;
    }
  }
  // The same scan with the guide disabled: the straight line, through the wall.
  SimConfig off = c;
  off.guide.enabled = false;
  GoalGuide straight(off.guide, off.lidar_bins);
  straight.reset(kArena);
  straight.update(scan.data(), -5.0, 0.0, 0.0, 6.0, 0.0, &d, &theta);
  EXPECT_FALSE(straight.guided());
  EXPECT_DOUBLE_EQ(d, 11.0);
  EXPECT_DOUBLE_EQ(theta, 0.0);
}

TEST(GoalGuide, WhatItHasSeenStaysUntilTheNextEpisode) {
  const SimConfig c = guidedConfig();
  const std::vector<float> scan = firstScan(wallAcross(3.0, 6.0), -5.0, 0.0, 6.0, 0.0);
  GoalGuide guide(c.guide, c.lidar_bins);
  guide.reset(kArena);
  double d1 = 0, t1 = 0, d2 = 0, t2 = 0;
  guide.update(scan.data(), -5.0, 0.0, 0.0, 6.0, 0.0, &d1, &t1);
  // No new returns (a scan of nothing, or none at all): the wall seen is still in the way.
  const std::vector<float> nothing(c.lidar_bins.num_bins,
                                   static_cast<float>(c.lidar_bins.max_range_m));
  guide.update(nothing.data(), -5.0, 0.0, 0.0, 6.0, 0.0, &d2, &t2);
  EXPECT_DOUBLE_EQ(d2, d1);
  EXPECT_DOUBLE_EQ(t2, t1);
  guide.update(nullptr, -5.0, 0.0, 0.0, 6.0, 0.0, &d2, &t2);
  EXPECT_DOUBLE_EQ(t2, t1);
  // A new episode forgets it.
  guide.reset(kArena);
  guide.update(nullptr, -5.0, 0.0, 0.0, 6.0, 0.0, &d2, &t2);
  EXPECT_NEAR(d2, 11.0, 1e-9);
  EXPECT_NEAR(t2, 0.0, 1e-9);
}

TEST(GoalGuide, NoPathOnTheMapIsTheStraightLine) {
  const SimConfig c = guidedConfig();
  const std::vector<float> scan = firstScan(wallAcross(0.0, 0.0), -5.0, 0.0, 6.0, 0.0);
  GoalGuide guide(c.guide, c.lidar_bins);
  guide.reset(kArena);
  double d = 0, theta = 0;
  guide.update(scan.data(), -5.0, 1.0, 0.2, 6.0, 0.0, &d, &theta);
  EXPECT_FALSE(guide.guided());
  EXPECT_TRUE(guide.path().waypoints.empty());
  double d0 = 0, theta0 = 0;
  goalGeometry(-5.0, 1.0, 0.2, 6.0, 0.0, &d0, &theta0);
  EXPECT_DOUBLE_EQ(d, d0);
  EXPECT_DOUBLE_EQ(theta, theta0);
  // Before any reset() there is no map either.
  GoalGuide fresh(c.guide, c.lidar_bins);
  fresh.update(scan.data(), -5.0, 1.0, 0.2, 6.0, 0.0, &d, &theta);
  EXPECT_FALSE(fresh.guided());
  EXPECT_DOUBLE_EQ(theta, theta0);
}

/// The simulator's state reads the guide: behind the wall its bearing differs from the straight
/// line's; in the open the state is bit for bit the paper's.
TEST(GoalGuide, SimulatorStateReadsTheGuide) {
  auto firstState = [](const SimConfig& c, const std::vector<Obstacle>& obstacles) {
    Simulator sim(c, fixedScenario(obstacles, -5.0, 0.0, 6.0, 0.0));
    sim.reset(0, 0);
    std::vector<float> state(c.stateSize());
    sim.observation(nullptr, nullptr, state.data());
    return state;
  };
  const SimConfig on = guidedConfig(), off = noiselessConfig();
  const auto wall = wallAcross(3.0, 6.0);
  const auto guided = firstState(on, wall), straight = firstState(off, wall);
  EXPECT_GT(guided[1], straight[1] + 0.2);  // (sin + 1) / 2: the bearing turned left
  EXPECT_GT(guided[0], straight[0]);        // the path is longer than the line
  EXPECT_EQ(firstState(on, {}), firstState(off, {}));
}

TEST(GoalGuide, InvalidSettingsAreNamed) {
  for (const auto& [yaml, field] : std::vector<std::pair<std::string, std::string>>{
           {"observation: {guide: {clearance_m: -1}}", "observation.guide.clearance_m"},
           {"observation: {guide: {lookahead_m: 0}}", "observation.guide.lookahead_m"},
           {"observation: {guide: {resolution_m: 2}}", "observation.guide.resolution_m"},
           {"observation: {guide: {lookahed_m: 1}}", "observation.guide.lookahed_m"}}) {
    try {
      parseSimConfig(YAML::Load(yaml), "<t>");
      FAIL() << "accepted " << yaml;
    } catch (const ConfigError& e) {
      EXPECT_EQ(e.field(), field) << e.what();
    }
  }
  EXPECT_FALSE(SimConfig{}.guide.enabled);  // the default: the straight line, the paper's
  EXPECT_TRUE(
      parseSimConfig(YAML::Load("observation: {guide: {enabled: true}}"), "<t>").guide.enabled);
}

/// The perceived-map mode of the grid planner the guide plans with: points block what they
/// should, a point seen twice changes nothing, and a start that has come close still plans.
TEST(GridPath, PerceivedMapPlansAroundThePointsAdded) {
  GridPathConfig gc;
  gc.resolution_m = 0.1;
  gc.clearance_m = 1.0;
  GridPathPlanner p(gc);
  p.clearMap(kArena);
  GridPath path = p.replan(-6.0, 0.0, 6.0, 0.0);
  ASSERT_TRUE(path.found);
  EXPECT_NEAR(path.length_m, 12.0, 1e-9);
  for (double y = -3.0; y <= 3.0; y += 0.2) p.addObstaclePoint(0.0, y);  // a 6 m wall segment
  path = p.replan(-6.0, 0.0, 6.0, 0.0);
  ASSERT_TRUE(path.found);
  EXPECT_GT(path.length_m, 2.0 * std::hypot(6.0, 4.0) - 0.3);  // around an end, 1 m clear of it
  const double length = path.length_m;
  for (double y = -3.0; y <= 3.0; y += 0.2) p.addObstaclePoint(0.0, y + 0.01);  // same cells
  EXPECT_DOUBLE_EQ(p.replan(-6.0, 0.0, 6.0, 0.0).length_m, length);
  EXPECT_NEAR(p.clearanceAt(-0.8, 0.0), 0.8, 0.1);
  // 0.8 m from the wall: no path at the clearance, but one from where the UAV is when relaxed.
  EXPECT_FALSE(p.replan(-0.8, 0.0, -6.0, 0.0).found);
  EXPECT_TRUE(p.replan(-0.8, 0.0, -6.0, 0.0, /*relax_start=*/true).found);
  // A fresh map forgets the wall.
  p.clearMap(kArena);
  EXPECT_NEAR(p.replan(-6.0, 0.0, 6.0, 0.0).length_m, 12.0, 1e-9);
}

}  // namespace
}  // namespace uav_fusion_nav
