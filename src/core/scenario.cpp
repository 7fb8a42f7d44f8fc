#include "uav_fusion_nav/core/scenario.h"

#include <cmath>
#include <filesystem>

#include "uav_fusion_nav/core/config_error.h"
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

void requireObstacle(const Obstacle& o, const std::string& field) {
  requireInRange(field + ".height_m", o.height_m, 0.01, 100.0);
  if (o.shape == ObstacleShape::kCylinder) {
    requireInRange(field + ".radius_m", o.radius_m, 0.01, 20.0);
  } else {
    requireInRange(field + ".size_x_m", o.size_x_m, 0.01, 40.0);
    requireInRange(field + ".size_y_m", o.size_y_m, 0.01, 40.0);
  }
}

double sample(Rng& rng, const Interval& iv) { return iv.lo == iv.hi ? iv.lo : rng.uniform(iv.lo, iv.hi); }

}  // namespace

Scenario loadScenario(const std::string& path) {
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
    ro.finish();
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
  if (s.pairs.empty() && !(sg.has("start_region") && sg.has("goal_region"))) {
    sg.fail("pairs", "is required unless both start_region and goal_region are given");
  }
  sg.get("start_jitter_m", s.start_jitter_m);
  sg.get("goal_jitter_m", s.goal_jitter_m);
  sg.get("yaw_noise_rad", s.yaw_noise_rad);
  sg.finish();
  r.finish();
  s.validate();
  return s;
}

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
      const RandomShape& sh = random.shapes[i];
      const std::string f = "random_obstacles.shapes[" + std::to_string(i) + "]";
      requireGreater(f + ".weight", sh.weight, 0.0);
      requireInRange(f + ".height_m", sh.height_m.lo, 0.01, 100.0);
      requireInRange(f + ".radius_m", sh.radius_m.lo, 0.01, 20.0);
      requireInRange(f + ".size_x_m", sh.size_x_m.lo, 0.01, 40.0);
      requireInRange(f + ".size_y_m", sh.size_y_m.lo, 0.01, 40.0);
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
  } catch (const ConfigError& e) {
    throw ConfigError(e.field(), source + ": " + e.reason());
  }
}

Episode generateEpisode(const Scenario& s, uint64_t seed, uint64_t index) {
  Rng rng(seed, index);
  Episode ep;
  ep.seed = seed;
  ep.index = index;
  if (!s.pairs.empty()) {
    const StartGoalPair& p = s.pairs[index % s.pairs.size()];
    ep.start_x_m = p.start_x_m;
    ep.start_y_m = p.start_y_m;
    ep.goal_x_m = p.goal_x_m;
    ep.goal_y_m = p.goal_y_m;
  } else {
    ep.start_x_m = rng.uniform(s.start_region.x_min, s.start_region.x_max);
    ep.start_y_m = rng.uniform(s.start_region.y_min, s.start_region.y_max);
    ep.goal_x_m = rng.uniform(s.goal_region.x_min, s.goal_region.x_max);
    ep.goal_y_m = rng.uniform(s.goal_region.y_min, s.goal_region.y_max);
  }
  if (s.start_jitter_m > 0) {
    ep.start_x_m += rng.uniform(-s.start_jitter_m, s.start_jitter_m);
    ep.start_y_m += rng.uniform(-s.start_jitter_m, s.start_jitter_m);
  }
  if (s.goal_jitter_m > 0) {
    ep.goal_x_m += rng.uniform(-s.goal_jitter_m, s.goal_jitter_m);
    ep.goal_y_m += rng.uniform(-s.goal_jitter_m, s.goal_jitter_m);
  }
  ep.start_yaw_rad = std::atan2(ep.goal_y_m - ep.start_y_m, ep.goal_x_m - ep.start_x_m);
  if (s.yaw_noise_rad > 0) ep.start_yaw_rad += rng.uniform(-s.yaw_noise_rad, s.yaw_noise_rad);
  ep.start_yaw_rad = wrapAngle(ep.start_yaw_rad);

  ep.obstacles = s.obstacles;
  const RandomObstacles& ro = s.random;
  if (ro.count_max > 0) {
    const int n = static_cast<int>(rng.integer(ro.count_min, ro.count_max));
    double total_weight = 0;
    for (const auto& sh : ro.shapes) total_weight += sh.weight;
    for (int i = 0; i < n; ++i) {
      for (int attempt = 0; attempt < ro.max_attempts; ++attempt) {
        double pick = rng.uniform() * total_weight;
        size_t k = 0;
        while (k + 1 < ro.shapes.size() && pick >= ro.shapes[k].weight) pick -= ro.shapes[k++].weight;
        const RandomShape& sh = ro.shapes[k];
        Obstacle o;
        o.shape = sh.shape;
        o.x_m = rng.uniform(ro.region.x_min, ro.region.x_max);
        o.y_m = rng.uniform(ro.region.y_min, ro.region.y_max);
        o.height_m = sample(rng, sh.height_m);
        if (sh.shape == ObstacleShape::kCylinder) {
          o.radius_m = sample(rng, sh.radius_m);
        } else {
          o.size_x_m = sample(rng, sh.size_x_m);
          o.size_y_m = sh.square ? o.size_x_m : sample(rng, sh.size_y_m);
          o.yaw_rad = sample(rng, sh.yaw_rad);
        }
        bool ok = o.signedDistance(ep.start_x_m, ep.start_y_m) >= ro.clearance_m &&
                  o.signedDistance(ep.goal_x_m, ep.goal_y_m) >= ro.clearance_m;
        for (size_t j = 0; ok && j < ep.obstacles.size(); ++j) {
          const Obstacle& q = ep.obstacles[j];
          ok = std::hypot(o.x_m - q.x_m, o.y_m - q.y_m) >=
               o.boundingRadius() + q.boundingRadius() + ro.min_gap_m;
        }
        if (ok) {
          ep.obstacles.push_back(o);
          break;
        }
      }
    }
  }
  return ep;
}

}  // namespace uav_fusion_nav
