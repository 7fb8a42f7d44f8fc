// Scenarios: arena, obstacles (fixed and/or random) and start/goal rules, loaded from YAML files in
// scenarios/, and the deterministic episode generator: same (scenario, seed, index), same episode.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "uav_fusion_nav/core/geometry.h"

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
  Interval radius_m{0.3, 0.6};    //!< metres, cylinders
  Interval size_x_m{0.5, 1.5};    //!< metres, boxes
  Interval size_y_m{0.5, 1.5};    //!< metres, boxes
  bool square = false;            //!< boxes: size_y = size_x
  Interval yaw_rad{-3.14159, 3.14159};
  Interval height_m{4.0, 6.0};
};

struct RandomObstacles {
  int count_min = 0, count_max = 0;  //!< obstacles per episode, uniform in [min, max]
  Region region;                     //!< centres are drawn here
  std::vector<RandomShape> shapes;
  double min_gap_m = 1.0;            //!< metres between bounding circles of any two obstacles
  double clearance_m = 2.0;          //!< metres from start and goal to any obstacle surface
  int max_attempts = 200;            //!< per obstacle, before giving up on placing it
};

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
  double start_jitter_m = 0.0;           //!< metres, uniform +- jitter on the start (x and y)
  double goal_jitter_m = 0.0;            //!< metres, uniform +- jitter on the goal
  double yaw_noise_rad = 0.0;            //!< radians, start yaw = bearing to goal + U(-n, n)

  /// Throws ConfigError naming the source file, the field and the value.
  void validate() const;
};

/// Loads and validates a scenario file. Errors name the file, the field and the value.
Scenario loadScenario(const std::string& path);

/// A concrete episode drawn from a scenario.
struct Episode {
  std::vector<Obstacle> obstacles;
  double start_x_m = 0, start_y_m = 0, start_yaw_rad = 0;
  double goal_x_m = 0, goal_y_m = 0;
  uint64_t seed = 0, index = 0;
};

/// Draws episode `index` of `seed`. Deterministic and platform-independent. If random obstacles
/// cannot all be placed within max_attempts, fewer are placed (Episode::obstacles tells).
Episode generateEpisode(const Scenario& scenario, uint64_t seed, uint64_t index);

}  // namespace uav_fusion_nav
