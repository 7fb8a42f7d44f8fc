// Shared fixtures of the core gtests.
#pragma once

#include <cstdint>
#include <cstdio>
#include <fstream>
#include <string>
#include <vector>

#include "refused_field.h"
#include "uav_fusion_nav/core/config_error.h"
#include "uav_fusion_nav/core/scenario.h"
#include "uav_fusion_nav/core/simulator.h"

namespace uav_fusion_nav {
namespace testing {

inline std::string sourcePath(const std::string& rel) {
  return std::string(UFN_SOURCE_DIR) + "/" + rel;
}

inline Obstacle cylinder(double x, double y, double r, double h = 5.0) {
  Obstacle o;
  o.shape = ObstacleShape::kCylinder;
  o.x_m = x;
  o.y_m = y;
  o.radius_m = r;
  o.height_m = h;
  return o;
}

inline Obstacle box(double x, double y, double sx, double sy, double yaw, double h = 5.0) {
  Obstacle o;
  o.shape = ObstacleShape::kBox;
  o.x_m = x;
  o.y_m = y;
  o.size_x_m = sx;
  o.size_y_m = sy;
  o.yaw_rad = yaw;
  o.height_m = h;
  return o;
}

/// A wall (0.3 m boxes) across `arena` at x = 0, reaching 1 m past its sides, closed except for
/// the opening [o0, o1] in y (none if o0 >= o1).
inline std::vector<Obstacle> wallAcross(const Region& arena, double o0, double o1) {
  const double lo = arena.y_min - 1.0, hi = arena.y_max + 1.0;
  if (o0 >= o1) return {box(0.0, 0.5 * (lo + hi), 0.3, hi - lo, 0.0)};
  return {box(0.0, 0.5 * (lo + o0), 0.3, o0 - lo, 0.0),
          box(0.0, 0.5 * (o1 + hi), 0.3, hi - o1, 0.0)};
}

/// A scenario with fixed obstacles and one start/goal pair, no jitter.
inline Scenario fixedScenario(std::vector<Obstacle> obstacles, double sx, double sy, double gx,
                              double gy) {
  Scenario s;
  s.name = "test";
  s.source = "<test>";
  s.obstacles = std::move(obstacles);
  s.pairs.push_back({sx, sy, gx, gy});
  s.validate();
  return s;
}

/// The shipped config with sensor noise off (for exact assertions).
inline SimConfig noiselessConfig() {
  SimConfig c = loadSimConfig(sourcePath("config/sim.yaml"));
  c.lidar.noise_std_m = 0.0;
  c.camera.noise_std_at_1m_m = 0.0;
  return c;
}

/// Writes `text` to a temporary file and returns its path.
inline std::string writeTemp(const std::string& name, const std::string& text) {
  const std::string path = ::testing::TempDir() + name;
  std::ofstream(path) << text;
  return path;
}

/// Every field of an episode as text (9 significant digits): compare episodes, pin goldens.
inline std::string describe(const Episode& e) {
  char buf[256];
  std::string out;
  std::snprintf(buf, sizeof buf, "%s|%.9g %.9g %.9g|%.9g %.9g|%d %d %.9g|%.9g %.9g %.9g %.9g|",
                e.family.c_str(), e.start_x_m, e.start_y_m, e.start_yaw_rad, e.goal_x_m, e.goal_y_m,
                e.tries, e.feasible, e.planned_path_m, e.arena.x_min, e.arena.x_max, e.arena.y_min,
                e.arena.y_max);
  out += buf;
  for (const Obstacle& o : e.obstacles) {
    std::snprintf(buf, sizeof buf, "%s %.9g %.9g %.9g %.9g %.9g %.9g %.9g;", shapeName(o.shape),
                  o.x_m, o.y_m, o.radius_m, o.size_x_m, o.size_y_m, o.yaw_rad, o.height_m);
    out += buf;
  }
  return out;
}

/// FNV-1a of a string (golden digests).
inline uint64_t fnv1a(const std::string& s) {
  uint64_t h = 1469598103934665603ull;
  for (unsigned char c : s) h = (h ^ c) * 1099511628211ull;
  return h;
}

}  // namespace testing
}  // namespace uav_fusion_nav
