#include <gtest/gtest.h>

#include <limits>

#include "uav_fusion_nav/core/config_error.h"

namespace uav_fusion_nav {
namespace {

TEST(ConfigError, RangeChecksNameTheFieldAndValue) {
  EXPECT_NO_THROW(requireInRange("a", 1.0, 0.0, 1.0));
  try {
    requireInRange("lidar.max_range_m", 12.5, 0.0, 10.0);
    FAIL() << "expected ConfigError";
  } catch (const ConfigError& e) {
    EXPECT_EQ(e.field(), "lidar.max_range_m");
    EXPECT_NE(std::string(e.what()).find("12.5"), std::string::npos) << e.what();
  }
}

TEST(ConfigError, NonFiniteValuesAreRejected) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW(requireInRange("x", nan, -1e9, 1e9), ConfigError);
  EXPECT_THROW(requireGreater("x", std::numeric_limits<double>::infinity(), 0.0), ConfigError);
  EXPECT_THROW(requireGreater("x", 0.0, 0.0), ConfigError);
  EXPECT_NO_THROW(requireGreater("x", 1e-9, 0.0));
}

}  // namespace
}  // namespace uav_fusion_nav
