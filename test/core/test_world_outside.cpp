// The world outside the paper: moving obstacles seen by every sensor at the right place and time,
// each disturbance's statistics against its model, and the truth collision rule.
#include <gtest/gtest.h>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include "test_helpers.h"
#include "uav_fusion_nav/core/disturbances.h"
#include "uav_fusion_nav/core/obstacle_motion.h"
#include "uav_fusion_nav/core/simulator.h"

namespace uav_fusion_nav {
namespace {

using testing::cylinder;
using testing::fixedScenario;
using testing::noiselessConfig;
using testing::writeTemp;

// ---- trajectories ----------------------------------------------------------------------------
TEST(ObstacleMotion, ShuttleReflectsAtItsTrackEnds) {
  // along x through (0, 1), track [-2, 2], from u = 1 at +1 m/s
  const ObstacleMotion m =
      ObstacleMotion::shuttle(0, 0.0, 1.0, 1.0, 0.0, 2.0, 0.0, 1.0, 0.0, 1.0, 0.0);
  EXPECT_NEAR(m.at(0.5).x_m, 1.5, 1e-12);
  EXPECT_NEAR(m.at(1.0).x_m, 2.0, 1e-12);
  EXPECT_NEAR(m.at(2.0).x_m, 1.0, 1e-12);  // back from the end
  EXPECT_DOUBLE_EQ(m.at(2.0).vx_mps, -1.0);
  EXPECT_NEAR(m.at(5.0).x_m, -2.0, 1e-12);
  EXPECT_NEAR(m.at(9.0).x_m, 2.0, 1e-12);  // period 8 s
  EXPECT_NEAR(m.at(17.5).x_m, m.at(1.5).x_m, 1e-9);
  for (double t = 0; t < 30; t += 0.37) {
    EXPECT_DOUBLE_EQ(m.at(t).y_m, 1.0);
    EXPECT_LE(std::abs(m.at(t).x_m), 2.0 + 1e-12);
  }
}

TEST(ObstacleMotion, WaypointsStayInTheRegionAtTheirSpeedWhateverIsAskedFirst) {
  const ObstacleMotion a =
      ObstacleMotion::waypoints(0, 0.0, 0.0, -3.0, 3.0, -1.0, 1.0, 0.5, 1.0, Rng(7, 1));
  const ObstacleMotion b = a;
  const MotionState late = b.at(40.0);  // b draws its legs for 40 s before any earlier time
  for (double t = 0; t < 40; t += 0.1) {
    const MotionState s = a.at(t);
    EXPECT_GE(s.x_m, -3.0 - 1e-9);
    EXPECT_LE(s.x_m, 3.0 + 1e-9);
    EXPECT_GE(s.y_m, -1.0 - 1e-9);
    EXPECT_LE(s.y_m, 1.0 + 1e-9);
    const double speed = std::hypot(s.vx_mps, s.vy_mps);
    EXPECT_GE(speed, 0.5 - 1e-9);
    EXPECT_LE(speed, 1.0 + 1e-9);
    EXPECT_DOUBLE_EQ(b.at(t).x_m, s.x_m);
    // positions follow the velocity: a short step ahead moves by v dt (within a leg)
    const MotionState n = a.at(t + 1e-4);
    EXPECT_NEAR(n.x_m - s.x_m, s.vx_mps * 1e-4, 1e-5);
  }
  EXPECT_DOUBLE_EQ(a.at(40.0).x_m, late.x_m);
}

// ---- moving obstacles in the simulator ---------------------------------------------------------
/// A scenario file with one crossing pole 5 m ahead of a UAV at (-5, 0) flying to (5, 0).
std::string crossingScenario(double speed, double span) {
  return writeTemp("crossing.yaml", R"(
arena: {x_min: -12, x_max: 12, y_min: -6.5, y_max: 6.5}
start_goal:
  pairs: [{start: [-5, 0], goal: [5, 0]}]
moving_obstacles:
  - motion: crossing
    count: [1, 1]
    speed_mps: )" + std::to_string(speed) +
                                        R"(
    position: 0.5
    span_m: )" + std::to_string(span) + R"(
    clearance_m: 0.0
    shapes: [{shape: cylinder, radius_m: 0.4, height_m: 5.0}]
)");
}

TEST(MovingObstacles, EverySensorSeesThePoleWhereItsTrajectoryIsAtEachSample) {
  SimConfig c = noiselessConfig();
  c.lidar.azimuth_resolution_deg = 0.2;
  Simulator sim(c, loadScenario(crossingScenario(0.8, 6.0)));
  sim.reset(0, 0);
  ASSERT_EQ(sim.episode().motions.size(), 1u);
  const ObstacleMotion& m = sim.episode().motions[0];
  for (int k = 0; k < 8; ++k) {
    const double t = sim.episodeTime();
    EXPECT_NEAR(t, 0.4 * k, 1e-9);
    const MotionState truth = m.at(t);
    const Obstacle& o = sim.worldObstacles().back();
    EXPECT_DOUBLE_EQ(o.x_m, truth.x_m);
    EXPECT_DOUBLE_EQ(o.y_m, truth.y_m);
    EXPECT_NEAR(truth.x_m, 0.0, 1e-9);  // the track crosses the line at its middle, x = 0
    // LiDAR: the returns of the level rings within 1 m of the pole lie on its surface
    const UavState s = sim.uavState();
    int on_pole = 0;
    for (const LidarPoint& p : sim.lidarPoints()) {
      const double wx = s.x_m + p.x * std::cos(s.yaw_rad) - p.y * std::sin(s.yaw_rad);
      const double wy = s.y_m + p.x * std::sin(s.yaw_rad) + p.y * std::cos(s.yaw_rad);
      const double d = std::hypot(wx - truth.x_m, wy - truth.y_m);
      if (d < 1.0 && p.intensity > 50) {
        EXPECT_NEAR(d, 0.4, 2e-3);
        ++on_pole;
      }
    }
    EXPECT_GT(on_pole, 10) << "t " << t;
    // Depth: the image column toward the pole's centre reads its near surface
    const DepthCameraConfig& cam = c.camera;
    const double cx = s.x_m + cam.mount.x_m, dx = truth.x_m - cx, dy = truth.y_m - s.y_m;
    const double bearing = std::atan2(dy, dx) - s.yaw_rad;
    if (std::abs(bearing) < 0.6) {
      const int u = static_cast<int>(cam.cx() - std::tan(bearing) * cam.fx());
      const float z = sim.depthImage()[static_cast<size_t>(cam.height / 2) * cam.width + u];
      const double expect = (std::hypot(dx, dy) - 0.4) * std::cos(bearing);
      EXPECT_NEAR(z, expect, 0.08) << "t " << t;
    }
    sim.step(0.0, 0.0);  // hover: the pole moves, the UAV does not
  }
}

TEST(MovingObstacles, AMovingPoleHitsAHoveringUavThroughOdeAndTheTruthRule) {
  // a pole shuttling along the line toward the start (head-on), the UAV hovering at the start
  const std::string path = writeTemp("head_on.yaml", R"(
start_goal:
  pairs: [{start: [-5, 0], goal: [5, 0]}]
moving_obstacles:
  - motion: head_on
    count: [1, 1]
    speed_mps: 1.0
    position: 0.5
    offset_m: 0.0
    clearance_m: 1.0
)");
  for (const auto rule :
       {EpisodeConfig::CollisionRule::kTruth, EpisodeConfig::CollisionRule::kLidarMin}) {
    SimConfig c = noiselessConfig();
    c.episode.collision_rule = rule;
    c.episode.d_coll_m = 0.0;  // only ODE contact can end it
    c.episode.d_pre_m = 0.01;
    Simulator sim(c, loadScenario(path));
    sim.reset(0, 0);
    while (sim.outcome() == Outcome::kRunning) sim.step(0.0, 0.0);
    EXPECT_EQ(sim.outcome(), Outcome::kCollision);
    const Obstacle& o = sim.worldObstacles().back();
    // the sphere (0.3 m) and the pole touched: centres no farther apart than the radii
    EXPECT_LE(std::hypot(o.x_m - -5.0, o.y_m), o.radius_m + 0.3 + 0.1 + 1e-9);
    EXPECT_LT(sim.minClearance(), 0.3 + 1e-9);
  }
}

TEST(MovingObstacles, TheStaticLayoutIsTheSameWithAndWithoutThem) {
  const std::string base = R"(
name: layout
start_goal:
  pairs: [{start: [-10, 0], goal: [10, 0]}]
random_obstacles:
  count: [8, 12]
  region: {x_min: -7, x_max: 7, y_min: -5, y_max: 5}
  shapes: [{shape: cylinder, radius_m: [0.3, 0.6]}]
)";
  const Scenario plain = loadScenario(writeTemp("plain.yaml", base));
  const Scenario walkers = loadScenario(writeTemp("walkers.yaml", base + R"(
moving_obstacles:
  - motion: waypoints
    count: [4, 10]
    speed_mps: [0.2, 1.5]
)"));
  for (uint64_t i = 0; i < 20; ++i) {
    const Episode a = generateEpisode(plain, 3, i), b = generateEpisode(walkers, 3, i);
    EXPECT_EQ(testing::describe(a), testing::describe(b));
    EXPECT_GE(b.moving_obstacles.size(), 4u);
    for (const Obstacle& o : b.moving_obstacles) {
      EXPECT_GE(o.signedDistance(b.start_x_m, b.start_y_m), 3.0);  // clearance_m's default
      EXPECT_GE(o.signedDistance(b.goal_x_m, b.goal_y_m), 3.0);
    }
  }
}

TEST(MovingObstacles, UnknownMotionIsRefusedNamingTheField) {
  const std::string path = writeTemp("bad_motion.yaml", R"(
start_goal:
  pairs: [{start: [-5, 0], goal: [5, 0]}]
moving_obstacles:
  - motion: orbit
    count: [1, 1]
)");
  try {
    loadScenario(path);
    FAIL() << "accepted motion: orbit";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("motion"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("orbit"), std::string::npos) << e.what();
  }
}

// ---- disturbance processes ---------------------------------------------------------------------
TEST(Disturbances, GaussMarkovRandomWalkVarianceGrowsAsIntensitySquaredTimesT) {
  const double sigma = 0.2, dt = 0.1;
  const int runs = 4000, steps = 100;  // 10 s
  GaussMarkov g(sigma, 0.0, dt);
  Rng rng(1);
  double sum2 = 0;
  for (int r = 0; r < runs; ++r) {
    g.reset(0.0);
    for (int k = 0; k < steps; ++k) g.step(rng);
    sum2 += g.value() * g.value();
  }
  // variance sigma^2 t = 0.4; the estimate's relative SD is sqrt(2 / runs) ~ 2.2 %
  EXPECT_NEAR(sum2 / runs, sigma * sigma * steps * dt, 0.4 * 0.08);
}

TEST(Disturbances, WindGustsHaveTheirStdAndCorrelationTimeAndTheMeanWindItsSteadyDrift) {
  WindConfig w;
  w.mean_mps = 3.0;
  w.gust_std_mps = 1.0;
  w.gust_time_s = 2.0;
  w.drag_kg_s = 0.3;
  w.rejection_time_s = 0.5;
  const double dt = 0.1, mass = 1.5;
  WindProcess p(w, mass, dt);
  Rng rng(5);
  p.reset(rng);
  const int n = 200000;
  std::vector<double> gx(n);
  double drift_along = 0, wind_along = 0;
  // the mean's direction: average the wind over the run
  for (int k = 0; k < n; ++k) {
    p.step(rng);
    gx[k] = p.windX();
    wind_along += p.windX();
    drift_along += p.driftX();
  }
  const double mean_x = wind_along / n;
  double var = 0, cov = 0;
  const int lag = static_cast<int>(std::lround(w.gust_time_s / dt));
  for (int k = 0; k < n; ++k) var += (gx[k] - mean_x) * (gx[k] - mean_x);
  for (int k = 0; k + lag < n; ++k) cov += (gx[k] - mean_x) * (gx[k + lag] - mean_x);
  var /= n;
  cov /= (n - lag);
  EXPECT_NEAR(std::sqrt(var), w.gust_std_mps, 0.05);
  EXPECT_NEAR(cov / var, std::exp(-1.0), 0.05);  // autocorrelation e^-1 one correlation time on
  // steady drift = drag x mean wind x rejection time / mass, per axis, on average
  EXPECT_NEAR(drift_along / n, w.drag_kg_s * mean_x * w.rejection_time_s / mass, 0.01);
}

TEST(Disturbances, WindPushesTheUavDownwindUntilTheLoopCancelsIt) {
  SimConfig c = noiselessConfig();
  c.wind.mean_mps = 4.0;  // gusts off: a steady wind
  c.episode.max_decisions = 1000;
  Simulator sim(c, fixedScenario({}, 0, 0, 10, 0));
  sim.reset(0, 0);
  for (int k = 0; k < 20; ++k) sim.step(0.0, 0.0);  // hover 8 s: 16 rejection time constants
  const double wx = sim.wind().windX(), wy = sim.wind().windY();
  ASSERT_NEAR(std::hypot(wx, wy), 4.0, 1e-9);
  const double steady = c.wind.drag_kg_s * 4.0 * c.wind.rejection_time_s / c.uav.mass_kg;  // 0.4
  EXPECT_NEAR(std::hypot(sim.wind().driftX(), sim.wind().driftY()), steady, 1e-3);
  const UavState a = sim.uavState();
  sim.step(0.0, 0.0);
  const UavState b = sim.uavState();
  // the body moves downwind at the steady drift, though commanded to hover
  EXPECT_NEAR((b.x_m - a.x_m) / 0.4, sim.wind().driftX(), 1e-3);
  EXPECT_NEAR((b.y_m - a.y_m) / 0.4, sim.wind().driftY(), 1e-3);
}

TEST(Disturbances, OdometryDriftMovesWhatTheStackSeesNotTheTruth) {
  SimConfig c = noiselessConfig();
  c.odometry.position_walk_m_sqrt_s = 0.3;
  c.odometry.yaw_walk_rad_sqrt_s = 0.02;
  c.episode.max_decisions = 1000;
  SimConfig clean = noiselessConfig();
  clean.episode.max_decisions = 1000;
  Simulator drifted(c, fixedScenario({}, 0, 0, 10, 0)),
      truth(clean, fixedScenario({}, 0, 0, 10, 0));
  double sum2 = 0;
  const int episodes = 300, steps = 25;  // 10 s each
  for (int e = 0; e < episodes; ++e) {
    drifted.reset(0, e);
    truth.reset(0, e);
    for (int k = 0; k < steps; ++k) {
      drifted.step(0.5, 0.1);
      truth.step(0.5, 0.1);
    }
    // the physics is the drift-free simulator's, the odometry is off by a random walk
    ASSERT_DOUBLE_EQ(drifted.uavState().x_m, truth.uavState().x_m);
    const UavState o = drifted.odometryState(), s = drifted.uavState();
    sum2 += (o.x_m - s.x_m) * (o.x_m - s.x_m) + (o.y_m - s.y_m) * (o.y_m - s.y_m);
  }
  // E[dx^2 + dy^2] = 2 sigma^2 t = 1.8 m^2 at 10 s
  EXPECT_NEAR(sum2 / episodes, 2 * 0.09 * 10.0, 1.8 * 0.2);
  // the observation's goal distance is the odometry's
  float state[16];
  drifted.observation(nullptr, nullptr, state);
  const UavState o = drifted.odometryState();
  const double d_odom = std::hypot(10 - o.x_m, 0 - o.y_m);
  EXPECT_NEAR(state[0] * c.distance_max_m, d_odom, 1e-4);
}

TEST(Disturbances, CommandDelayAppliesEachCommandThatManyPhysicsStepsLate) {
  SimConfig c = noiselessConfig();
  c.uav.command_delay_s = 0.2;  // 2 physics steps
  SimConfig now = noiselessConfig();
  ASSERT_EQ(c.uav.commandDelaySteps(), 2);
  Simulator late(c, fixedScenario({}, 0, 0, 10, 0)), direct(now, fixedScenario({}, 0, 0, 10, 0));
  late.reset(0, 0);
  direct.reset(0, 0);
  // direct: 2 physics steps of hover, then the command; late: the command, delayed by 2 steps
  std::vector<UavState> a, b;
  for (int k = 0; k < 12; ++k) {
    late.stepPhysics(k < 6 ? 1.0 : -0.5, 0.3);
    direct.stepPhysics(k < 2 ? 0.0 : (k - 2 < 6 ? 1.0 : -0.5), k < 2 ? 0.0 : 0.3);
    a.push_back(late.uavState());
    b.push_back(direct.uavState());
  }
  for (size_t k = 0; k < a.size(); ++k) {
    EXPECT_DOUBLE_EQ(a[k].x_m, b[k].x_m) << k;
    EXPECT_DOUBLE_EQ(a[k].yaw_rad, b[k].yaw_rad) << k;
  }
}

TEST(Disturbances, VelocityLagIsFirstOrderInOdeAndInPredictStep) {
  UavConfig u;
  u.velocity_lag_s = 0.5;
  u.accel_max_mps2 = 100.0;  // the lag alone shapes the response
  UavWorld world(u);
  world.resetUav(0, 0, 0);
  UavState predicted;
  for (int k = 1; k <= 10; ++k) {
    world.step(1.0, 0.0);
    predicted = predictStep(u, predicted, 1.0, 0.0);
    const double t = k * u.dt_s;
    EXPECT_NEAR(world.state().v_mps, 1.0 - std::exp(-t / u.velocity_lag_s), 1e-6) << k;
    EXPECT_NEAR(predicted.v_mps, world.state().v_mps, 1e-6);
    EXPECT_NEAR(predicted.x_m, world.state().x_m, 1e-6);
  }
}

TEST(Disturbances, LidarNoiseGrowsWithRangeAsConfigured) {
  LidarConfig l;
  l.rings = 1;
  l.elevation_min_deg = l.elevation_max_deg = 0.0;
  l.azimuth_resolution_deg = 0.5;
  l.noise_std_m = 0.01;
  l.noise_std_per_m = 0.002;
  l.noise_std_per_m2 = 0.0005;
  Lidar lidar(l);
  Rng rng(3);
  for (double r : {2.0, 8.0}) {
    // a cylinder around the sensor: every return at range r
    double sum = 0, sum2 = 0;
    int n = 0;
    for (int rep = 0; rep < 40; ++rep) {
      std::vector<Obstacle> wall;
      for (int k = 0; k < 4; ++k) {  // four walls of a box of half-size r around the sensor
        Obstacle b = testing::box(k == 0   ? r + 0.5
                                  : k == 1 ? -r - 0.5
                                           : 0,
                                  k == 2   ? r + 0.5
                                  : k == 3 ? -r - 0.5
                                           : 0,
                                  k < 2 ? 1.0 : 4 * r, k < 2 ? 4 * r : 1.0, 0.0);
        wall.push_back(b);
      }
      std::vector<LidarPoint> pts;
      lidar.render(wall, SensorPose{0, 0, 1.0, 0}, rng, &pts);
      for (const LidarPoint& p : pts) {
        // the columns within 2 degrees of straight ahead, on the wall x = r: x = r + noise
        if (p.x < 0 || std::abs(std::atan2(p.y, p.x)) > 0.035) continue;
        const double e = p.x - r;
        sum += e;
        sum2 += e * e;
        ++n;
      }
    }
    ASSERT_GT(n, 30);
    const double std_hat = std::sqrt(sum2 / n - (sum / n) * (sum / n));
    EXPECT_NEAR(std_hat, l.noiseStd(r), 0.3 * l.noiseStd(r)) << "range " << r;
  }
}

TEST(Disturbances, LatencyShowsTheWorldAsItWasThatLongAgo) {
  SimConfig c = noiselessConfig();
  c.lidar.latency_s = 0.2;
  c.camera.latency_s = 0.2;
  SimConfig now = noiselessConfig();
  const std::string scenario = crossingScenario(1.0, 6.0);
  Simulator late(c, loadScenario(scenario)), direct(now, loadScenario(scenario));
  late.reset(0, 0);
  direct.reset(0, 0);
  std::vector<std::vector<LidarPoint>> scans;
  std::vector<std::vector<float>> images;
  for (int k = 0; k < 16; ++k) {  // physics steps of 0.1 s, sensors rendered after each
    late.stepPhysics(0.6, 0.2);
    direct.stepPhysics(0.6, 0.2);
    late.renderLidar();
    late.renderDepth();
    direct.renderLidar();
    direct.renderDepth();
    scans.push_back(direct.lidarPoints());
    images.push_back(direct.depthImage());
    if (k < 2) continue;
    // the delayed scan is the direct one of two physics steps before (pose and pole both)
    const std::vector<LidarPoint>& then = scans[k - 2];
    ASSERT_EQ(late.lidarPoints().size(), then.size()) << k;
    for (size_t i = 0; i < then.size(); ++i) {
      EXPECT_NEAR(late.lidarPoints()[i].x, then[i].x, 1e-4);
      EXPECT_NEAR(late.lidarPoints()[i].y, then[i].y, 1e-4);
    }
    for (size_t i = 0; i < images[k - 2].size(); ++i) {
      ASSERT_NEAR(late.depthImage()[i], images[k - 2][i], 1e-4) << k << " " << i;
    }
  }
}

// ---- the collision judge -----------------------------------------------------------------------
TEST(CollisionRule, TruthIgnoresLidarNoiseAndTheLidarRuleDoesNot) {
  // pass a pole at 1.1 m: never within d_coll = 1 m, but noisy returns are
  SimConfig truth = loadSimConfig(testing::sourcePath("config/sim.yaml"));
  truth.lidar.noise_std_m = 0.15;
  SimConfig lidar = truth;
  lidar.episode.collision_rule = EpisodeConfig::CollisionRule::kLidarMin;
  const Scenario s = fixedScenario({cylinder(0, 1.5, 0.4)}, -5, 0, 5, 0);
  int lidar_collisions = 0;
  for (uint64_t i = 0; i < 10; ++i) {
    Simulator a(truth, s), b(lidar, s);
    a.reset(0, i);
    b.reset(0, i);
    while (a.outcome() == Outcome::kRunning) a.step(1.0, 0.0);
    while (b.outcome() == Outcome::kRunning) b.step(1.0, 0.0);
    EXPECT_EQ(a.outcome(), Outcome::kSuccess) << i;
    EXPECT_NEAR(a.minClearance(), 1.1, 1e-6);
    lidar_collisions += b.outcome() == Outcome::kCollision;
  }
  EXPECT_GE(lidar_collisions, 5);
}

TEST(CollisionRule, TruthEndsTheFlightAtThePhysicsStepThatComesWithinDcoll) {
  SimConfig c = noiselessConfig();
  c.episode.collision_rule = EpisodeConfig::CollisionRule::kTruth;
  Simulator sim(c, fixedScenario({cylinder(0, 0, 0.5)}, -5, 0, 5, 0));
  sim.reset(0, 0);
  while (sim.outcome() == Outcome::kRunning) sim.step(1.0, 0.0);
  EXPECT_EQ(sim.outcome(), Outcome::kCollision);
  // surface at x = -0.5: clearance below 1 m from x > -1.5, by at most one step of 0.1 m
  EXPECT_GT(sim.uavState().x_m, -1.5);
  EXPECT_LT(sim.uavState().x_m, -1.4 + 1e-6);
  EXPECT_LT(sim.minClearance(), 1.0);
  EXPECT_DOUBLE_EQ(sim.minClearance(), sim.clearance());
}

TEST(CollisionRule, IsReadByNameAndAnUnknownOneIsRefusedNamingTheField) {
  EXPECT_EQ(parseSimConfig(YAML::Load("episode: {collision_rule: lidar_min}"), "<t>")
                .episode.collision_rule,
            EpisodeConfig::CollisionRule::kLidarMin);
  EXPECT_EQ(parseSimConfig(YAML::Load("{}"), "<t>").episode.collision_rule,
            EpisodeConfig::CollisionRule::kTruth);
  EXPECT_EQ(testing::refusedField(
                [] { parseSimConfig(YAML::Load("episode: {collision_rule: sonar}"), "<t>"); }),
            "episode.collision_rule");
}

}  // namespace
}  // namespace uav_fusion_nav
