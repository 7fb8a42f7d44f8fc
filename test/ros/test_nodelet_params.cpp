// The nodelets' own scalar parameters (nodelet_params.h): each table against its expected key,
// member and range, and validate() refusing a value outside it naming the parameter.
#include <gtest/gtest.h>

#include <fstream>
#include <sstream>

#include "../core/field_table_checks.h"
#include "uav_fusion_nav/core/config_error.h"
#include "uav_fusion_nav/ros/nodelet_params.h"
#include "uav_fusion_nav/ros/parameter_reference.h"

namespace uav_fusion_nav {
namespace {

using testing::expectTable;
using testing::refusedField;

TEST(NodeletParams, DecisionTable) {
  using D = DecisionNodeParams;
  expectTable(kDecisionNodeFields,
              {{"stale_timeout_s", &D::stale_timeout_s, 0.0, kNoUpperBound, Bound::kAbove},
               {"sync_tolerance_s", &D::sync_tolerance_s, 0.0, kNoUpperBound}},
              "");
  D d;
  d.sync_tolerance_s = 0.0;  // exact stamps only
  EXPECT_EQ(refusedField([&] { d.validate(); }), "(accepted)");
}

TEST(NodeletParams, SafetyFilterTable) {
  using S = SafetyFilterNodeParams;
  expectTable(kSafetyFilterNodeFields,
              {{"stale_timeout_s", &S::stale_timeout_s, 0.0, kNoUpperBound, Bound::kAbove}}, "");
}

TEST(NodeletParams, SimTables) {
  using S = SimNodeParams;
  expectTable(kSimNodeFields,
              {{"real_time_factor", &S::real_time_factor, 0.0, 1e4, Bound::kAboveAtMost},
               {"cmd_timeout_s", &S::cmd_timeout_s, 0.0, kNoUpperBound, Bound::kAbove},
               {"republish_period_s", &S::republish_period_s, 0.0, kNoUpperBound, Bound::kAbove}},
              "");
  expectTable(kSimNodeIntFields,
              {{"seed", &S::seed, 0, kNoUpperBound},
               {"episode_index", &S::episode_index, 0, kNoUpperBound},
               {"max_episodes", &S::max_episodes, 0, kNoUpperBound}},
              "");
  S s;
  s.real_time_factor = 1e4;  // the largest factor the nodelet took before the table
  EXPECT_EQ(refusedField([&] { s.validate(); }), "(accepted)");
  s.real_time_factor = 0.0;
  EXPECT_EQ(refusedField([&] { s.validate(); }), "real_time_factor");
  s = S{};
  s.republish_period_s = 0.0;  // a zero wall-timer period: the lockstep sim would spin
  EXPECT_EQ(refusedField([&] { s.validate(); }), "republish_period_s");
  s = S{};
  s.cmd_timeout_s = -1.0;  // every command would be dropped at once
  EXPECT_EQ(refusedField([&] { s.validate(); }), "cmd_timeout_s");
}

TEST(ParameterReference, TheCommittedDocumentIsTheTablesOutput) {
  const std::string doc = parameterReference();
  // a row per field, rendered from the table (default, range, unit)
  EXPECT_NE(doc.find("| `republish_period_s` | 1 | > 0 | s |"), std::string::npos);
  EXPECT_NE(doc.find("| `max_range_m` | 10 | > `min_range_m` | m |"), std::string::npos);
  EXPECT_NE(doc.find("| `diagnostics/period_s` | 1 | [0.05, 60] | s |"), std::string::npos);
  std::ifstream in(std::string(UFN_SOURCE_DIR) + "/docs/parameters.md");
  ASSERT_TRUE(in) << "docs/parameters.md is missing";
  std::stringstream committed;
  committed << in.rdbuf();
  EXPECT_EQ(committed.str(), doc)
      << "docs/parameters.md is stale: rosrun uav_fusion_nav print_parameters > docs/parameters.md";
}

}  // namespace
}  // namespace uav_fusion_nav
