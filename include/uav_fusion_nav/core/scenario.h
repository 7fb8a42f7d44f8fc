// Scenarios: arena, obstacles (fixed and/or random) and start/goal rules, loaded from YAML files in
// scenarios/, and the deterministic episode generator: same (scenario, seed, index), same episode.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "uav_fusion_nav/core/geometry.h"
#include "uav_fusion_nav/core/obstacle_motion.h"

namespace uav_fusion_nav {

/// Axis-aligned rectangle in the world frame, metres.
struct Region {
  double x_min = 0.0, x_max = 0.0, y_min = 0.0, y_max = 0.0;
  bool contains(double x, double y) const {
    return x >= x_min && x <= x_max && y >= y_min && y <= y_max;
  }
};

/// Closed interval [lo, hi] to sample from uniformly (lo == hi: a constant).
struct Interval {
  double lo = 0.0, hi = 0.0;
};

/// One kind of random obstacle; a kind is drawn with probability weight / sum of weights.
struct RandomShape {
  ObstacleShape shape = ObstacleShape::kCylinder;
  double weight = 1.0;
  Interval radius_m{0.3, 0.6};  //!< metres, cylinders
  Interval size_x_m{0.5, 1.5};  //!< metres, boxes
  Interval size_y_m{0.5, 1.5};  //!< metres, boxes
  bool square = false;          //!< boxes: size_y = size_x
  Interval yaw_rad{-3.14159, 3.14159};
  Interval height_m{4.0, 6.0};
};

struct RandomObstacles {
  int count_min = 0, count_max = 0;  //!< obstacles per episode, uniform in [min, max]
  Region region;                     //!< centres are drawn here
  std::vector<RandomShape> shapes;
  double min_gap_m = 1.0;    //!< metres between any two obstacles (a lower bound on the gap)
  double clearance_m = 2.0;  //!< metres from start and goal to any obstacle surface
  int max_attempts = 200;    //!< per obstacle, before giving up on placing it
  /// Share of the obstacles whose centre is drawn near the straight start-goal segment instead of
  /// in `region`: at a uniform fraction of the segment, offset sideways by on_path_offset_m.
  double on_path_fraction = 0.0;
  Interval on_path_offset_m{0.0, 1.0};  //!< metres, absolute sideways offset (random side)
};

/// Straight walls with openings, or rows of pillars, placed across the start-goal line (or at any
/// orientation), as used to build corridors, rooms and fences. Each wall is clipped to the arena.
struct Structures {
  enum class Kind { kWall, kRow };
  Kind kind = Kind::kWall;
  int count_min = 0, count_max = 0;     //!< structures per episode
  bool across = true;                   //!< perpendicular to the start-goal line (else any angle)
  Interval position{0.3, 0.7};          //!< where it crosses the start-goal segment (fraction)
  Interval angle_jitter_rad{0.0, 0.0};  //!< added to the orientation (signed, uniform)
  Interval length_m{30.0, 30.0};        //!< metres before clipping to the arena
  Interval thickness_m{0.2, 0.4};       //!< metres, walls
  Interval height_m{3.0, 6.0};          //!< metres
  int openings_min = 1, openings_max = 1;  //!< walls: gaps per wall
  Interval opening_m{2.4, 4.0};            //!< metres, walls: width of each gap
  Interval gap_m{2.3, 3.5};     //!< metres, rows: free space between neighbouring pillars
  Interval radius_m{0.1, 0.4};  //!< metres, rows: pillar radius
  int max_attempts = 50;        //!< per structure
};

/// Walls along the arena boundary (inner faces on it) that every sensor sees: a geofence the
/// policy can perceive, so leaving the arena is a visible collision rather than a silent exit.
struct ArenaWalls {
  bool enabled = false;
  double thickness_m = 0.2;  //!< metres
  double height_m = 5.0;     //!< metres
};

/// Start and goal drawn anywhere in the arena (any direction), instead of regions or pairs.
struct AnywhereStartGoal {
  bool enabled = false;
  double margin_m = 1.5;           //!< metres from the arena boundary
  Interval distance_m{8.0, 22.0};  //!< metres, straight-line start-goal distance
};

/// Rejection of layouts the feasibility planner (grid_path.h) cannot fly: the episode is redrawn
/// (deterministically, from the same random stream) until a path with the clearance exists and is
/// no longer than max_path_m, up to max_tries times.
struct FeasibilityRule {
  bool require = false;
  double clearance_m = 1.15;  //!< metres from obstacles (at least the simulator's d_coll)
  double max_path_m = 26.0;   //!< metres: longer shortest paths are rejected
  int max_tries = 50;
};

/// A group of moving obstacles (kinematic: they pass through static obstacles and each other),
/// drawn per episode from a random stream of their own, so the static layout is the one the
/// scenario gives without them. Each starts clear of the start and the goal by clearance_m.
struct MovingObstacles {
  /// bounce: constant velocity reflecting inside `region`; waypoints: straight legs to random
  /// points of `region`; crossing: back and forth across the start-goal line on a track of
  /// span_m; head_on: along the line toward the start; overtaking: along the line toward the
  /// goal (slower than the UAV, it is overtaken). Along the line they shuttle between the start
  /// and the goal ends, extended by 2 m.
  enum class Motion { kBounce, kWaypoints, kCrossing, kHeadOn, kOvertaking };
  Motion motion = Motion::kBounce;
  int count_min = 0, count_max = 0;  //!< obstacles per episode, uniform in [min, max]
  Interval speed_mps{0.2, 1.5};      //!< m/s (waypoints: per leg)
  bool has_region = false;           //!< bounce, waypoints: region given (else the arena)
  Region region;                     //!< bounce, waypoints: where the centres move
  /// crossing: where its track crosses the start-goal segment; head_on, overtaking: where it
  /// starts along it (fraction, 0 = start)
  Interval position{0.3, 0.7};
  double span_m = 8.0;          //!< metres, crossing: length of the track across the line
  Interval offset_m{0.0, 0.5};  //!< metres, head_on and overtaking: sideways offset (random side)
  std::vector<RandomShape> shapes;  //!< empty: a cylinder of radius 0.3-0.5 m, height 4-6 m
  double clearance_m = 3.0;         //!< metres from start and goal at t = 0 to its surface
  int max_attempts = 100;           //!< per obstacle, before giving up on placing it
};

const char* motionName(MovingObstacles::Motion motion);

struct StartGoalPair {
  double start_x_m, start_y_m, goal_x_m, goal_y_m;
};

struct Scenario {
  std::string name;                      //!< file stem, e.g. "mission_1"
  std::string source;                    //!< file it came from
  Region arena{-12.0, 12.0, -6.5, 6.5};  //!< leaving it ends the episode (out of bounds)
  double arena_height_m = 15.0;          //!< metres
  std::vector<Obstacle> obstacles;       //!< fixed obstacles
  RandomObstacles random;                //!< random obstacles (count_max == 0: none)
  /// Fixed start/goal pairs: episode i uses pairs[i % size]. If empty, start and goal are drawn
  /// uniformly from start_region and goal_region.
  std::vector<StartGoalPair> pairs;
  Region start_region, goal_region;
  double start_jitter_m = 0.0;  //!< metres, uniform +- jitter on the start (x and y)
  double goal_jitter_m = 0.0;   //!< metres, uniform +- jitter on the goal
  double yaw_noise_rad = 0.0;   //!< radians, start yaw = bearing to goal + U(-n, n)
  AnywhereStartGoal anywhere;   //!< if enabled: replaces pairs and regions
  std::vector<Structures> structures;
  ArenaWalls arena_walls;
  std::vector<MovingObstacles> moving;
  FeasibilityRule feasibility;
  /// A mixture of scenario files (families): each episode draws one by weight and is generated
  /// by it, in that component's arena.
  std::vector<Scenario> components;
  std::vector<double> component_weights;

