// config_error.h's range checks and the field tables (config_fields.h) that drive each Config's
// validation and parsing: every entry names its field, points at its own member and keeps the
// range the hand-written validate() had before the tables.
#include <gtest/gtest.h>
#include <yaml-cpp/yaml.h>

#include <cmath>
#include <cstddef>
#include <iomanip>
#include <limits>
#include <sstream>
#include <string>
#include <vector>

#include "uav_fusion_nav/core/config_error.h"
#include "uav_fusion_nav/core/config_fields.h"
#include "uav_fusion_nav/core/observation.h"
#include "uav_fusion_nav/core/reward.h"
#include "uav_fusion_nav/core/safety_checker.h"
#include "uav_fusion_nav/core/simulator.h"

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

template <typename F>
std::string refusedField(F&& f) {
  try {
    f();
  } catch (const ConfigError& e) {
    return e.field();
  }
  return "(accepted)";
}

/// What a table entry must be, written out independently of the table: a swapped member or a
/// changed range fails the comparison.
template <class C>
struct ExpectedField {
  const char* key;
  double C::*member;
  double lo, hi;
};

/// Checks `fields` entry by entry against `expected`, then, for every field, that the default lies
/// in its range, both bounds are accepted, a value just outside either bound (and NaN) is refused
/// by validate() naming prefix + key, and that keys and members are unique (setting a field
/// through the table changes that member only).
template <class C, std::size_t N>
void expectTable(const NumberField<C> (&fields)[N], const std::vector<ExpectedField<C>>& expected,
                 const std::string& prefix) {
  ASSERT_EQ(N, expected.size());
  const C d{};
  EXPECT_EQ(refusedField([&] { d.validate(); }), "(accepted)");
  const double inf = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < N; ++i) {
    const NumberField<C>& f = fields[i];
    SCOPED_TRACE(prefix + f.key);
    EXPECT_STREQ(f.key, expected[i].key);
    EXPECT_TRUE(f.member == expected[i].member);
    EXPECT_EQ(f.lo, expected[i].lo);
    EXPECT_EQ(f.hi, expected[i].hi);
    EXPECT_STRNE(f.unit, "");
    EXPECT_GE(d.*f.member, f.lo);
    EXPECT_LE(d.*f.member, f.hi);
    for (double v : {f.lo, f.hi}) {
      C c = d;
      c.*f.member = v;
      EXPECT_EQ(refusedField([&] { c.validate(); }), "(accepted)") << v;
    }
    for (double v : {std::nextafter(f.lo, -inf), std::nextafter(f.hi, inf),
                     std::numeric_limits<double>::quiet_NaN()}) {
      C c = d;
      c.*f.member = v;
      EXPECT_EQ(refusedField([&] { c.validate(); }), prefix + f.key) << v;
    }
    C c = d;
    c.*f.member = d.*f.member == f.lo ? f.hi : f.lo;
    for (std::size_t j = 0; j < N; ++j) {
      if (j == i) continue;
      EXPECT_STRNE(fields[j].key, f.key);
      EXPECT_FALSE(fields[j].member == f.member) << fields[j].key;
      EXPECT_EQ(c.*fields[j].member, d.*fields[j].member) << fields[j].key;
    }
  }
}

/// `value` under `key` of a sim config section ("reward", "observation.guide"), as YAML.
YAML::Node simYaml(const std::string& section, const std::string& key, double value) {
  std::ostringstream v;
  v << std::setprecision(17) << value;
  const std::string inner = "{" + key + ": " + v.str() + "}";
  return YAML::Load(section == "observation.guide" ? "observation: {guide: " + inner + "}"
                                                   : section + ": " + inner);
}

/// Each field of `section` in the sim config reaches its member through the YAML parser, and an
/// out-of-range value there is refused naming the field.
template <class C, std::size_t N, class Get>
void expectSimYamlReads(const NumberField<C> (&fields)[N], const std::string& section, Get get) {
  for (const NumberField<C>& f : fields) {
    SCOPED_TRACE(section + "." + f.key);
    const double v = get(SimConfig{}).*f.member == f.lo ? f.hi : f.lo;
    EXPECT_EQ(get(parseSimConfig(simYaml(section, f.key, v), "<t>")).*f.member, v);
    EXPECT_EQ(refusedField([&] { parseSimConfig(simYaml(section, f.key, f.hi + 1.0), "<t>"); }),
              section + "." + f.key);
  }
}

