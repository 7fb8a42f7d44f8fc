#include "uav_fusion_nav/core/scenario.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <system_error>
#include <utility>

#include "uav_fusion_nav/core/config_error.h"
#include "uav_fusion_nav/core/grid_path.h"
#include "uav_fusion_nav/core/rng.h"
#include "uav_fusion_nav/core/yaml_reader.h"

namespace uav_fusion_nav {

namespace {

ObstacleShape parseShape(YamlReader& r, const std::string& key) {
  std::string s = "cylinder";
  r.get(key, s);
  if (s == "cylinder") return ObstacleShape::kCylinder;
  if (s == "box") return ObstacleShape::kBox;
  r.fail(key, "value '" + s + "' is not one of: cylinder, box");
}

Region parseRegion(YamlReader r) {
  Region g;
  r.require("x_min", g.x_min);
  r.require("x_max", g.x_max);
  r.require("y_min", g.y_min);
  r.require("y_max", g.y_max);
  r.finish();
  if (g.x_min > g.x_max) r.fail("x_max", "value " + std::to_string(g.x_max) + " is below x_min");
  if (g.y_min > g.y_max) r.fail("y_max", "value " + std::to_string(g.y_max) + " is below y_min");
  return g;
}

/// An interval is written [lo, hi] or as a single number.
void getInterval(YamlReader& r, const std::string& key, Interval& iv) {
  if (!r.has(key)) {
    r.get(key, iv.lo);  // marks the key as seen
    return;
  }
  const YAML::Node n = r.node()[key];
  if (n.IsScalar()) {
    r.get(key, iv.lo);
    iv.hi = iv.lo;
    return;
  }
  std::vector<double> v;
  r.get(key, v);
  if (v.size() != 2 || !(v[0] <= v[1])) r.fail(key, "must be a number or [lo, hi] with lo <= hi");
  iv = {v[0], v[1]};
}

Obstacle parseObstacle(YamlReader r) {
  Obstacle o;
  o.shape = parseShape(r, "shape");
  r.require("x_m", o.x_m);
  r.require("y_m", o.y_m);
  r.get("height_m", o.height_m);
  if (o.shape == ObstacleShape::kCylinder) {
    r.get("radius_m", o.radius_m);
  } else {
    r.get("size_x_m", o.size_x_m);
    r.get("size_y_m", o.size_y_m);
    r.get("yaw_rad", o.yaw_rad);
  }
  r.finish();
  return o;
}

RandomShape parseRandomShape(YamlReader r) {
  RandomShape s;
  s.shape = parseShape(r, "shape");
  r.get("weight", s.weight);
  getInterval(r, "height_m", s.height_m);
  if (s.shape == ObstacleShape::kCylinder) {
    getInterval(r, "radius_m", s.radius_m);
  } else {
    getInterval(r, "size_x_m", s.size_x_m);
    getInterval(r, "size_y_m", s.size_y_m);
    getInterval(r, "yaw_rad", s.yaw_rad);
    r.get("square", s.square);
  }
  r.finish();
  return s;
}

Structures parseStructures(YamlReader r, Structures::Kind kind) {
  Structures st;
  st.kind = kind;
  std::vector<int> count;
  r.require("count", count);
  if (count.size() != 2) r.fail("count", "must be [min, max]");
  st.count_min = count[0];
  st.count_max = count[1];
  std::string orientation = "across";
  r.get("orientation", orientation);
  if (orientation != "across" && orientation != "any") {
    r.fail("orientation", "value '" + orientation + "' is not one of: across, any");
  }
  st.across = orientation == "across";
  getInterval(r, "position", st.position);
  getInterval(r, "angle_jitter_rad", st.angle_jitter_rad);
  getInterval(r, "length_m", st.length_m);
  getInterval(r, "height_m", st.height_m);
  if (kind == Structures::Kind::kWall) {
    getInterval(r, "thickness_m", st.thickness_m);
    std::vector<int> openings;
    r.get("openings", openings);
    if (!openings.empty()) {
      if (openings.size() != 2) r.fail("openings", "must be [min, max]");
      st.openings_min = openings[0];
      st.openings_max = openings[1];
    }
    getInterval(r, "opening_m", st.opening_m);
  } else {
    getInterval(r, "gap_m", st.gap_m);
    getInterval(r, "radius_m", st.radius_m);
  }
  r.get("max_attempts", st.max_attempts);
  r.finish();
  return st;
}

MovingObstacles parseMoving(YamlReader r) {
  MovingObstacles m;
  std::string motion = "bounce";
  r.require("motion", motion);
  static const std::pair<const char*, MovingObstacles::Motion> kMotions[] = {
      {"bounce", MovingObstacles::Motion::kBounce},
      {"waypoints", MovingObstacles::Motion::kWaypoints},
      {"crossing", MovingObstacles::Motion::kCrossing},
      {"head_on", MovingObstacles::Motion::kHeadOn},
      {"overtaking", MovingObstacles::Motion::kOvertaking}};
  bool known = false;
  for (const auto& [name, value] : kMotions) {
    if (motion == name) {
      m.motion = value;
      known = true;
    }
  }
  if (!known) {
    r.fail("motion", "value '" + motion +
                         "' is not one of: bounce, waypoints, crossing, head_on, overtaking");
  }
  std::vector<int> count;
  r.require("count", count);
  if (count.size() != 2) r.fail("count", "must be [min, max]");
  m.count_min = count[0];
  m.count_max = count[1];
  getInterval(r, "speed_mps", m.speed_mps);
  if (r.has("region")) {
    m.has_region = true;
    m.region = parseRegion(r.child("region"));
  }
  getInterval(r, "position", m.position);
  r.get("span_m", m.span_m);
  getInterval(r, "offset_m", m.offset_m);
  for (auto& sh : r.sequence("shapes")) m.shapes.push_back(parseRandomShape(sh));
  r.get("clearance_m", m.clearance_m);
  r.get("max_attempts", m.max_attempts);
  r.finish();
  return m;
}

void requireObstacle(const Obstacle& o, const std::string& field) {
  requireInRange(field + ".height_m", o.height_m, 0.01, 100.0);
  if (o.shape == ObstacleShape::kCylinder) {
    requireInRange(field + ".radius_m", o.radius_m, 0.01, 20.0);
  } else {
    requireInRange(field + ".size_x_m", o.size_x_m, 0.01, 40.0);
    requireInRange(field + ".size_y_m", o.size_y_m, 0.01, 40.0);
  }
}

void requireShape(const RandomShape& sh, const std::string& field) {
  requireGreater(field + ".weight", sh.weight, 0.0);
  requireInRange(field + ".height_m", sh.height_m.lo, 0.01, 100.0);
  requireInRange(field + ".radius_m", sh.radius_m.lo, 0.01, 20.0);
  requireInRange(field + ".size_x_m", sh.size_x_m.lo, 0.01, 40.0);
  requireInRange(field + ".size_y_m", sh.size_y_m.lo, 0.01, 40.0);
}

double sample(Rng& rng, const Interval& iv) {
  return iv.lo == iv.hi ? iv.lo : rng.uniform(iv.lo, iv.hi);
}

Scenario loadScenarioFile(const std::string& path, std::vector<std::filesystem::path>* loading);

}  // namespace

const char* motionName(MovingObstacles::Motion motion) {
  switch (motion) {
    case MovingObstacles::Motion::kBounce:
      return "bounce";
    case MovingObstacles::Motion::kWaypoints:
      return "waypoints";
    case MovingObstacles::Motion::kCrossing:
      return "crossing";
    case MovingObstacles::Motion::kHeadOn:
      return "head_on";
    case MovingObstacles::Motion::kOvertaking:
      return "overtaking";
  }
  return "?";
}

namespace {

/// The path as the cycle guard compares it (lexically normal where the OS cannot resolve it).
std::filesystem::path canonicalOf(const std::filesystem::path& p) {
  std::error_code e;
  const std::filesystem::path q = std::filesystem::weakly_canonical(p, e);
  return e ? p.lexically_normal() : q;
}

}  // namespace

Scenario loadScenario(const std::string& path) {
  std::vector<std::filesystem::path> loading{canonicalOf(path)};
  return loadScenarioFile(path, &loading);
}

namespace {

/// `loading`: the files being loaded, outermost (the one loadScenario was given) first. A component
/// that is one of them would recurse without end (found by fuzz_scenario: a stack overflow).
Scenario loadScenarioFile(const std::string& path, std::vector<std::filesystem::path>* loading) {
  const YAML::Node root = loadYamlFile(path);
  YamlReader r(root, path);
  Scenario s;
  s.source = path;
  s.name = std::filesystem::path(path).stem().string();
  std::string declared;
  r.get("name", declared);
  if (!declared.empty()) s.name = declared;
  std::string description;
  r.get("description", description);
  if (r.has("arena")) s.arena = parseRegion(r.child("arena"));
  r.get("arena_height_m", s.arena_height_m);
  for (auto& o : r.sequence("obstacles")) s.obstacles.push_back(parseObstacle(o));
  if (r.has("random_obstacles")) {
    YamlReader ro = r.child("random_obstacles");
    std::vector<int> count;
    ro.require("count", count);
    if (count.size() != 2) ro.fail("count", "must be [min, max]");
    s.random.count_min = count[0];
    s.random.count_max = count[1];
    s.random.region = parseRegion(ro.child("region"));
    for (auto& sh : ro.sequence("shapes")) s.random.shapes.push_back(parseRandomShape(sh));
    ro.get("min_gap_m", s.random.min_gap_m);
    ro.get("clearance_m", s.random.clearance_m);
    ro.get("max_attempts", s.random.max_attempts);
    ro.get("on_path_fraction", s.random.on_path_fraction);
    getInterval(ro, "on_path_offset_m", s.random.on_path_offset_m);
    ro.finish();
  }
  for (auto& w : r.sequence("walls"))
    s.structures.push_back(parseStructures(w, Structures::Kind::kWall));
  for (auto& w : r.sequence("rows"))
    s.structures.push_back(parseStructures(w, Structures::Kind::kRow));
  if (r.has("arena_walls")) {
    YamlReader aw = r.child("arena_walls");
    s.arena_walls.enabled = true;
    aw.get("enabled", s.arena_walls.enabled);
    aw.get("thickness_m", s.arena_walls.thickness_m);
    aw.get("height_m", s.arena_walls.height_m);
    aw.finish();
  }
  for (auto& m : r.sequence("moving_obstacles")) s.moving.push_back(parseMoving(m));
  if (r.has("feasibility")) {
    YamlReader fr = r.child("feasibility");
    s.feasibility.require = true;
    fr.get("require", s.feasibility.require);
    fr.get("clearance_m", s.feasibility.clearance_m);
    fr.get("max_path_m", s.feasibility.max_path_m);
    fr.get("max_tries", s.feasibility.max_tries);
    fr.finish();
  }
  for (auto& c : r.sequence("mixture")) {
    std::string file;
    double weight = 1.0;
    c.require("file", file);
    c.get("weight", weight);
    c.finish();
    std::filesystem::path fp(file);
    if (fp.is_relative()) fp = std::filesystem::path(path).parent_path() / fp;
    // error_code overloads: a name the OS refuses (longer than NAME_MAX) threw filesystem_error,
    // naming no field (found with fuzz_scenario's dictionary of its keys).
    std::error_code ec;
    if (!std::filesystem::exists(fp, ec)) {
      c.fail("file", "no scenario file " + fp.string() + (ec ? " (" + ec.message() + ")" : ""));
    }
    const std::filesystem::path canonical = canonicalOf(fp);
    if (std::find(loading->begin(), loading->end(), canonical) != loading->end()) {
      c.fail("file", "'" + file + "' is " + canonical.string() +
                         ", which is being loaded: a mixture cannot contain itself");
    }
    loading->push_back(canonical);
    s.components.push_back(loadScenarioFile(fp.string(), loading));
    loading->pop_back();
    s.component_weights.push_back(weight);
  }
  if (!s.components.empty()) {  // a mixture: its components say how episodes are drawn
    r.finish();
    s.validate();
    return s;
  }
  YamlReader sg = r.child("start_goal");
  for (auto& p : sg.sequence("pairs")) {
    std::vector<double> start, goal;
    p.require("start", start);
    p.require("goal", goal);
    p.finish();
    if (start.size() != 2) p.fail("start", "must be [x, y]");
    if (goal.size() != 2) p.fail("goal", "must be [x, y]");
    s.pairs.push_back({start[0], start[1], goal[0], goal[1]});
  }
  if (sg.has("start_region")) s.start_region = parseRegion(sg.child("start_region"));
  if (sg.has("goal_region")) s.goal_region = parseRegion(sg.child("goal_region"));
  if (sg.has("anywhere")) {
    YamlReader an = sg.child("anywhere");
    s.anywhere.enabled = true;
    an.get("margin_m", s.anywhere.margin_m);
    getInterval(an, "distance_m", s.anywhere.distance_m);
    an.finish();
  }
  if (s.pairs.empty() && !s.anywhere.enabled &&
      !(sg.has("start_region") && sg.has("goal_region"))) {
    sg.fail("pairs", "is required unless start_region and goal_region, or anywhere, are given");
  }
  sg.get("start_jitter_m", s.start_jitter_m);
  sg.get("goal_jitter_m", s.goal_jitter_m);
  sg.get("yaw_noise_rad", s.yaw_noise_rad);
  sg.finish();
  r.finish();
  s.validate();
  return s;
}

}  // namespace

void Scenario::validate() const {
  try {
    requireGreater("arena.x_max", arena.x_max - arena.x_min, 0.0);
    requireGreater("arena.y_max", arena.y_max - arena.y_min, 0.0);
    requireInRange("arena_height_m", arena_height_m, 0.5, 1000.0);
    for (size_t i = 0; i < obstacles.size(); ++i) {
      requireObstacle(obstacles[i], "obstacles[" + std::to_string(i) + "]");
    }
    requireInRange("random_obstacles.count[0]", random.count_min, 0, 1000);
    requireInRange("random_obstacles.count[1]", random.count_max, random.count_min, 1000);
    if (random.count_max > 0 && random.shapes.empty()) {
      throw ConfigError("random_obstacles.shapes", "at least one shape is needed");
    }
    for (size_t i = 0; i < random.shapes.size(); ++i) {
      requireShape(random.shapes[i], "random_obstacles.shapes[" + std::to_string(i) + "]");
    }
    requireInRange("random_obstacles.min_gap_m", random.min_gap_m, 0.0, 50.0);
    requireInRange("random_obstacles.clearance_m", random.clearance_m, 0.0, 50.0);
    requireInRange("random_obstacles.max_attempts", random.max_attempts, 1, 100000);
    for (size_t i = 0; i < pairs.size(); ++i) {
      const auto& p = pairs[i];
      const std::string f = "start_goal.pairs[" + std::to_string(i) + "]";
      if (!arena.contains(p.start_x_m, p.start_y_m)) {
        throw ConfigError(f + ".start", "start (" + std::to_string(p.start_x_m) + ", " +
                                            std::to_string(p.start_y_m) + ") is outside the arena");
      }
      if (!arena.contains(p.goal_x_m, p.goal_y_m)) {
        throw ConfigError(f + ".goal", "goal (" + std::to_string(p.goal_x_m) + ", " +
                                           std::to_string(p.goal_y_m) + ") is outside the arena");
      }
    }
    requireInRange("start_goal.start_jitter_m", start_jitter_m, 0.0, 10.0);
    requireInRange("start_goal.goal_jitter_m", goal_jitter_m, 0.0, 10.0);
    requireInRange("start_goal.yaw_noise_rad", yaw_noise_rad, 0.0, 3.15);
    requireInRange("random_obstacles.on_path_fraction", random.on_path_fraction, 0.0, 1.0);
    requireInRange("random_obstacles.on_path_offset_m", random.on_path_offset_m.lo, 0.0, 50.0);
    if (anywhere.enabled) {
      requireInRange("start_goal.anywhere.margin_m", anywhere.margin_m, 0.0, 50.0);
      requireInRange("start_goal.anywhere.distance_m", anywhere.distance_m.lo, 0.0, 1000.0);
      const double w = arena.x_max - arena.x_min - 2 * anywhere.margin_m;
      const double h = arena.y_max - arena.y_min - 2 * anywhere.margin_m;
      if (w <= 0 || h <= 0 || anywhere.distance_m.lo > std::hypot(w, h)) {
        throw ConfigError("start_goal.anywhere", "no start-goal pair fits the arena with margin " +
                                                     std::to_string(anywhere.margin_m) +
                                                     " m and distance " +
                                                     std::to_string(anywhere.distance_m.lo) + " m");
      }
    }
    for (size_t i = 0; i < structures.size(); ++i) {
      const Structures& st = structures[i];
      const std::string f = std::string(st.kind == Structures::Kind::kWall ? "walls[" : "rows[") +
                            std::to_string(i) + "]";
      requireInRange(f + ".count[0]", st.count_min, 0, 100);
      requireInRange(f + ".count[1]", st.count_max, st.count_min, 100);
      requireInRange(f + ".position", st.position.lo, 0.0, 1.0);
      requireInRange(f + ".position", st.position.hi, 0.0, 1.0);
      requireInRange(f + ".length_m", st.length_m.lo, 0.1, 1000.0);
      requireInRange(f + ".height_m", st.height_m.lo, 0.01, 100.0);
      requireInRange(f + ".thickness_m", st.thickness_m.lo, 0.01, 10.0);
      requireInRange(f + ".openings[0]", st.openings_min, 0, 20);
      requireInRange(f + ".openings[1]", st.openings_max, st.openings_min, 20);
      requireInRange(f + ".opening_m", st.opening_m.lo, 0.1, 100.0);
      requireInRange(f + ".gap_m", st.gap_m.lo, 0.1, 100.0);
      requireInRange(f + ".radius_m", st.radius_m.lo, 0.01, 20.0);
      requireInRange(f + ".max_attempts", st.max_attempts, 1, 100000);
    }
    requireInRange("arena_walls.thickness_m", arena_walls.thickness_m, 0.01, 10.0);
    requireInRange("arena_walls.height_m", arena_walls.height_m, 0.01, 100.0);
    for (size_t i = 0; i < moving.size(); ++i) {
      const MovingObstacles& m = moving[i];
      const std::string f = "moving_obstacles[" + std::to_string(i) + "]";
      requireInRange(f + ".count[0]", m.count_min, 0, 1000);
      requireInRange(f + ".count[1]", m.count_max, m.count_min, 1000);
      requireInRange(f + ".speed_mps", m.speed_mps.lo, 0.0, 50.0);
      requireInRange(f + ".speed_mps", m.speed_mps.hi, 0.0, 50.0);
      requireInRange(f + ".position", m.position.lo, 0.0, 1.0);
      requireInRange(f + ".position", m.position.hi, 0.0, 1.0);
      requireInRange(f + ".span_m", m.span_m, 0.0, 1000.0);
      requireInRange(f + ".offset_m", m.offset_m.lo, 0.0, 100.0);
      requireInRange(f + ".offset_m", m.offset_m.hi, 0.0, 100.0);
      requireInRange(f + ".clearance_m", m.clearance_m, 0.0, 50.0);
      requireInRange(f + ".max_attempts", m.max_attempts, 1, 100000);
      for (size_t k = 0; k < m.shapes.size(); ++k) {
        requireShape(m.shapes[k], f + ".shapes[" + std::to_string(k) + "]");
      }
    }
    requireInRange("feasibility.clearance_m", feasibility.clearance_m, 0.0, 10.0);
    requireInRange("feasibility.max_path_m", feasibility.max_path_m, 0.1, 10000.0);
    requireInRange("feasibility.max_tries", feasibility.max_tries, 1, 100000);
    for (size_t i = 0; i < components.size(); ++i) {
      requireGreater("mixture[" + std::to_string(i) + "].weight", component_weights[i], 0.0);
    }
  } catch (const ConfigError& e) {
    throw ConfigError(e.field(), source + ": " + e.reason());
  }
}

namespace {

/// An index in [0, n) drawn by weight: `u` (uniform in [0, 1)) times the total weight, walked
/// through the weights in order.
template <typename WeightOf>
size_t pickByWeight(double u, size_t n, WeightOf weight) {
  double total = 0;
  for (size_t i = 0; i < n; ++i) total += weight(i);
  double pick = u * total;
  size_t k = 0;
  while (k + 1 < n && pick >= weight(k)) pick -= weight(k++);
  return k;
}

/// The gap between two obstacles' bounding circles (exact for two cylinders, a lower bound else).
double circleGap(const Obstacle& o, const Obstacle& q) {
  return std::hypot(o.x_m - q.x_m, o.y_m - q.y_m) - o.boundingRadius() - q.boundingRadius();
}

/// A lower bound on the gap between a compact obstacle `o` and any obstacle `q` (walls: long
/// boxes, whose bounding circle says nothing): the larger of the circle gap and the footprint
/// distance from each centre less the other's bounding radius.
double footprintGap(const Obstacle& o, const Obstacle& q) {
  return std::max({circleGap(o, q), q.signedDistance(o.x_m, o.y_m) - o.boundingRadius(),
                   o.signedDistance(q.x_m, q.y_m) - q.boundingRadius()});
}

bool clearOfStartGoal(const Obstacle& o, const Episode& ep, double clearance) {
  return o.signedDistance(ep.start_x_m, ep.start_y_m) >= clearance &&
         o.signedDistance(ep.goal_x_m, ep.goal_y_m) >= clearance;
}

/// A box along the segment (ax, ay) -> (bx, by).
Obstacle segmentBox(double ax, double ay, double bx, double by, double thickness, double height) {
  Obstacle o;
  o.shape = ObstacleShape::kBox;
  o.x_m = 0.5 * (ax + bx);
  o.y_m = 0.5 * (ay + by);
  o.size_x_m = std::hypot(bx - ax, by - ay);
  o.size_y_m = thickness;
  o.yaw_rad = std::atan2(by - ay, bx - ax);
  o.height_m = height;
  return o;
}

/// Clips the line p + t d (|d| = 1), t in [t0, t1], to the region; false if it misses.
bool clipToRegion(const Region& r, double px, double py, double dx, double dy, double* t0,
                  double* t1) {
  const double p[4] = {-dx, dx, -dy, dy};
  const double q[4] = {px - r.x_min, r.x_max - px, py - r.y_min, r.y_max - py};
  for (int k = 0; k < 4; ++k) {
    if (std::abs(p[k]) < 1e-12) {
      if (q[k] < 0) return false;
      continue;
    }
    const double t = q[k] / p[k];
    if (p[k] < 0)
      *t0 = std::max(*t0, t);
    else
      *t1 = std::min(*t1, t);
  }
  return *t0 < *t1;
}

void drawStartGoal(const Scenario& s, Rng& rng, uint64_t index, Episode* ep) {
  if (s.anywhere.enabled) {
    const AnywhereStartGoal& a = s.anywhere;
    const Region in{s.arena.x_min + a.margin_m, s.arena.x_max - a.margin_m,
                    s.arena.y_min + a.margin_m, s.arena.y_max - a.margin_m};
    // Rejection sampling of the pair; the distance interval is checked against the arena at load.
    for (int k = 0; k < 1000; ++k) {
      ep->start_x_m = rng.uniform(in.x_min, in.x_max);
      ep->start_y_m = rng.uniform(in.y_min, in.y_max);
      ep->goal_x_m = rng.uniform(in.x_min, in.x_max);
      ep->goal_y_m = rng.uniform(in.y_min, in.y_max);
      const double d = std::hypot(ep->goal_x_m - ep->start_x_m, ep->goal_y_m - ep->start_y_m);
      if (d >= a.distance_m.lo && d <= a.distance_m.hi) break;
    }
  } else if (!s.pairs.empty()) {
    const StartGoalPair& p = s.pairs[index % s.pairs.size()];
    ep->start_x_m = p.start_x_m;
    ep->start_y_m = p.start_y_m;
    ep->goal_x_m = p.goal_x_m;
    ep->goal_y_m = p.goal_y_m;
  } else {
    ep->start_x_m = rng.uniform(s.start_region.x_min, s.start_region.x_max);
    ep->start_y_m = rng.uniform(s.start_region.y_min, s.start_region.y_max);
    ep->goal_x_m = rng.uniform(s.goal_region.x_min, s.goal_region.x_max);
    ep->goal_y_m = rng.uniform(s.goal_region.y_min, s.goal_region.y_max);
  }
  if (s.start_jitter_m > 0) {
    ep->start_x_m += rng.uniform(-s.start_jitter_m, s.start_jitter_m);
    ep->start_y_m += rng.uniform(-s.start_jitter_m, s.start_jitter_m);
  }
  if (s.goal_jitter_m > 0) {
    ep->goal_x_m += rng.uniform(-s.goal_jitter_m, s.goal_jitter_m);
    ep->goal_y_m += rng.uniform(-s.goal_jitter_m, s.goal_jitter_m);
  }
  ep->start_yaw_rad = std::atan2(ep->goal_y_m - ep->start_y_m, ep->goal_x_m - ep->start_x_m);
  if (s.yaw_noise_rad > 0) ep->start_yaw_rad += rng.uniform(-s.yaw_noise_rad, s.yaw_noise_rad);
  ep->start_yaw_rad = wrapAngle(ep->start_yaw_rad);
}

void addArenaWalls(const Scenario& s, Episode* ep) {
  if (!s.arena_walls.enabled) return;
  const Region& a = s.arena;
  const double t = s.arena_walls.thickness_m, h = s.arena_walls.height_m;
  // Inner faces on the boundary; the corners are covered by the longer x walls.
  ep->obstacles.push_back(
      segmentBox(a.x_min - t, a.y_min - 0.5 * t, a.x_max + t, a.y_min - 0.5 * t, t, h));
  ep->obstacles.push_back(
      segmentBox(a.x_min - t, a.y_max + 0.5 * t, a.x_max + t, a.y_max + 0.5 * t, t, h));
  ep->obstacles.push_back(segmentBox(a.x_min - 0.5 * t, a.y_min, a.x_min - 0.5 * t, a.y_max, t, h));
  ep->obstacles.push_back(segmentBox(a.x_max + 0.5 * t, a.y_min, a.x_max + 0.5 * t, a.y_max, t, h));
}

/// One wall (with openings) or row of pillars; all or nothing: false if a part would come within
/// the clearance of the start or goal.
bool addStructure(const Scenario& s, const Structures& st, Rng& rng, Episode* ep) {
  const double sgx = ep->goal_x_m - ep->start_x_m, sgy = ep->goal_y_m - ep->start_y_m;
  const double f = sample(rng, st.position);
  const double cx = ep->start_x_m + f * sgx, cy = ep->start_y_m + f * sgy;
  double angle = st.across ? std::atan2(sgy, sgx) + 0.5 * 3.14159265358979323846
                           : rng.uniform(-3.14159265358979323846, 3.14159265358979323846);
  if (st.angle_jitter_rad.hi > 0)
    angle += rng.uniform(-st.angle_jitter_rad.hi, st.angle_jitter_rad.hi);
  const double dx = std::cos(angle), dy = std::sin(angle);
  const double half = 0.5 * sample(rng, st.length_m);
  double t0 = -half, t1 = half;
  if (!clipToRegion(s.arena, cx, cy, dx, dy, &t0, &t1)) return false;
  const double height = sample(rng, st.height_m);
  std::vector<Obstacle> parts;
  if (st.kind == Structures::Kind::kWall) {
    // Openings: centres uniform along the wall, sorted; overlapping ones merge.
    const int n = static_cast<int>(rng.integer(st.openings_min, st.openings_max));
    std::vector<std::pair<double, double>> gaps;
    for (int k = 0; k < n; ++k) {
      const double w = sample(rng, st.opening_m);
      const double c = rng.uniform(t0 + 0.5 * w, std::max(t0 + 0.5 * w, t1 - 0.5 * w));
      gaps.push_back({c - 0.5 * w, c + 0.5 * w});
    }
    std::sort(gaps.begin(), gaps.end());
    const double thickness = sample(rng, st.thickness_m);
    double from = t0;
    for (const auto& [g0, g1] : gaps) {
      if (g0 > from + 0.05) {
        parts.push_back(segmentBox(cx + from * dx, cy + from * dy, cx + g0 * dx, cy + g0 * dy,
                                   thickness, height));
      }
      from = std::max(from, g1);
    }
    if (t1 > from + 0.05) {
      parts.push_back(segmentBox(cx + from * dx, cy + from * dy, cx + t1 * dx, cy + t1 * dy,
                                 thickness, height));
    }
  } else {
    double t = t0 + rng.uniform(0.0, sample(rng, st.gap_m));
    while (true) {
      Obstacle o;
      o.shape = ObstacleShape::kCylinder;
      o.radius_m = sample(rng, st.radius_m);
      t += o.radius_m;
      if (t + o.radius_m > t1) break;
      o.x_m = cx + t * dx;
      o.y_m = cy + t * dy;
      o.height_m = height;
      parts.push_back(o);
      t += o.radius_m + sample(rng, st.gap_m);
    }
  }
  for (const Obstacle& o : parts) {
    if (!clearOfStartGoal(o, *ep, s.random.clearance_m)) return false;
  }
  ep->obstacles.insert(ep->obstacles.end(), parts.begin(), parts.end());
  return true;
}

/// Draws an obstacle of one of `shapes` (by weight) centred at the origin.
Obstacle drawShape(const std::vector<RandomShape>& shapes, Rng& rng) {
  const RandomShape& sh = shapes[pickByWeight(rng.uniform(), shapes.size(),
                                              [&](size_t i) { return shapes[i].weight; })];
  Obstacle o;
  o.shape = sh.shape;
  o.height_m = sample(rng, sh.height_m);
  if (sh.shape == ObstacleShape::kCylinder) {
    o.radius_m = sample(rng, sh.radius_m);
  } else {
    o.size_x_m = sample(rng, sh.size_x_m);
    o.size_y_m = sh.square ? o.size_x_m : sample(rng, sh.size_y_m);
    o.yaw_rad = sample(rng, sh.yaw_rad);
  }
  return o;
}

/// Random obstacles keep min_gap_m from each other and from the fixed obstacles by bounding
/// circles (the rule the paper's scenarios were generated with), and from arena walls and
/// structures, obstacles [first_structure, end), by footprint.
void addRandomObstacles(const Scenario& s, Rng& rng, size_t first_structure, Episode* ep) {
  const RandomObstacles& ro = s.random;
  if (ro.count_max <= 0) return;
  const int n = static_cast<int>(rng.integer(ro.count_min, ro.count_max));
  const double sgx = ep->goal_x_m - ep->start_x_m, sgy = ep->goal_y_m - ep->start_y_m;
  const double sg = std::max(1e-9, std::hypot(sgx, sgy));
  const size_t structures_end = ep->obstacles.size();
  for (int i = 0; i < n; ++i) {
    const bool on_path = ro.on_path_fraction > 0 && rng.uniform() < ro.on_path_fraction;
    for (int attempt = 0; attempt < ro.max_attempts; ++attempt) {
      const RandomShape& sh = ro.shapes[pickByWeight(
          rng.uniform(), ro.shapes.size(), [&](size_t i) { return ro.shapes[i].weight; })];
      Obstacle o;
      o.shape = sh.shape;
      if (on_path) {
        const double f = rng.uniform();
        const double off = sample(rng, ro.on_path_offset_m) * (rng.uniform() < 0.5 ? -1.0 : 1.0);
        o.x_m = ep->start_x_m + f * sgx - off * sgy / sg;
        o.y_m = ep->start_y_m + f * sgy + off * sgx / sg;
      } else {
        o.x_m = rng.uniform(ro.region.x_min, ro.region.x_max);
        o.y_m = rng.uniform(ro.region.y_min, ro.region.y_max);
      }
      o.height_m = sample(rng, sh.height_m);
      if (sh.shape == ObstacleShape::kCylinder) {
        o.radius_m = sample(rng, sh.radius_m);
      } else {
        o.size_x_m = sample(rng, sh.size_x_m);
        o.size_y_m = sh.square ? o.size_x_m : sample(rng, sh.size_y_m);
        o.yaw_rad = sample(rng, sh.yaw_rad);
      }
      bool ok = s.arena.contains(o.x_m, o.y_m) && clearOfStartGoal(o, *ep, ro.clearance_m);
      for (size_t j = 0; ok && j < ep->obstacles.size(); ++j) {
        const bool structure = j >= first_structure && j < structures_end;
        ok = (structure ? footprintGap(o, ep->obstacles[j]) : circleGap(o, ep->obstacles[j])) >=
             ro.min_gap_m;
      }
      if (ok) {
        ep->obstacles.push_back(o);
        break;
      }
    }
  }
}

Episode drawLayout(const Scenario& s, Rng& rng, uint64_t index) {
  Episode ep;
  ep.arena = s.arena;
  drawStartGoal(s, rng, index, &ep);
  ep.obstacles = s.obstacles;
  const size_t first_structure = ep.obstacles.size();
  addArenaWalls(s, &ep);
  for (const Structures& st : s.structures) {
    const int n = static_cast<int>(rng.integer(st.count_min, st.count_max));
    for (int k = 0; k < n; ++k) {
      for (int attempt = 0; attempt < st.max_attempts && !addStructure(s, st, rng, &ep);
           ++attempt) {
      }
    }
  }
  addRandomObstacles(s, rng, first_structure, &ep);
  return ep;
}

/// The default moving obstacle: a pedestrian-sized pole.
const std::vector<RandomShape>& defaultMovingShapes() {
  static const std::vector<RandomShape> shapes = [] {
    RandomShape c;
    c.radius_m = {0.3, 0.5};
    return std::vector<RandomShape>{c};
  }();
  return shapes;
}

/// One moving obstacle of group `m`, placed and given its trajectory; false if its start is not
/// clear of the episode's start and goal.
bool addMoving(const Scenario& s, const MovingObstacles& m, Rng& rng, Episode* ep) {
  constexpr double kPi = 3.14159265358979323846;
  Obstacle o = drawShape(m.shapes.empty() ? defaultMovingShapes() : m.shapes, rng);
  const double r = o.boundingRadius();
  const double speed = sample(rng, m.speed_mps);
  const size_t k = ep->moving_obstacles.size();
  const double sgx = ep->goal_x_m - ep->start_x_m, sgy = ep->goal_y_m - ep->start_y_m;
  const double len = std::max(1e-9, std::hypot(sgx, sgy));
  const double ux = sgx / len, uy = sgy / len;  // along the start-goal line
  ObstacleMotion motion;
  using Motion = MovingObstacles::Motion;
  if (m.motion == Motion::kBounce || m.motion == Motion::kWaypoints) {
    const Region& g = m.has_region ? m.region : s.arena;
    // The centre keeps the footprint inside the region (a point where it is too small).
    const double hx = std::max(0.0, 0.5 * (g.x_max - g.x_min) - r);
    const double hy = std::max(0.0, 0.5 * (g.y_max - g.y_min) - r);
    const double cx = 0.5 * (g.x_min + g.x_max), cy = 0.5 * (g.y_min + g.y_max);
    const double u0 = rng.uniform(-hx, hx), n0 = rng.uniform(-hy, hy);
    if (m.motion == Motion::kBounce) {
      const double heading = rng.uniform(-kPi, kPi);
      motion = ObstacleMotion::shuttle(k, cx, cy, 1.0, 0.0, hx, hy, u0, n0,
                                       speed * std::cos(heading), speed * std::sin(heading));
    } else {
      motion = ObstacleMotion::waypoints(k, cx + u0, cy + n0, cx - hx, cx + hx, cy - hy, cy + hy,
                                         m.speed_mps.lo, m.speed_mps.hi, Rng(rng.next(), k));
    }
  } else if (m.motion == Motion::kCrossing) {
    const double f = sample(rng, m.position);
    const double half = 0.5 * m.span_m;
    const double u0 = rng.uniform(-half, half);
    const double sign = rng.uniform() < 0.5 ? -1.0 : 1.0;
    // the track runs along the line's normal (-uy, ux)
    motion = ObstacleMotion::shuttle(k, ep->start_x_m + f * sgx, ep->start_y_m + f * sgy, -uy, ux,
                                     half, 0.0, u0, 0.0, sign * speed, 0.0);
  } else {  // head-on or overtaking: along the line, between its ends extended by 2 m
    const double f = sample(rng, m.position);
    const double off = sample(rng, m.offset_m) * (rng.uniform() < 0.5 ? -1.0 : 1.0);
    const double half = 0.5 * len + 2.0;
    const double sign = m.motion == Motion::kHeadOn ? -1.0 : 1.0;
    motion = ObstacleMotion::shuttle(k, ep->start_x_m + 0.5 * sgx - off * uy,
                                     ep->start_y_m + 0.5 * sgy + off * ux, ux, uy, half, 0.0,
                                     (f - 0.5) * len, 0.0, sign * speed, 0.0);
  }
  const MotionState at0 = motion.at(0.0);
  o.x_m = at0.x_m;
  o.y_m = at0.y_m;
  if (!clearOfStartGoal(o, *ep, m.clearance_m)) return false;
  ep->moving_obstacles.push_back(o);
  ep->motions.push_back(motion);
  return true;
}

/// Every moving group of the scenario, from a stream of the episode's own.
void addMovingObstacles(const Scenario& s, uint64_t seed, uint64_t index, Episode* ep) {
  if (s.moving.empty()) return;
  Rng rng(seed ^ 0x4D0B11Eull, index);
  for (const MovingObstacles& m : s.moving) {
    const int n = static_cast<int>(rng.integer(m.count_min, m.count_max));
    for (int i = 0; i < n; ++i) {
      for (int attempt = 0; attempt < m.max_attempts && !addMoving(s, m, rng, ep); ++attempt) {
      }
    }
  }
}
}  // namespace

Episode generateEpisode(const Scenario& s, uint64_t seed, uint64_t index) {
  if (!s.components.empty()) {
    // The family is drawn from a stream of its own, so the component's episode is exactly the
    // one that the component file alone generates for (seed, index).
    Rng pick_rng(seed ^ 0xFA311E5ull, index);
    const size_t k = pickByWeight(pick_rng.uniform(), s.components.size(),
                                  [&](size_t i) { return s.component_weights[i]; });
    return generateEpisode(s.components[k], seed, index);
  }
  Rng rng(seed, index);
  const FeasibilityRule& fr = s.feasibility;
  Episode ep;
  if (!fr.require) {
    ep = drawLayout(s, rng, index);
  } else {
    GridPathConfig gc;
    gc.clearance_m = fr.clearance_m;
    thread_local GridPathPlanner planner(gc);
    if (planner.config().clearance_m != fr.clearance_m) planner = GridPathPlanner(gc);
    for (int tries = 1; tries <= fr.max_tries; ++tries) {
      ep = drawLayout(s, rng, index);
      const GridPath p = planner.plan(ep.obstacles, ep.arena, ep.start_x_m, ep.start_y_m,
                                      ep.goal_x_m, ep.goal_y_m);
      ep.tries = tries;
      ep.planned_path_m = p.found ? p.length_m : -1.0;
      ep.feasible = p.found && p.length_m <= fr.max_path_m;
      if (ep.feasible) break;
    }
  }
  addMovingObstacles(s, seed, index, &ep);
  ep.seed = seed;
  ep.index = index;
  ep.family = s.name;
  return ep;
}

}  // namespace uav_fusion_nav
