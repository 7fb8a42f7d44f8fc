// geometry.h and observation.h's goal geometry / state normalisation: the sign conventions and
// limits that every observation, reward and planner relies on.
#include <gtest/gtest.h>

#include <cmath>

#include "test_helpers.h"
#include "uav_fusion_nav/core/geometry.h"
#include "uav_fusion_nav/core/observation.h"

namespace uav_fusion_nav {
namespace {

using testing::box;
using testing::cylinder;
constexpr double kPi = 3.14159265358979323846;

TEST(Geometry, CylinderSignedDistanceIsNegativeInside) {
  const Obstacle c = cylinder(1.0, 2.0, 0.5);
  EXPECT_NEAR(c.signedDistance(4.0, 6.0), 5.0 - 0.5, 1e-12);  // 3-4-5 from the centre
  EXPECT_NEAR(c.signedDistance(1.2, 2.0), -0.3, 1e-12);
  EXPECT_NEAR(c.signedDistance(1.0, 2.0), -0.5, 1e-12);
  EXPECT_NEAR(c.boundingRadius(), 0.5, 1e-12);
}

TEST(Geometry, RotatedBoxSignedDistanceFollowsItsYaw) {
  // 4 m x 1 m box turned by 90 deg: long along world y.
  const Obstacle b = box(0.0, 0.0, 4.0, 1.0, 0.5 * kPi);
  EXPECT_NEAR(b.signedDistance(0.0, 3.0), 1.0, 1e-9);   // beyond its end (half length 2)
  EXPECT_NEAR(b.signedDistance(2.0, 0.0), 1.5, 1e-9);   // beside it (half width 0.5)
  EXPECT_NEAR(b.signedDistance(1.5, 3.0), std::hypot(1.0, 1.0), 1e-9);  // off a corner
  EXPECT_NEAR(b.signedDistance(0.0, 1.8), -0.2, 1e-9);  // inside, 0.2 m from the end face
  EXPECT_NEAR(b.boundingRadius(), 0.5 * std::hypot(4.0, 1.0), 1e-12);
}

TEST(Geometry, RayEntersAndLeavesTheFootprint) {
  const Obstacle c = cylinder(5.0, 0.0, 1.0);
  double t_in = 0, t_out = 0;
  ASSERT_TRUE(intersectFootprint(c, 0, 0, 1, 0, &t_in, &t_out));
  EXPECT_NEAR(t_in, 4.0, 1e-12);
  EXPECT_NEAR(t_out, 6.0, 1e-12);
  EXPECT_FALSE(intersectFootprint(c, 0, 1.01, 1, 0, &t_in, &t_out));  // passes just beside it
  ASSERT_TRUE(intersectFootprint(c, 5.0, 0.0, 0, 1, &t_in, &t_out));  // from inside
  EXPECT_LT(t_in, 0.0);
  EXPECT_NEAR(t_out, 1.0, 1e-12);
  const Obstacle b = box(0.0, 3.0, 2.0, 2.0, 0.25 * kPi);  // a diamond: corner at y = 3 - sqrt 2
  ASSERT_TRUE(intersectFootprint(b, 0, 0, 0, 1, &t_in, &t_out));
  EXPECT_NEAR(t_in, 3.0 - std::sqrt(2.0), 1e-9);
  EXPECT_NEAR(t_out, 3.0 + std::sqrt(2.0), 1e-9);
  EXPECT_FALSE(intersectFootprint(b, 0, 0, 0, -1, &t_in, &t_out));  // behind the origin
}

TEST(Geometry, WrapAngleMapsToMinusPiToPi) {
  EXPECT_NEAR(wrapAngle(kPi), -kPi, 1e-12);  // half-open: +pi becomes -pi
  EXPECT_NEAR(wrapAngle(-kPi), -kPi, 1e-12);
  EXPECT_NEAR(wrapAngle(1.5 * kPi), -0.5 * kPi, 1e-12);
  EXPECT_NEAR(wrapAngle(-1.5 * kPi), 0.5 * kPi, 1e-12);
  EXPECT_NEAR(wrapAngle(7.0 * kPi + 0.1), -kPi + 0.1, 1e-9);
  EXPECT_NEAR(wrapAngle(0.3), 0.3, 1e-15);
}

TEST(Observation, GoalBearingIsPositiveToTheLeft) {
  double d = 0, th = 0;
  goalGeometry(1.0, 1.0, 0.0, 1.0, 4.0, &d, &th);  // facing +x, goal straight to +y
  EXPECT_NEAR(d, 3.0, 1e-12);
  EXPECT_NEAR(th, 0.5 * kPi, 1e-12);
  goalGeometry(0.0, 0.0, 0.5 * kPi, 2.0, 0.0, &d, &th);  // facing +y, goal at +x: to the right
  EXPECT_NEAR(th, -0.5 * kPi, 1e-12);
  goalGeometry(0.0, 0.0, 3.0, -1.0, -0.2, &d, &th);  // across the +-pi seam: wrapped
  EXPECT_NEAR(th, wrapAngle(std::atan2(-0.2, -1.0) - 3.0), 1e-12);
  EXPECT_LT(std::abs(th), 0.5);
}

TEST(Observation, StateIsNormalisedToTheUnitIntervalAndClamped) {
  const StateNormalization n;  // 30 m, 1 m/s, 1 rad/s
  float s[kStateSize];
  normalizeState(n, 15.0, 0.5 * kPi, -1.0, 0.5, s);
  EXPECT_FLOAT_EQ(s[0], 0.5f);   // d / 30
  EXPECT_FLOAT_EQ(s[1], 1.0f);   // (sin + 1) / 2: goal to the left
  EXPECT_NEAR(s[2], 0.5f, 1e-7);  // (cos + 1) / 2
  EXPECT_FLOAT_EQ(s[3], 0.0f);   // v = -v_max
  EXPECT_FLOAT_EQ(s[4], 0.75f);
  normalizeState(n, 45.0, -0.5 * kPi, 2.0, -3.0, s);
  EXPECT_FLOAT_EQ(s[0], 1.0f);  // beyond the range: clamped
  EXPECT_FLOAT_EQ(s[1], 0.0f);
  EXPECT_FLOAT_EQ(s[3], 1.0f);
  EXPECT_FLOAT_EQ(s[4], 0.0f);
}

}  // namespace
}  // namespace uav_fusion_nav