  /// Throws ConfigError naming the source file, the field and the value.
  void validate() const;
};

/// Loads and validates a scenario file. Errors name the file, the field and the value.
Scenario loadScenario(const std::string& path);

/// A concrete episode drawn from a scenario.
struct Episode {
  Region arena;                     //!< the generating scenario's arena (leaving it: out of bounds)
  std::vector<Obstacle> obstacles;  //!< the static layout
  /// Moving obstacles as they stand at t = 0; motions[k] moves moving_obstacles[motions[k]
  /// .obstacle()] (the simulator's world holds both lists, the moving ones where they are now).
  std::vector<Obstacle> moving_obstacles;
  std::vector<ObstacleMotion> motions;
  double start_x_m = 0, start_y_m = 0, start_yaw_rad = 0;
  double goal_x_m = 0, goal_y_m = 0;
  uint64_t seed = 0, index = 0;
  std::string family;            //!< name of the scenario (mixture component) that generated it
  int tries = 1;                 //!< layouts drawn (more than 1 when feasibility rejected some)
  bool feasible = true;          //!< false only if the feasibility rule found none in max_tries
  double planned_path_m = -1.0;  //!< the feasibility planner's shortest path (-1: not checked)
};

/// Draws episode `index` of `seed`. Deterministic and platform-independent. If random obstacles
/// cannot all be placed within max_attempts, fewer are placed (Episode::obstacles tells). With a
/// feasibility rule, infeasible layouts are redrawn (Episode::tries, feasible, planned_path_m).
Episode generateEpisode(const Scenario& scenario, uint64_t seed, uint64_t index);

}  // namespace uav_fusion_nav
