// rng.h: the portable generator every episode, sensor noise and layout is drawn from. Pinned
// outputs (a change would silently change every scenario), and the samplers' ranges and moments.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <set>

#include "uav_fusion_nav/core/rng.h"

namespace uav_fusion_nav {
namespace {

TEST(Rng, OutputsArePinnedAcrossVersionsAndPlatforms) {
  EXPECT_EQ(splitmix64(0), 0xE220A8397B1DCDAFull);  // the reference splitmix64's first output
  Rng r(42);
  EXPECT_EQ(r.next(), 0x5c8961e1f2055d33ull);
  EXPECT_EQ(r.next(), 0xe182e8e848466886ull);
  EXPECT_EQ(r.next(), 0x9f7313650e290a18ull);
  EXPECT_EQ(Rng(7, 3).next(), 0x896028190c2c1afeull);
}

TEST(Rng, SameSeedSameSequenceAndStreamsDiffer) {
  Rng a(5, 1), b(5, 1), c(5, 2), d(6, 1);
  std::set<uint64_t> firsts;
  for (int i = 0; i < 100; ++i) {
    const uint64_t x = a.next();
    EXPECT_EQ(x, b.next());
    firsts.insert(x);
  }
  EXPECT_EQ(firsts.size(), 100u);
  EXPECT_NE(Rng(5, 1).next(), c.next());
  EXPECT_NE(Rng(5, 1).next(), d.next());
  Rng e(9);
  const double n0 = e.normal();
  e.reseed(9);  // reseeding forgets the polar method's spare value
  EXPECT_DOUBLE_EQ(e.normal(), n0);
}

TEST(Rng, SamplersStayInTheirRangesWithTheRightMoments) {
  Rng r(1);
  const int n = 200000;
  double sum_u = 0, sum_n = 0, sum_n2 = 0;
  bool lo_hit = false, hi_hit = false;
  for (int i = 0; i < n; ++i) {
    const double u = r.uniform();
    ASSERT_GE(u, 0.0);
    ASSERT_LT(u, 1.0);
    sum_u += u;
    const double v = r.uniform(-2.0, 3.0);
    ASSERT_GE(v, -2.0);
    ASSERT_LT(v, 3.0);
    const int64_t k = r.integer(-1, 1);
    ASSERT_GE(k, -1);
    ASSERT_LE(k, 1);
    lo_hit = lo_hit || k == -1;
    hi_hit = hi_hit || k == 1;
    const double z = r.normal();
    sum_n += z;
    sum_n2 += z * z;
  }
  EXPECT_TRUE(lo_hit && hi_hit);  // integer() includes both ends
  EXPECT_NEAR(sum_u / n, 0.5, 0.005);
  EXPECT_NEAR(sum_n / n, 0.0, 0.01);
  EXPECT_NEAR(sum_n2 / n, 1.0, 0.02);
}

}  // namespace
}  // namespace uav_fusion_nav
