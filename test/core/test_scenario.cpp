// The episode generator (scenario.h): random-obstacle rules (region, gap, clearance, running out
// of attempts), determinism field by field, mixture weights, and golden episodes that pin the
// generator across versions.
#include <gtest/gtest.h>

#include <map>
#include <string>

#include "test_helpers.h"
#include "uav_fusion_nav/core/scenario.h"

namespace uav_fusion_nav {
namespace {

using testing::describe;
using testing::fnv1a;
using testing::sourcePath;

/// Clutter of `n` cylinders and boxes in a 12 x 10 m region, start (-8, 0), goal (8, 0).
Scenario clutter(int n, double gap, Region region = {-6.0, 6.0, -5.0, 5.0}) {
  Scenario s;
  s.name = s.source = "test_clutter";
  s.arena = {-10.0, 10.0, -6.0, 6.0};
  s.pairs = {{-8.0, 0.0, 8.0, 0.0}};
  s.random.count_min = s.random.count_max = n;
  s.random.region = region;
  RandomShape cyl, bx;
  cyl.shape = ObstacleShape::kCylinder;
  cyl.radius_m = {0.2, 0.6};
  bx.shape = ObstacleShape::kBox;
  bx.size_x_m = {0.4, 1.2};
  bx.size_y_m = {0.4, 1.2};
  s.random.shapes = {cyl, bx};
  s.random.min_gap_m = gap;
  s.random.clearance_m = 2.0;
  s.validate();
  return s;
}

double circleGap(const Obstacle& a, const Obstacle& b) {
  return std::hypot(a.x_m - b.x_m, a.y_m - b.y_m) - a.boundingRadius() - b.boundingRadius();
}

/// Region, gap and start/goal clearance of every random obstacle of `ep`.
void expectRules(const Scenario& s, const Episode& ep) {
  for (size_t i = 0; i < ep.obstacles.size(); ++i) {
    const Obstacle& o = ep.obstacles[i];
    EXPECT_TRUE(s.random.region.contains(o.x_m, o.y_m)) << "obstacle " << i;
    EXPECT_GE(o.signedDistance(ep.start_x_m, ep.start_y_m), s.random.clearance_m);
    EXPECT_GE(o.signedDistance(ep.goal_x_m, ep.goal_y_m), s.random.clearance_m);
    for (size_t j = 0; j < i; ++j) {
      EXPECT_GE(circleGap(o, ep.obstacles[j]), s.random.min_gap_m - 1e-9) << i << " vs " << j;
    }
  }
}

TEST(Scenario, RandomObstaclesKeepRegionGapAndClearance) {
  const Scenario s = clutter(8, 1.5);
  std::map<ObstacleShape, int> shapes;
  for (uint64_t k = 0; k < 40; ++k) {
    const Episode ep = generateEpisode(s, 3, k);
    ASSERT_EQ(ep.obstacles.size(), 8u) << "episode " << k;  // room for all of them
    expectRules(s, ep);
    for (const Obstacle& o : ep.obstacles) ++shapes[o.shape];
  }
  EXPECT_GT(shapes[ObstacleShape::kCylinder], 100);  // both kinds, about half each
  EXPECT_GT(shapes[ObstacleShape::kBox], 100);
}

TEST(Scenario, RunningOutOfAttemptsPlacesFewerAndKeepsTheRules) {
  // 30 obstacles 1 m apart cannot fit in a 2 x 2 m region: fewer are placed, none breaks a rule.
  const Scenario s = clutter(30, 1.0, {-1.0, 1.0, -1.0, 1.0});
  for (uint64_t k = 0; k < 5; ++k) {
    const Episode ep = generateEpisode(s, 1, k);
    EXPECT_GE(ep.obstacles.size(), 1u);
    EXPECT_LT(ep.obstacles.size(), 6u);
    expectRules(s, ep);
  }
}

TEST(Scenario, SameSeedAndIndexGiveTheSameEpisodeInEveryField) {
  const Scenario s = loadScenario(sourcePath("scenarios/training_broad.yaml"));
  for (uint64_t k = 0; k < 6; ++k) {
    EXPECT_EQ(describe(generateEpisode(s, 21, k)), describe(generateEpisode(s, 21, k)));
  }
  const std::string a = describe(generateEpisode(s, 21, 0));
  EXPECT_NE(a, describe(generateEpisode(s, 21, 1)));  // the next index
  EXPECT_NE(a, describe(generateEpisode(s, 22, 0)));  // another seed
}

TEST(Scenario, MixtureDrawsFamiliesByWeight) {
  const Scenario s = loadScenario(sourcePath("scenarios/training_broad.yaml"));
  ASSERT_EQ(s.components.size(), s.component_weights.size());
  double total = 0;
  for (double w : s.component_weights) total += w;
  std::map<std::string, int> seen;
  const int n = 600;
  for (int k = 0; k < n; ++k) ++seen[generateEpisode(s, 4, k).family];
  for (size_t i = 0; i < s.components.size(); ++i) {
    const double p = s.component_weights[i] / total;
    const double sd = std::sqrt(p * (1 - p) / n);
    EXPECT_NEAR(seen[s.components[i].name] / double(n), p, 4 * sd) << s.components[i].name;
  }
}

TEST(Scenario, GoldenEpisodesPinTheGenerator) {
  // Digests of whole episodes (every field, 9 significant digits). A change here means every
  // published result and every training run drew different layouts: if the generator changed on
  // purpose, update the digests and say so in the commit and the results. Taken 2026-12-16.
  struct Golden {
    const char* file;
    uint64_t seed, index, digest;
  };
  const Golden golden[] = {
      {"scenarios/mission_1.yaml", 0, 0, 11762270065474738961ull},
      {"scenarios/generalization_2.yaml", 2, 7, 14182069824039147924ull},
      {"scenarios/training_broad.yaml", 5, 3, 7344712960901644979ull},
      {"scenarios/validation/baffles.yaml", 1000003, 11, 13631222527222428024ull},
  };
  for (const Golden& g : golden) {
    const Episode e = generateEpisode(loadScenario(sourcePath(g.file)), g.seed, g.index);
    EXPECT_EQ(fnv1a(describe(e)), g.digest)
        << g.file << " seed " << g.seed << " index " << g.index << ": " << describe(e);
  }
}

}  // namespace
}  // namespace uav_fusion_nav