TEST(ConfigFields, GoalGuideTable) {
  using G = GoalGuideConfig;
  expectTable(kGoalGuideFields,
              {{"resolution_m", &G::resolution_m, 0.05, 1.0},
               {"clearance_m", &G::clearance_m, 0.0, 10.0},
               {"preferred_clearance_m", &G::preferred_clearance_m, 0.0, 20.0},
               {"clearance_weight", &G::clearance_weight, 0.0, 1000.0},
               {"boundary_margin_m", &G::boundary_margin_m, 0.0, 10.0},
               {"lookahead_m", &G::lookahead_m, 0.1, 50.0}},
              "observation.guide.");
  expectSimYamlReads(kGoalGuideFields, "observation.guide",
                     [](const SimConfig& c) { return c.guide; });
}

TEST(ConfigFields, RewardTable) {
  using R = RewardConfig;
  expectTable(kRewardFields,
              {{"c_d", &R::c_d, 0.0, 1e6},
               {"c_p", &R::c_p, 0.0, 1e6},
               {"c_diff", &R::c_diff, 0.0, 1e6},
               {"c_s", &R::c_s, 0.0, 1e6},
               {"c_m", &R::c_m, 0.0, 1e6},
               {"c_c", &R::c_c, 0.0, 1e6},
               {"c_o", &R::c_o, 0.0, 1e6},
               {"c_f", &R::c_f, 0.0, 1e6},
               {"c_time", &R::c_time, 0.0, 1e6},
               {"completion_reward", &R::completion_reward, 0.0, 1e6},
               {"collision_penalty", &R::collision_penalty, 0.0, 1e6},
               {"pre_collision_scale", &R::pre_collision_scale, 0.0, 1e6},
               {"out_of_bounds_penalty", &R::out_of_bounds_penalty, 0.0, 1e6},
               {"timeout_penalty", &R::timeout_penalty, 0.0, 1e6},
               {"geodesic_clearance_m", &R::geodesic_clearance_m, 0.0, 10.0}},
              "reward.");
  expectSimYamlReads(kRewardFields, "reward", [](const SimConfig& c) { return c.reward; });
  // The fields beside the table are still read.
  const SimConfig c = parseSimConfig(
      YAML::Load("reward: {heading_gated_by_speed: true, progress: geodesic}"), "<t>");
  EXPECT_TRUE(c.reward.heading_gated_by_speed);
  EXPECT_EQ(c.reward.progress, RewardConfig::Progress::kGeodesic);
}

TEST(ConfigFields, SafetyTable) {
  using S = SafetyConfig;
  expectTable(kSafetyFields,
              {{"resolution_m", &S::resolution_m, 0.02, 2.0},
               {"max_range_m", &S::max_range_m, 0.5, 100.0},
               {"band_m", &S::band_m, 0.05, 10.0},
               {"prob_hit", &S::prob_hit, 0.5, 1.0},
               {"prob_miss", &S::prob_miss, 0.0, 0.5},
               {"horizon_s", &S::horizon_s, 0.1, 10.0},
               {"min_clearance_m", &S::min_clearance_m, 0.0, 10.0},
               {"margin_m", &S::margin_m, 0.0, 5.0},
               {"scan_margin_m", &S::scan_margin_m, 0.0, 1.0},
               {"reverse_mps", &S::reverse_mps, 0.0, 5.0}},
              "safety.");
  // The vectors beside the table are still checked.
  SafetyConfig c;
  c.speed_scales = {1.5};
  EXPECT_EQ(refusedField([&] { c.validate(); }), "safety.speed_scales");
  c = SafetyConfig{};
  c.yaw_offsets_radps.clear();
  EXPECT_EQ(refusedField([&] { c.validate(); }), "safety.yaw_offsets_radps");
}

TEST(ConfigFields, HelpersIterateTheTable) {
  GoalGuideConfig a, b;
  EXPECT_TRUE(fieldsEqual(kGoalGuideFields, a, b));
  b.lookahead_m += 1.0;
  EXPECT_FALSE(fieldsEqual(kGoalGuideFields, a, b));
  EXPECT_NE(a, b);
  const auto values = fieldValues(kGoalGuideFields, b);
  ASSERT_EQ(values.size(), std::size(kGoalGuideFields));
  EXPECT_STREQ(values.back().first, "lookahead_m");
  EXPECT_EQ(values.back().second, b.lookahead_m);
}

}  // namespace
}  // namespace uav_fusion_nav
