// The feasibility oracle (grid path planner + pure-pursuit tracker) and the broad scenario
// generator that uses it: paths exist exactly when the geometry allows, flown episodes succeed,
// generated layouts are feasible, deterministic and, for a mixture, the component's own.
#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <string>
#include <utility>
#include <vector>

#include "test_helpers.h"
#include "uav_fusion_nav/core/config_error.h"
#include "uav_fusion_nav/core/grid_path.h"
#include "uav_fusion_nav/core/oracle_planner.h"

namespace uav_fusion_nav {
namespace {

using testing::box;
using testing::cylinder;
using testing::sourcePath;

const Region kArena{-12.0, 12.0, -6.5, 6.5};

/// A wall across the arena at x = 0 from y_min to y_max, with an opening [o0, o1] in y.
std::vector<Obstacle> wallWithOpening(double o0, double o1) {
  return testing::wallAcross(kArena, o0, o1);
}

TEST(GridPath, EmptyArenaGivesTheStraightLine) {
  GridPathPlanner p;
  const GridPath path = p.plan({}, kArena, -10.0, -3.0, 10.0, 4.0);
  ASSERT_TRUE(path.found);
  EXPECT_NEAR(path.length_m, std::hypot(20.0, 7.0), 0.05);
  EXPECT_EQ(path.waypoints.size(), 2u);  // the shortcuts leave start and goal only
}

TEST(GridPath, DetoursAroundAnObstacleKeepingTheClearance) {
  GridPathConfig c;
  c.clearance_m = 1.15;
  GridPathPlanner p(c);
  const GridPath path = p.plan({cylinder(0.0, 0.0, 1.0)}, kArena, -8.0, 0.0, 8.0, 0.0);
  ASSERT_TRUE(path.found);
  EXPECT_GT(path.length_m, 16.0);
  EXPECT_LT(path.length_m, 16.8);
  // Every point of the polyline keeps the clearance from the cylinder's surface (1 cell slack).
  for (size_t k = 0; k + 1 < path.waypoints.size(); ++k) {
    for (int i = 0; i <= 20; ++i) {
      const double t = i / 20.0;
      const double x = path.waypoints[k].x + t * (path.waypoints[k + 1].x - path.waypoints[k].x);
      const double y = path.waypoints[k].y + t * (path.waypoints[k + 1].y - path.waypoints[k].y);
      EXPECT_GE(std::hypot(x, y) - 1.0, 1.15 - 0.1) << "at (" << x << ", " << y << ")";
    }
  }
}

TEST(GridPath, NoPathWhenAWallClosesTheArena) {
  GridPathPlanner p;
  std::vector<Obstacle> wall{box(0.0, 0.0, 0.3, 20.0, 0.0)};
  EXPECT_FALSE(p.plan(wall, kArena, -8.0, 0.0, 8.0, 0.0).found);
}

TEST(GridPath, PassesAnOpeningWiderThanTwiceTheClearanceOnly) {
  GridPathConfig c;
  c.clearance_m = 1.15;
  GridPathPlanner p(c);
  const GridPath wide = p.plan(wallWithOpening(1.0, 3.6), kArena, -8.0, 0.0, 8.0, 0.0);
  ASSERT_TRUE(wide.found);
  bool through = false;  // some waypoint or segment crosses x = 0 inside the opening
  for (size_t k = 0; k + 1 < wide.waypoints.size(); ++k) {
    const Point2 a = wide.waypoints[k], b = wide.waypoints[k + 1];
    if ((a.x <= 0.0) != (b.x <= 0.0)) {
      const double y = a.y + (0.0 - a.x) / (b.x - a.x) * (b.y - a.y);
      through = through || (y > 1.0 + 1.0 && y < 3.6 - 1.0);
    }
  }
  EXPECT_TRUE(through);
  EXPECT_FALSE(p.plan(wallWithOpening(1.0, 3.2), kArena, -8.0, 0.0, 8.0, 0.0).found);  // 2.2 m
}

TEST(GridPath, EndsInsideAnInflatedObstacleOrOutsideTheArenaAreInfeasible) {
  GridPathPlanner p;
  EXPECT_FALSE(p.plan({cylinder(-8.0, 0.5, 0.3)}, kArena, -8.0, 0.0, 8.0, 0.0).found);
  EXPECT_FALSE(p.plan({}, kArena, -8.0, 0.0, 12.5, 0.0).found);
}

TEST(GridPath, IgnoresObstaclesBelowTheMinimumHeight) {
  GridPathConfig c;
  c.min_height_m = 1.0;
  GridPathPlanner p(c);
  std::vector<Obstacle> low{box(0.0, 0.0, 0.3, 20.0, 0.0, 0.8)};
  EXPECT_TRUE(p.plan(low, kArena, -8.0, 0.0, 8.0, 0.0).found);
}

TEST(GoalField, InTheOpenIsTheStraightLineWithinThreePercent) {  // and one cell at the goal
  GridPathPlanner p;
  ASSERT_TRUE(p.buildGoalField({}, kArena, 10.0, 4.0));
  for (const auto& [x, y] : std::vector<std::pair<double, double>>{
           {10.0, 4.0}, {9.5, 4.2}, {-10.0, -3.0}, {0.0, 4.0}, {3.3, -5.1}, {-11.0, 6.0}}) {
    const double e = std::hypot(10.0 - x, 4.0 - y);
    EXPECT_NEAR(p.goalDistance(x, y), e, 0.1 + 0.03 * e) << "at (" << x << ", " << y << ")";
  }
}

TEST(GoalField, BehindAWallIsTheLengthOfTheDetour) {
  GridPathConfig c;
  c.clearance_m = 0.8;
  GridPathPlanner p(c);
  const std::vector<Obstacle> wall = wallWithOpening(2.0, 5.0);
  ASSERT_TRUE(p.buildGoalField(wall, kArena, 4.0, 0.0));
  const GridPath detour = p.plan(wall, kArena, -4.0, 0.0, 4.0, 0.0);  // the exact shortest path
  ASSERT_TRUE(detour.found);
  EXPECT_GT(detour.length_m, 9.0);  // the straight line is 8 m
  EXPECT_NEAR(p.goalDistance(-4.0, 0.0), detour.length_m, 0.03 * detour.length_m);
  // Flying toward the opening brings the goal nearer along the free path though farther in a
  // straight line; flying at the wall does the opposite.
  EXPECT_LT(p.goalDistance(-4.0, 1.0), p.goalDistance(-4.0, 0.0) - 0.3);
  EXPECT_GT(p.goalDistance(-4.0, -1.0), p.goalDistance(-4.0, 0.0) + 0.3);
}

TEST(GoalField, UnreachedCellsAndABlockedGoalAreInfinite) {
  GridPathPlanner p;
  const std::vector<Obstacle> closed{box(0.0, 0.0, 0.3, 20.0, 0.0)};
  ASSERT_TRUE(p.buildGoalField(closed, kArena, 4.0, 0.0));
  EXPECT_TRUE(std::isfinite(p.goalDistance(3.0, 0.0)));
  EXPECT_TRUE(std::isinf(p.goalDistance(-4.0, 0.0)));  // the far side of a closing wall
  EXPECT_FALSE(p.buildGoalField({cylinder(4.0, 0.3, 0.3)}, kArena, 4.0, 0.0));
  EXPECT_TRUE(std::isinf(p.goalDistance(3.0, 0.0)));
}

/// Flies every episode 0..n-1 of `scenario` with the oracle; returns the successes.
int flyOracle(const Scenario& scenario, int n, uint64_t seed = 0) {
  const SimConfig cfg = loadSimConfig(sourcePath("config/sim.yaml"));
  Simulator sim(cfg, scenario);
  OraclePlanner oracle(cfg);
  int successes = 0;
  for (int i = 0; i < n; ++i) {
    sim.reset(seed, i);
    if (!oracle.reset(sim.episode())) continue;
    StepResult r;
    do {
      const VelocityCommand c = oracle.command(sim.uavState());
      r = sim.step(c.v_mps, c.w_radps);
    } while (!r.terminated && !r.truncated);
    successes += r.outcome == Outcome::kSuccess;
  }
  return successes;
}

TEST(Oracle, FliesThroughAWallOpening) {
  Scenario s = testing::fixedScenario(wallWithOpening(-1.5, 1.5), -8.0, 3.0, 8.0, -3.0);
  EXPECT_EQ(flyOracle(s, 3), 3);
}

TEST(Oracle, StandsStillWithoutAPath) {
  const SimConfig cfg = loadSimConfig(sourcePath("config/sim.yaml"));
  Scenario s = testing::fixedScenario({box(0.0, 0.0, 0.3, 20.0, 0.0)}, -8.0, 0.0, 8.0, 0.0);
  Simulator sim(cfg, s);
  OraclePlanner oracle(cfg);
  EXPECT_FALSE(oracle.reset(sim.episode()));
  const VelocityCommand c = oracle.command(sim.uavState());
  EXPECT_EQ(c.v_mps, 0.0);
  EXPECT_EQ(c.w_radps, 0.0);
}

TEST(Oracle, FliesTheBroadFamiliesAndTheValidationFamilies) {
  for (const char* f :
       {"scenarios/broad/clutter.yaml", "scenarios/broad/walls.yaml", "scenarios/broad/rows.yaml",
        "scenarios/validation/forest.yaml", "scenarios/validation/baffles.yaml"}) {
    const Scenario s = loadScenario(sourcePath(f));
    EXPECT_GE(flyOracle(s, 10), 9) << f;
  }
}

TEST(Oracle, RefusesAnInvalidParameterNamingIt) {
  OracleConfig c;
  c.lookahead_m = -1.0;
  try {
    OraclePlanner o(loadSimConfig(sourcePath("config/sim.yaml")), c);
    FAIL() << "no error";
  } catch (const ConfigError& e) {
    EXPECT_EQ(e.field(), "oracle.lookahead_m");
  }
}

TEST(BroadScenarios, EveryLayoutIsFeasibleAndReproducible) {
  const Scenario s = loadScenario(sourcePath("scenarios/training_broad.yaml"));
  for (uint64_t i = 0; i < 60; ++i) {
    const Episode a = generateEpisode(s, 3, i);
    EXPECT_TRUE(a.feasible) << "episode " << i << " of " << a.family;
    EXPECT_GT(a.planned_path_m, 0.0);
    EXPECT_LE(a.planned_path_m, 24.0);
    const Episode b = generateEpisode(s, 3, i);
    ASSERT_EQ(a.obstacles.size(), b.obstacles.size());
    for (size_t k = 0; k < a.obstacles.size(); ++k) {
      EXPECT_EQ(a.obstacles[k].x_m, b.obstacles[k].x_m);
      EXPECT_EQ(a.obstacles[k].y_m, b.obstacles[k].y_m);
      EXPECT_EQ(a.obstacles[k].size_x_m, b.obstacles[k].size_x_m);
      EXPECT_EQ(a.obstacles[k].radius_m, b.obstacles[k].radius_m);
      EXPECT_EQ(a.obstacles[k].height_m, b.obstacles[k].height_m);
    }
    EXPECT_EQ(a.start_x_m, b.start_x_m);
    EXPECT_EQ(a.goal_y_m, b.goal_y_m);
    EXPECT_EQ(a.start_yaw_rad, b.start_yaw_rad);
  }
}

TEST(BroadScenarios, AMixtureEpisodeIsItsComponentsOwnAndEveryComponentIsDrawn) {
  const Scenario mix = loadScenario(sourcePath("scenarios/training_broad.yaml"));
  ASSERT_EQ(mix.components.size(), 5u);
  std::map<std::string, int> drawn;
  for (uint64_t i = 0; i < 200; ++i) {
    const Episode e = generateEpisode(mix, 1, i);
    ++drawn[e.family];
    if (i < 20) {
      const Scenario* comp = nullptr;
      for (const auto& c : mix.components) comp = c.name == e.family ? &c : comp;
      ASSERT_NE(comp, nullptr) << e.family;
      const Episode own = generateEpisode(*comp, 1, i);
      EXPECT_EQ(own.obstacles.size(), e.obstacles.size());
      EXPECT_EQ(own.start_x_m, e.start_x_m);
      EXPECT_EQ(own.goal_x_m, e.goal_x_m);
    }
  }
  EXPECT_EQ(drawn.size(), 5u);
  // weights 1 : 3 : 2 : 1.5 : 2.5 of 10; 200 draws: clutter about 60
  EXPECT_GT(drawn["clutter"], 40);
  EXPECT_LT(drawn["open"], drawn["clutter"]);
}

TEST(BroadScenarios, StartAndGoalAnywhereCoverEveryDirection) {
  const Scenario s = loadScenario(sourcePath("scenarios/broad/open.yaml"));
  int quadrant[4] = {0, 0, 0, 0};
  for (uint64_t i = 0; i < 200; ++i) {
    const Episode e = generateEpisode(s, 0, i);
    const double d = std::hypot(e.goal_x_m - e.start_x_m, e.goal_y_m - e.start_y_m);
    EXPECT_GE(d, 5.0);
    EXPECT_LE(d, 22.0);
    const double bearing = std::atan2(e.goal_y_m - e.start_y_m, e.goal_x_m - e.start_x_m);
    ++quadrant[static_cast<int>(std::floor((bearing + M_PI) / (0.5 * M_PI))) % 4];
  }
  for (int q : quadrant) EXPECT_GT(q, 20);
}

TEST(BroadScenarios, WallsHaveOpeningsAndRowsKeepTheirGaps) {
  const Scenario rows = loadScenario(sourcePath("scenarios/broad/rows.yaml"));
  for (uint64_t i = 0; i < 20; ++i) {
    const Episode e = generateEpisode(rows, 0, i);
    // Neighbouring pillars of one row (consecutive, one height per row) keep >= 2.3 m.
    int pairs = 0;
    for (size_t a = 4; a + 1 < e.obstacles.size(); ++a) {
      const Obstacle &p = e.obstacles[a], &q = e.obstacles[a + 1];
      if (p.height_m != q.height_m) continue;
      ++pairs;
      EXPECT_GE(std::hypot(p.x_m - q.x_m, p.y_m - q.y_m) - p.radius_m - q.radius_m, 2.3 - 1e-9)
          << "episode " << i << ", pillars " << a << " and " << a + 1;
    }
    EXPECT_GT(pairs, 0) << "episode " << i;
  }
  const Scenario walls = loadScenario(sourcePath("scenarios/broad/walls.yaml"));
  for (uint64_t i = 0; i < 20; ++i) {
    const Episode e = generateEpisode(walls, 0, i);
    EXPECT_GE(e.obstacles.size(), 6u);  // 4 arena walls + at least two wall segments
    EXPECT_TRUE(e.feasible);
  }
}

TEST(BroadScenarios, ArenaWallsAreSeenByTheLidar) {
  const SimConfig cfg = testing::noiselessConfig();
  Scenario s = testing::fixedScenario({}, 0.0, 5.0, 8.0, 5.0);  // 1.5 m from the y_max edge
  s.arena_walls.enabled = true;
  Simulator sim(cfg, s);
  sim.reset(0, 0);
  EXPECT_EQ(sim.episode().obstacles.size(), 4u);
  EXPECT_NEAR(sim.minObstacleRange(), 1.5, 0.05);
}

TEST(BroadScenarios, UnknownMixtureFileIsNamed) {
  const std::string path = testing::writeTemp("mix_bad.yaml", "mixture:\n  - {file: nope.yaml}\n");
  try {
    loadScenario(path);
    FAIL() << "no error";
  } catch (const ConfigError& e) {
    EXPECT_EQ(e.field(), "mixture[0].file");
  }
  // Regression: a name longer than NAME_MAX threw std::filesystem::filesystem_error.
  const std::string too_long = testing::writeTemp(
      "mix_long.yaml", "mixture:\n  - {file: " + std::string(300, 'a') + ".yaml}\n");
  try {
    loadScenario(too_long);
    FAIL() << "no error";
  } catch (const ConfigError& e) {
    EXPECT_EQ(e.field(), "mixture[0].file");
  }
}

TEST(BroadScenarios, MixtureContainingItselfIsNamed) {
  // Regression (fuzz_scenario): a mixture naming itself, directly or through another file,
  // recursed until the stack overflowed.
  for (const auto& [name, text] : std::vector<std::pair<std::string, std::string>>{
           {"mix_self.yaml", "mixture:\n  - {file: mix_self.yaml}\n"},
           {"mix_a.yaml", "mixture:\n  - {file: mix_b.yaml}\n"}}) {
    testing::writeTemp("mix_b.yaml", "mixture:\n  - {file: ./mix_a.yaml, weight: 2}\n");
    const std::string path = testing::writeTemp(name, text);
    try {
      loadScenario(path);
      FAIL() << name << ": no error";
    } catch (const ConfigError& e) {
      EXPECT_EQ(e.field(), "mixture[0].file") << name;
      EXPECT_NE(std::string(e.what()).find("cannot contain itself"), std::string::npos) << e.what();
    }
  }
}

/// Flies an episode with the oracle (foresight: with the episode time, else the path alone).
Outcome flyOracle(Simulator& sim, OraclePlanner& oracle, bool foresight, uint64_t index) {
  sim.reset(0, index);
  oracle.reset(sim.episode());
  while (sim.outcome() == Outcome::kRunning) {
    const VelocityCommand c = foresight ? oracle.command(sim.uavState(), sim.episodeTime())
                                        : oracle.command(sim.uavState());
    sim.step(c.v_mps, c.w_radps);
  }
  return sim.outcome();
}

TEST(Oracle, ForesightOfMovingObstaclesAvoidsWhatThePathAloneHits) {
  // poles coming down the empty start-goal line: the path is the line, tracking it meets them
  const std::string path = testing::writeTemp("oracle_head_on.yaml", R"(
start_goal:
  pairs: [{start: [-8, 0], goal: [8, 0]}]
moving_obstacles:
  - motion: head_on
    count: [1, 1]
    speed_mps: [0.4, 0.9]
    position: [0.5, 0.9]
    offset_m: [0.0, 0.3]
    clearance_m: 2.0
)");
  SimConfig c = testing::noiselessConfig();
  c.episode.max_decisions = 140;
  Simulator sim(c, loadScenario(path));
  OraclePlanner oracle(c);
  int blind = 0, seeing = 0;
  for (uint64_t i = 0; i < 10; ++i) {
    blind += flyOracle(sim, oracle, false, i) == Outcome::kSuccess;
    seeing += flyOracle(sim, oracle, true, i) == Outcome::kSuccess;
  }
  EXPECT_LE(blind, 2);
  EXPECT_GE(seeing, 9);
}

TEST(Oracle, PassesASlowPoleAheadOnItsPath) {
  // a pole moving toward the goal at a third of the UAV's speed, on the line: following it
  // times out, passing it beside the path succeeds
  const std::string path = testing::writeTemp("oracle_overtaking.yaml", R"(
start_goal:
  pairs: [{start: [-10, 0], goal: [10, 0]}]
moving_obstacles:
  - motion: overtaking
    count: [1, 1]
    speed_mps: [0.2, 0.35]
    position: [0.2, 0.3]
    offset_m: [0.0, 0.3]
    clearance_m: 2.0
)");
  SimConfig c = testing::noiselessConfig();
  c.episode.max_decisions = 100;
  Simulator sim(c, loadScenario(path));
  OraclePlanner oracle(c);
  int passed = 0;
  for (uint64_t i = 0; i < 10; ++i) passed += flyOracle(sim, oracle, true, i) == Outcome::kSuccess;
  EXPECT_GE(passed, 9);
}

TEST(Oracle, WithoutMovingObstaclesForesightChangesNothing) {
  const SimConfig c = testing::noiselessConfig();
  Simulator sim(c, loadScenario(sourcePath("scenarios/generalization_2.yaml")));
  OraclePlanner oracle(c);
  sim.reset(0, 3);
  oracle.reset(sim.episode());
  for (int k = 0; k < 30 && sim.outcome() == Outcome::kRunning; ++k) {
    const VelocityCommand a = oracle.command(sim.uavState(), sim.episodeTime());
    const VelocityCommand b = oracle.command(sim.uavState());
    EXPECT_EQ(a.v_mps, b.v_mps);
    EXPECT_EQ(a.w_radps, b.w_radps);
    sim.step(a.v_mps, a.w_radps);
  }
}

}  // namespace
}  // namespace uav_fusion_nav
