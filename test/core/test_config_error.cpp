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
#include <type_traits>
#include <vector>

#include "field_table_checks.h"
#include "test_helpers.h"
#include "uav_fusion_nav/core/apf_planner.h"
#include "uav_fusion_nav/core/config_error.h"
#include "uav_fusion_nav/core/config_fields.h"
#include "uav_fusion_nav/core/depth_preprocessor.h"
#include "uav_fusion_nav/core/dwa_planner.h"
#include "uav_fusion_nav/core/grid_path.h"
#include "uav_fusion_nav/core/lidar_downsampler.h"
#include "uav_fusion_nav/core/observation.h"
#include "uav_fusion_nav/core/reward.h"
#include "uav_fusion_nav/core/safety_checker.h"
#include "uav_fusion_nav/core/sensor_schedule.h"
#include "uav_fusion_nav/core/sensors.h"
#include "uav_fusion_nav/core/simulator.h"
#include "uav_fusion_nav/core/torch_model.h"
#include "uav_fusion_nav/core/uav_world.h"

namespace uav_fusion_nav {
namespace {

using testing::ExpectedField;
using testing::expectTable;
using testing::refusedField;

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

/// A value of the field inside its range (given the other fields of `d`) and unlike its default.
template <class C, class T>
T insideValue(const NumberField<C, T>& f, const C& d) {
  const double lo = f.lower(d), hi = f.upper(d);
  const bool bounded = std::isfinite(hi) && f.bound != Bound::kAbove;
  T v = static_cast<T>(bounded ? 0.5 * (lo + hi) : lo + 1.0);
  if (v == d.*f.member) v = static_cast<T>(bounded ? 0.25 * lo + 0.75 * hi : lo + 2.0);
  return v;
}
/// A value of the field outside its range (given the other fields of `d`).
template <class C, class T>
T outsideValue(const NumberField<C, T>& f, const C& d) {
  if (f.bound == Bound::kAbove) return static_cast<T>(f.lower(d));
  return static_cast<T>(std::isfinite(f.upper(d)) ? f.upper(d) + 1.0 : f.lower(d) - 1.0);
}

template <class T>
std::string yamlNumber(T value) {
  std::ostringstream v;
  v << std::setprecision(17) << value;
  return v.str();
}

/// Each field reaches its member through a parser, `parse(key, value)` -> the section's config
/// (the others at their defaults `d`), and an out-of-range value there is refused naming
/// prefix + key.
template <class C, class T, std::size_t N, class Parse>
void expectYamlReads(const NumberField<C, T> (&fields)[N], const C& d, const std::string& prefix,
                     Parse parse) {
  for (const NumberField<C, T>& f : fields) {
    SCOPED_TRACE(prefix + f.key);
    const T v = insideValue(f, d);
    EXPECT_EQ(parse(f.key, yamlNumber(v)).*f.member, v);
    EXPECT_EQ(refusedField([&] { parse(f.key, yamlNumber(outsideValue(f, d))); }), prefix + f.key);
  }
}

/// The same through the sim config's parser, for the section at the dotted `section` path
/// ("reward", "lidar.mount", "observation.guide"); `get` picks the section out of a SimConfig.
template <class C, class T, std::size_t N, class Get>
void expectSimYamlReads(const NumberField<C, T> (&fields)[N], const std::string& section, Get get) {
  expectYamlReads(fields, get(SimConfig{}), section + ".",
                  [&](const std::string& key, const std::string& value) {
                    std::string yaml = "{" + key + ": " + value + "}";
                    std::string rest = section;
                    for (size_t dot; (dot = rest.rfind('.')) != std::string::npos;) {
                      yaml = "{" + rest.substr(dot + 1) + ": " + yaml + "}";
                      rest = rest.substr(0, dot);
                    }
                    return get(parseSimConfig(YAML::Load(rest + ": " + yaml), "<t>"));
                  });
}

/// The same for a top-level `section` whose other keys start from `base` (a YAML map), where the
/// defaults would let one field's inside value refuse another (uav.radius_m above altitude_m).
template <class C, class T, std::size_t N, class Get>
void expectSimSectionReads(const NumberField<C, T> (&fields)[N], const std::string& section,
                           const std::string& base, Get get) {
  const C d = get(parseSimConfig(YAML::Load(section + ": " + base), "<t>"));
  expectYamlReads(fields, d, section + ".", [&](const std::string& key, const std::string& value) {
    YAML::Node root;
    root[section] = YAML::Load(base);
    root[section][key] = YAML::Load(value);
    return get(parseSimConfig(root, "<t>"));
  });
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

TEST(ConfigFields, PlannerTables) {
  using A = ApfConfig;
  expectTable(kApfFields,
              {{"k_att", &A::k_att, 0.0, 1e3},
               {"k_rep", &A::k_rep, 0.0, 1e3},
               {"k_tan", &A::k_tan, 0.0, 1e3},
               {"influence_m", &A::influence_m, 0.0, kNoUpperBound, Bound::kAbove},
               {"safety_distance_m", &A::safety_distance_m, 0.0, 100.0},
               {"min_clearance_m", &A::min_clearance_m, 1e-4, kNoUpperBound, Bound::kClosed,
                nullptr, &A::influence_m},
               {"k_w", &A::k_w, 0.0, kNoUpperBound, Bound::kAbove},
               {"slow_distance_m", &A::slow_distance_m, 0.0, kNoUpperBound, Bound::kAbove},
               {"tie_angle_rad", &A::tie_angle_rad, 0.0, 1.5707963267948966},
               {"front_half_angle_rad", &A::front_half_angle_rad, 0.0, 3.14159265358979323846}},
              "");
  expectYamlReads(kApfFields, A{}, "", [](const std::string& key, const std::string& value) {
    return parseApfConfig(YAML::Load("{" + key + ": " + value + "}"), "<t>");
  });
  using D = DwaConfig;
  expectTable(kDwaIntFields,
              {{"v_samples", &D::v_samples, 2, 101}, {"w_samples", &D::w_samples, 3, 201}}, "");
  expectTable(kDwaFields,
              {{"horizon_s", &D::horizon_s, 0.05, 20.0},
               {"heading_weight", &D::heading_weight, 0.0, 1e3},
               {"clearance_weight", &D::clearance_weight, 0.0, 1e3},
               {"velocity_weight", &D::velocity_weight, 0.0, 1e3},
               {"safety_distance_m", &D::safety_distance_m, 0.0, 100.0},
               {"clearance_cap_m", &D::clearance_cap_m, 0.0, kNoUpperBound, Bound::kAbove},
               {"arc_step_m", &D::arc_step_m, 1e-3, kNoUpperBound, Bound::kClosed, nullptr,
                &D::clearance_cap_m}},
              "");
  auto dwa = [](const std::string& key, const std::string& value) {
    return parseDwaConfig(YAML::Load("{" + key + ": " + value + "}"), "<t>");
  };
  expectYamlReads(kDwaIntFields, D{}, "", dwa);
  expectYamlReads(kDwaFields, D{}, "", dwa);
  // v_min_mps, beside the tables.
  EXPECT_EQ(dwa("v_min_mps", "-0.5").v_min_mps, -0.5);
  EXPECT_EQ(refusedField([&] { dwa("v_min_mps", ".inf"); }), "v_min_mps");
}

TEST(ConfigFields, SensorTables) {
  using L = LidarConfig;
  LidarConfig one_ring;  // elevation_max_deg may equal elevation_min_deg
  one_ring.rings = 1;
  auto lidar_ok = [](const L& c) { c.validate(); };
  expectTable(kLidarIntFields, {{"rings", &L::rings, 1, 128}}, "lidar.");
  expectTable(kLidarFields,
              {{"elevation_min_deg", &L::elevation_min_deg, -89.0, 89.0},
               {"elevation_max_deg", &L::elevation_max_deg, -89.0, 89.0, Bound::kClosed,
                &L::elevation_min_deg},
               {"azimuth_resolution_deg", &L::azimuth_resolution_deg, 0.05, 45.0},
               {"range_min_m", &L::range_min_m, 0.0, 10.0},
               {"range_max_m", &L::range_max_m, 0.0, kNoUpperBound, Bound::kAbove, &L::range_min_m},
               {"noise_std_m", &L::noise_std_m, 0.0, 1.0},
               {"noise_std_per_m", &L::noise_std_per_m, 0.0, 0.1},
               {"noise_std_per_m2", &L::noise_std_per_m2, 0.0, 0.01},
               {"dropout_prob", &L::dropout_prob, 0.0, 1.0},
               {"latency_s", &L::latency_s, 0.0, 2.0}},
              "lidar.", lidar_ok, one_ring);
  expectSimYamlReads(kLidarIntFields, "lidar", [](const SimConfig& c) { return c.lidar; });
  expectSimYamlReads(kLidarFields, "lidar", [](const SimConfig& c) { return c.lidar; });
  L flat;  // beside the tables: more than one ring needs an elevation span
  flat.elevation_max_deg = flat.elevation_min_deg;
  EXPECT_EQ(refusedField([&] { flat.validate(); }), "lidar.elevation_max_deg");

  using K = DepthCameraConfig;
  expectTable(kDepthCameraIntFields,
              {{"width", &K::width, 4, 4096}, {"height", &K::height, 4, 4096}}, "camera.");
  expectTable(kDepthCameraFields,
              {{"hfov_deg", &K::hfov_deg, 1.0, 170.0},
               {"vfov_deg", &K::vfov_deg, 1.0, 170.0},
               {"range_min_m", &K::range_min_m, 0.0, 10.0},
               {"range_max_m", &K::range_max_m, 0.0, kNoUpperBound, Bound::kAbove, &K::range_min_m},
               {"noise_std_at_1m_m", &K::noise_std_at_1m_m, 0.0, 1.0},
               {"latency_s", &K::latency_s, 0.0, 2.0}},
              "camera.");
  expectSimYamlReads(kDepthCameraIntFields, "camera", [](const SimConfig& c) { return c.camera; });
  expectSimYamlReads(kDepthCameraFields, "camera", [](const SimConfig& c) { return c.camera; });

  using M = SensorMount;
  const std::vector<ExpectedField<M>> mount{{"x_m", &M::x_m, -5.0, 5.0},
                                            {"y_m", &M::y_m, -5.0, 5.0},
                                            {"z_m", &M::z_m, -5.0, 5.0},
                                            {"yaw_rad", &M::yaw_rad, -7.0, 7.0}};
  for (const std::string prefix : {"lidar.mount.", "camera.mount."}) {
    expectTable(
        kSensorMountFields, mount, prefix, [&](const M& m) { m.validate(prefix.c_str()); }, M{});
  }
  expectSimYamlReads(kSensorMountFields, "lidar.mount",
                     [](const SimConfig& c) { return c.lidar.mount; });
  expectSimYamlReads(kSensorMountFields, "camera.mount",
                     [](const SimConfig& c) { return c.camera.mount; });
}

TEST(ConfigFields, UavAndEpisodeTables) {
  using U = UavConfig;
  expectTable(kUavFields,
              {{"mass_kg", &U::mass_kg, 0.01, 1000.0},
               {"radius_m", &U::radius_m, 0.01, 5.0},
               {"altitude_m", &U::altitude_m, 0.0, 100.0, Bound::kClosed, &U::radius_m},
               {"v_max_mps", &U::v_max_mps, 0.01, 50.0},
               {"w_max_radps", &U::w_max_radps, 0.01, 20.0},
               {"accel_max_mps2", &U::accel_max_mps2, 0.01, 100.0},
               {"yaw_accel_max_radps2", &U::yaw_accel_max_radps2, 0.01, 100.0},
               {"dt_s", &U::dt_s, 0.001, 1.0},
               {"velocity_lag_s", &U::velocity_lag_s, 0.0, 10.0},
               {"command_delay_s", &U::command_delay_s, 0.0, 10.0}},
              "uav.");
  expectTable(kUavIntFields, {{"steps_per_decision", &U::steps_per_decision, 1, 1000}}, "uav.");
  auto uav = [](const SimConfig& c) { return c.uav; };
  expectSimSectionReads(kUavFields, "uav", "{altitude_m: 60.0}", uav);
  expectSimSectionReads(kUavIntFields, "uav", "{}", uav);

  using E = EpisodeConfig;
  expectTable(kEpisodeIntFields, {{"max_decisions", &E::max_decisions, 1, 100000}}, "episode.");
  expectTable(kEpisodeFields,
              {{"goal_radius_m", &E::goal_radius_m, 0.01, 10.0},
               {"d_coll_m", &E::d_coll_m, 0.0, 10.0},
               {"d_pre_m", &E::d_pre_m, 0.0, kNoUpperBound, Bound::kAbove, &E::d_coll_m}},
              "episode.");
  auto episode = [](const SimConfig& c) { return c.episode; };
  expectSimSectionReads(kEpisodeIntFields, "episode", "{}", episode);
  expectSimSectionReads(kEpisodeFields, "episode", "{d_pre_m: 20.0}", episode);
}

TEST(ConfigFields, DisturbanceTables) {
  using W = WindConfig;
  expectTable(kWindFields,
              {{"mean_mps", &W::mean_mps, 0.0, 30.0},
               {"gust_std_mps", &W::gust_std_mps, 0.0, 20.0},
               {"gust_time_s", &W::gust_time_s, 0.01, 1000.0},
               {"drag_kg_s", &W::drag_kg_s, 0.0, 100.0},
               {"rejection_time_s", &W::rejection_time_s, 0.001, 100.0}},
              "wind.");
  expectSimSectionReads(kWindFields, "wind", "{}", [](const SimConfig& c) { return c.wind; });
  using D = OdometryDriftConfig;
  expectTable(kOdometryDriftFields,
              {{"position_walk_m_sqrt_s", &D::position_walk_m_sqrt_s, 0.0, 10.0},
               {"yaw_walk_rad_sqrt_s", &D::yaw_walk_rad_sqrt_s, 0.0, 1.0},
               {"correlation_time_s", &D::correlation_time_s, 0.0, 1e5}},
              "odometry.");
  expectSimSectionReads(kOdometryDriftFields, "odometry", "{}",
                        [](const SimConfig& c) { return c.odometry; });
}

TEST(ConfigFields, ObservationTables) {
  using L = LidarDownsamplerConfig;
  const std::vector<ExpectedField<L, int>> bins_int{{"num_bins", &L::num_bins, 4, 4096}};
  const std::vector<ExpectedField<L>> bins{
      {"angle_min_rad", &L::angle_min_rad, -6.28318530717958647692, 6.28318530717958647692},
      {"min_range_m", &L::min_range_m, 0.0, 1000.0},
      {"max_range_m", &L::max_range_m, 0.0, kNoUpperBound, Bound::kAbove, &L::min_range_m},
      {"z_min_m", &L::z_min_m, -100.0, 100.0},
      {"z_max_m", &L::z_max_m, 0.0, kNoUpperBound, Bound::kAbove, &L::z_min_m},
      {"voxel_leaf_m", &L::voxel_leaf_m, 0.0, 10.0}};
  // The nodelet's private parameters have no prefix; the sim config's section names itself.
  expectTable(kLidarBinsIntFields, bins_int, "");
  expectTable(kLidarBinsFields, bins, "");
  auto in_sim = [](const L& c) { c.validate("lidar_bins."); };
  expectTable(kLidarBinsIntFields, bins_int, "lidar_bins.", in_sim, L{});
  expectTable(kLidarBinsFields, bins, "lidar_bins.", in_sim, L{});
  auto lidar_bins = [](const SimConfig& c) { return c.lidar_bins; };
  expectSimSectionReads(kLidarBinsIntFields, "lidar_bins", "{}", lidar_bins);
  expectSimSectionReads(kLidarBinsFields, "lidar_bins", "{max_range_m: 2000.0}", lidar_bins);

  using D = DepthPreprocessorConfig;
  expectTable(kDepthIntFields,
              {{"out_width", &D::out_width, 8, 1024},
               {"out_height", &D::out_height, 8, 1024},
               {"frames", &D::frames, 1, 16}},
              "depth.");
  expectTable(kDepthFields, {{"max_range_m", &D::max_range_m, 0.5, 100.0}}, "depth.");
  auto depth = [](const SimConfig& c) { return c.depth; };
  expectSimSectionReads(kDepthIntFields, "depth", "{}", depth);
  expectSimSectionReads(kDepthFields, "depth", "{}", depth);
  using P = DepthSpacingConfig;
  expectTable(kDepthSpacingFields,
              {{"frame_spacing_s", &P::frame_spacing_s, 0.0, 10.0},
               {"max_rate_hz", &P::max_rate_hz, 1.0, 1000.0}},
              "");

  using N = StateNormalization;
  expectTable(kStateNormalizationFields,
              {{"distance_max_m", &N::distance_max_m, 1.0, 10000.0},
               {"v_max_mps", &N::v_max_mps, 0.01, 50.0},
               {"w_max_radps", &N::w_max_radps, 0.01, 20.0},
               {"track_step_m", &N::track_step_m, 1e-3, 100.0}},
              "observation.");
  // In the sim config distance_max_m is its own key; the others follow from uav.*.
  const SimConfig c = parseSimConfig(
      YAML::Load("{observation: {distance_max_m: 40.0}, uav: {v_max_mps: 2.0}}"), "<t>");
  EXPECT_EQ(c.stateNormalization().distance_max_m, 40.0);
  EXPECT_EQ(c.stateNormalization().v_max_mps, 2.0);
  EXPECT_EQ(refusedField(
                [] { parseSimConfig(YAML::Load("{observation: {distance_max_m: 0.5}}"), "<t>"); }),
            "observation.distance_max_m");
  N lags;  // beside the table
  lags.track_lags = {2, 1};
  EXPECT_EQ(refusedField([&] { lags.validate(); }), "observation.track_lags");
}

TEST(ConfigFields, SensorRatesTable) {
  using R = SensorRatesConfig;
  expectTable(kSensorRatesFields,
              {{"lidar_rate_hz", &R::lidar_rate_hz, 0.1, 1000.0},
               {"camera_rate_hz", &R::camera_rate_hz, 0.1, 1000.0},
               {"odom_rate_hz", &R::odom_rate_hz, 0.1, 1000.0}},
              "");
}

TEST(ConfigFields, GridPathTable) {
  using G = GridPathConfig;
  expectTable(kGridPathFields,
              {{"resolution_m", &G::resolution_m, 0.01, 1.0},
               {"clearance_m", &G::clearance_m, 0.0, 10.0},
               {"boundary_margin_m", &G::boundary_margin_m, 0.0, 10.0},
               {"min_height_m", &G::min_height_m, 0.0, 100.0},
               {"preferred_clearance_m", &G::preferred_clearance_m, 0.0, 20.0},
               {"clearance_weight", &G::clearance_weight, 0.0, 1000.0}},
              "grid.");
  G bad;  // the planner validates what it is given
  bad.resolution_m = 0.0;
  EXPECT_EQ(refusedField([&] { GridPathPlanner p(bad); }), "grid.resolution_m");
}

TEST(ConfigFields, TorchModelTable) {
  using M = TorchModelConfig;
  expectTable(kTorchModelIntFields, {{"num_threads", &M::num_threads, 1, 64}}, "");
  M c;
  c.num_threads = 65;
  try {
    c.validate();
    FAIL() << "num_threads 65 accepted";
  } catch (const ConfigError& e) {  // the message the model loader gave before the table
    EXPECT_STREQ(e.what(), "num_threads: value 65 is outside the allowed range [1, 64]");
  }
  c.num_threads = 0;  // refused before the file is opened
  EXPECT_EQ(refusedField([&] { TorchModel m("/nonexistent.pt", {{1}}, {1}, c); }), "num_threads");
}

TEST(ConfigFields, AboveAtMostBound) {
  EXPECT_NO_THROW(requireAboveAtMost("x", 1.0, 0.0, 1.0));
  EXPECT_THROW(requireAboveAtMost("x", 0.0, 0.0, 1.0), ConfigError);
  EXPECT_THROW(requireAboveAtMost("x", std::nextafter(1.0, 2.0), 0.0, 1.0), ConfigError);
  EXPECT_THROW(requireAboveAtMost("x", std::numeric_limits<double>::quiet_NaN(), 0.0, 1.0),
               ConfigError);
  try {
    requireAboveAtMost("x", 2.0, 0.0, 1.0);
  } catch (const ConfigError& e) {
    EXPECT_EQ(e.reason(), "value 2 is outside the allowed range (0, 1]");
  }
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
