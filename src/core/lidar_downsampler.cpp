#include "uav_fusion_nav/core/lidar_downsampler.h"

#include <pcl/filters/voxel_grid.h>

#include <algorithm>
#include <cmath>

#include "uav_fusion_nav/core/config_error.h"

namespace uav_fusion_nav {

namespace {
constexpr double kTwoPi = 6.28318530717958647692;
}  // namespace

void LidarDownsamplerConfig::validate(const std::string& prefix) const {
  validateFields(kLidarBinsIntFields, *this, prefix);
  validateFields(kLidarBinsFields, *this, prefix);
}

LidarDownsampler::LidarDownsampler(const LidarDownsamplerConfig& config)
    : config_(config),
      filtered_(new pcl::PointCloud<pcl::PointXYZ>),
      voxelized_(new pcl::PointCloud<pcl::PointXYZ>) {
  config_.validate();
  bin_width_rad_ = kTwoPi / config_.num_bins;
}

int LidarDownsampler::binOf(float x, float y) const {
  double a = std::atan2(static_cast<double>(y), static_cast<double>(x)) - config_.angle_min_rad;
  a -= kTwoPi * std::floor(a / kTwoPi);  // [0, 2 pi)
  const int b = static_cast<int>(a / bin_width_rad_);
  return std::min(b, config_.num_bins - 1);  // guards a == 2 pi after rounding
}

const LidarDownsampleStats& LidarDownsampler::compute(const pcl::PointCloud<pcl::PointXYZ>& cloud,
                                                      float* ranges_m) {
  stats_ = LidarDownsampleStats{};
  stats_.input_points = cloud.size();
  filtered_->clear();
  filtered_->reserve(cloud.size());
  double r2;
  for (const auto& p : cloud.points) {
    if (accept(p.x, p.y, p.z, &r2)) filtered_->push_back(p);
  }
  if (config_.voxel_leaf_m > 0.0 && !filtered_->empty()) {
    pcl::VoxelGrid<pcl::PointXYZ> grid;
    const float leaf = static_cast<float>(config_.voxel_leaf_m);
    grid.setLeafSize(leaf, leaf, leaf);
    grid.setInputCloud(filtered_);
    grid.filter(*voxelized_);
    std::swap(filtered_, voxelized_);
  }
  binFiltered(ranges_m);
  return stats_;
}

const LidarDownsampleStats& LidarDownsampler::computeCloud(const float* xyz, size_t num_points,
                                                           float* ranges_m) {
  input_.resize(num_points);  // width num_points, height 1: the binning reads no layout
  for (size_t i = 0; i < num_points; ++i) {
    input_[i].x = xyz[3 * i];
    input_[i].y = xyz[3 * i + 1];
    input_[i].z = xyz[3 * i + 2];
  }
  input_.is_dense = false;  // NaN points (no return) are dropped before the voxel filter
  return compute(input_, ranges_m);
}

const LidarDownsampleStats& LidarDownsampler::computeXyz(const float* xyz, size_t num_points,
                                                         float* ranges_m) {
  stats_ = LidarDownsampleStats{};
  stats_.input_points = num_points;
  std::fill(ranges_m, ranges_m + config_.num_bins, static_cast<float>(config_.max_range_m));
  double r2;
  for (size_t i = 0; i < num_points; ++i) {
    const float x = xyz[3 * i], y = xyz[3 * i + 1], z = xyz[3 * i + 2];
    if (!accept(x, y, z, &r2)) continue;
    ++stats_.after_voxel;
    float& bin = ranges_m[binOf(x, y)];
    bin = std::min(bin, static_cast<float>(std::sqrt(r2)));
  }
  return stats_;
}

bool LidarDownsampler::accept(float x, float y, float z, double* r2) {
  if (!std::isfinite(x) || !std::isfinite(y) || !std::isfinite(z)) {
    ++stats_.non_finite;
    return false;
  }
  if (z < config_.z_min_m || z > config_.z_max_m) {
    ++stats_.out_of_band;
    return false;
  }
  *r2 = static_cast<double>(x) * x + static_cast<double>(y) * y;
  if (*r2 < config_.min_range_m * config_.min_range_m ||
      *r2 > config_.max_range_m * config_.max_range_m) {
    ++stats_.out_of_range;
    return false;
  }
  return true;
}

void LidarDownsampler::binFiltered(float* ranges_m) {
  std::fill(ranges_m, ranges_m + config_.num_bins, static_cast<float>(config_.max_range_m));
  stats_.after_voxel = filtered_->size();
  for (const auto& p : filtered_->points) {
    float& bin = ranges_m[binOf(p.x, p.y)];
    // in double, as computeXyz (accept's r2): the two paths give the same floats
    const double r2 = static_cast<double>(p.x) * p.x + static_cast<double>(p.y) * p.y;
    bin = std::min(bin, static_cast<float>(std::sqrt(r2)));
  }
}

void LidarDownsampler::normalize(const float* ranges_m, float* out) const {
  const float inv = static_cast<float>(1.0 / config_.max_range_m);
  for (int i = 0; i < config_.num_bins; ++i) {
    // std::clamp passes NaN through; a NaN range is no return, which reads max range (1).
    out[i] = std::isnan(ranges_m[i]) ? 1.0f : std::clamp(ranges_m[i] * inv, 0.0f, 1.0f);
  }
}

}  // namespace uav_fusion_nav
