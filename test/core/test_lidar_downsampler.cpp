#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <vector>

#include "uav_fusion_nav/core/config_error.h"
#include "uav_fusion_nav/core/lidar_downsampler.h"

namespace uav_fusion_nav {
namespace {

LidarDownsamplerConfig noVoxel() {
  LidarDownsamplerConfig c;
  c.voxel_leaf_m = 0.0;
  return c;
}

pcl::PointCloud<pcl::PointXYZ> cloudOf(const std::vector<std::array<float, 3>>& pts) {
  pcl::PointCloud<pcl::PointXYZ> cloud;
  for (const auto& p : pts) cloud.push_back(pcl::PointXYZ(p[0], p[1], p[2]));
  return cloud;
}

TEST(LidarDownsampler, EmptyCloudReadsMaxRangeEverywhere) {
  LidarDownsampler ds(noVoxel());
  std::vector<float> r(128, -1.f);
  ds.compute(pcl::PointCloud<pcl::PointXYZ>(), r.data());
  for (float v : r) EXPECT_FLOAT_EQ(v, 10.0f);
}

TEST(LidarDownsampler, PointLandsInTheBinOfItsAzimuth) {
  LidarDownsampler ds(noVoxel());
  // Bin 0 starts at -pi; +x (azimuth 0) is the start of bin 64 of 128.
  EXPECT_EQ(ds.binOf(1.f, 0.001f), 64);
  EXPECT_EQ(ds.binOf(1.f, -0.001f), 63);
  EXPECT_EQ(ds.binOf(-1.f, -0.001f), 0);
  EXPECT_EQ(ds.binOf(-1.f, 0.001f), 127);
  EXPECT_EQ(ds.binOf(0.f, 1.f), 96);  // +y, 90 deg to the left

  std::vector<float> r(128);
  ds.compute(cloudOf({{3.f, 0.01f, 0.f}, {0.01f, 2.f, 0.1f}}), r.data());
  EXPECT_NEAR(r[64], 3.f, 1e-4);
  EXPECT_NEAR(r[95], 2.f, 1e-4);  // atan2(2, 0.01) is just under 90 deg
  int at_max = 0;
  for (float v : r) at_max += (v == 10.f);
  EXPECT_EQ(at_max, 126);
}

TEST(LidarDownsampler, KeepsTheMinimumRangeOfEachBin) {
  LidarDownsampler ds(noVoxel());
  std::vector<float> r(128);
  ds.compute(cloudOf({{5.f, 0.01f, 0.f}, {2.5f, 0.01f, 0.f}, {4.f, 0.01f, 0.f}}), r.data());
  EXPECT_NEAR(r[64], 2.5f, 1e-4);
}

TEST(LidarDownsampler, DropsNonFiniteOutOfBandAndOutOfRangePoints) {
  LidarDownsampler ds(noVoxel());
  std::vector<float> r(128);
  const float nan = std::numeric_limits<float>::quiet_NaN();
  const float inf = std::numeric_limits<float>::infinity();
  const auto& stats = ds.compute(cloudOf({{nan, 0.f, 0.f},
                                          {1.f, inf, 0.f},
                                          {2.f, 0.01f, 0.9f},   // above the band
                                          {2.f, 0.01f, -0.9f},  // below the band
                                          {0.05f, 0.01f, 0.f},  // closer than min_range
                                          {20.f, 0.01f, 0.f},   // beyond max_range
                                          {6.f, 0.01f, 0.f}}),
                                 r.data());
  EXPECT_EQ(stats.input_points, 7u);
  EXPECT_EQ(stats.non_finite, 2u);
  EXPECT_EQ(stats.out_of_band, 2u);
  EXPECT_EQ(stats.out_of_range, 2u);
  EXPECT_EQ(stats.after_voxel, 1u);
  EXPECT_NEAR(r[64], 6.f, 1e-4);
  for (float v : r) EXPECT_TRUE(std::isfinite(v));
}

TEST(LidarDownsampler, VoxelGridMergesDensePointsAndKeepsTheObstacle) {
  LidarDownsamplerConfig c;
  c.voxel_leaf_m = 0.2;
  LidarDownsampler ds(c);
  pcl::PointCloud<pcl::PointXYZ> cloud;
  for (int i = 0; i < 1000; ++i) cloud.push_back(pcl::PointXYZ(4.0f + 0.0001f * i, 0.05f, 0.f));
  std::vector<float> r(128);
  const auto& stats = ds.compute(cloud, r.data());
  EXPECT_LT(stats.after_voxel, 5u);
  EXPECT_NEAR(r[64], 4.05f, 0.15);
}

TEST(LidarDownsampler, XyzPathAgreesWithPclPathWithoutVoxels) {
  LidarDownsampler ds(noVoxel());
  std::vector<float> xyz;
  pcl::PointCloud<pcl::PointXYZ> cloud;
  for (int i = 0; i < 500; ++i) {
    const float a = 0.0137f * i * i, d = 0.5f + 0.019f * i;
    const float p[3] = {d * std::cos(a), d * std::sin(a), 0.3f * std::sin(0.1f * i)};
    xyz.insert(xyz.end(), p, p + 3);
    cloud.push_back(pcl::PointXYZ(p[0], p[1], p[2]));
  }
  // to the last bit: the simulator's bins (computeXyz) are the nodelet's (computeCloud)
  std::vector<float> a(128), b(128), c(128);
  ds.compute(cloud, a.data());
  ds.computeXyz(xyz.data(), 500, b.data());
  ds.computeCloud(xyz.data(), 500, c.data());
  for (int i = 0; i < 128; ++i) {
    EXPECT_EQ(a[i], b[i]) << "bin " << i;
    EXPECT_EQ(c[i], b[i]) << "bin " << i;
  }
  EXPECT_EQ(ds.computeCloud(xyz.data(), 500, c.data()).after_voxel, 500u);
}

TEST(LidarDownsampler, NormalizeMapsToUnitInterval) {
  LidarDownsampler ds(noVoxel());
  std::vector<float> r(128, 5.f), n(128);
  r[0] = 0.f;
  r[1] = 10.f;
  ds.normalize(r.data(), n.data());
  EXPECT_FLOAT_EQ(n[0], 0.f);
  EXPECT_FLOAT_EQ(n[1], 1.f);
  EXPECT_FLOAT_EQ(n[2], 0.5f);
}

TEST(LidarDownsampler, NormalizeReadsNanAsNoReturn) {
  // std::clamp passes NaN through: a NaN range must not become a NaN network input.
  LidarDownsampler ds(noVoxel());
  std::vector<float> r(128, 5.f), n(128);
  r[0] = std::numeric_limits<float>::quiet_NaN();
  r[1] = std::numeric_limits<float>::infinity();
  r[2] = -std::numeric_limits<float>::infinity();
  ds.normalize(r.data(), n.data());
  EXPECT_FLOAT_EQ(n[0], 1.f);
  EXPECT_FLOAT_EQ(n[1], 1.f);
  EXPECT_FLOAT_EQ(n[2], 0.f);
  for (float v : n) EXPECT_TRUE(std::isfinite(v));
}

TEST(LidarDownsampler, NanPointsDoNotReachTheVoxelGridOrTheBins) {
  LidarDownsamplerConfig c;
  c.voxel_leaf_m = 0.05;
  LidarDownsampler ds(c);
  const float nan = std::numeric_limits<float>::quiet_NaN();
  std::vector<float> r(128);
  const auto& stats =
      ds.compute(cloudOf({{nan, nan, nan}, {3.f, 0.01f, 0.f}, {nan, 1.f, 0.f}}), r.data());
  EXPECT_EQ(stats.non_finite, 2u);
  EXPECT_NEAR(r[64], 3.f, 0.05);
  for (float v : r) EXPECT_TRUE(std::isfinite(v));
}

TEST(LidarDownsampler, InvalidConfigNamesTheField) {
  LidarDownsamplerConfig c;
  c.max_range_m = 0.05;  // below min_range_m
  try {
    LidarDownsampler ds(c);
    FAIL() << "expected ConfigError";
  } catch (const ConfigError& e) {
    EXPECT_EQ(e.field(), "max_range_m");
  }
  c = LidarDownsamplerConfig{};
  c.num_bins = 0;
  EXPECT_THROW(LidarDownsampler{c}, ConfigError);
  c = LidarDownsamplerConfig{};
  c.z_max_m = c.z_min_m;
  EXPECT_THROW(LidarDownsampler{c}, ConfigError);
}

}  // namespace
}  // namespace uav_fusion_nav
