#include "uav_fusion_nav/core/observation.h"

#include <algorithm>
#include <cmath>
#include <cstring>

#include "uav_fusion_nav/core/config_error.h"
#include "uav_fusion_nav/core/geometry.h"

namespace uav_fusion_nav {

void StateNormalization::validate() const {
  requireInRange("observation.distance_max_m", distance_max_m, 1.0, 10000.0);
  requireInRange("observation.v_max_mps", v_max_mps, 0.01, 50.0);
  requireInRange("observation.w_max_radps", w_max_radps, 0.01, 20.0);
}

void normalizeState(const StateNormalization& n, double d_m, double theta_diff_rad, double v_mps,
                    double w_radps, float* out) {
  auto unit = [](double x) { return static_cast<float>(std::clamp(x, 0.0, 1.0)); };
  out[0] = unit(d_m / n.distance_max_m);
  out[1] = unit(0.5 * (std::sin(theta_diff_rad) + 1.0));
  out[2] = unit(0.5 * (std::cos(theta_diff_rad) + 1.0));
  out[3] = unit(0.5 * (v_mps / n.v_max_mps + 1.0));
  out[4] = unit(0.5 * (w_radps / n.w_max_radps + 1.0));
}

void goalGeometry(double x_m, double y_m, double yaw_rad, double goal_x_m, double goal_y_m,
                  double* d_m, double* theta_diff_rad) {
  const double dx = goal_x_m - x_m, dy = goal_y_m - y_m;
  *d_m = std::hypot(dx, dy);
  *theta_diff_rad = wrapAngle(std::atan2(dy, dx) - yaw_rad);
}

ObservationBuilder::ObservationBuilder(const LidarDownsamplerConfig& lidar,
                                       const DepthPreprocessorConfig& depth,
                                       const StateNormalization& state)
    : lidar_(lidar), depth_(depth), state_norm_(state) {
  state_norm_.validate();
  bins_m_.resize(lidar.num_bins);
  bins_norm_.resize(lidar.num_bins);
}

void ObservationBuilder::setLidarXyz(const float* xyz, size_t num_points) {
  lidar_.computeXyz(xyz, num_points, bins_m_.data());
  lidar_.normalize(bins_m_.data(), bins_norm_.data());
  min_range_m_ = *std::min_element(bins_m_.begin(), bins_m_.end());
}

void ObservationBuilder::setState(double d_m, double theta_diff_rad, double v_mps, double w_radps) {
  normalizeState(state_norm_, d_m, theta_diff_rad, v_mps, w_radps, state_);
}

void ObservationBuilder::write(float* depth, float* lidar, float* state) const {
  if (depth) depth_.stack(depth);
  if (lidar) std::memcpy(lidar, bins_norm_.data(), bins_norm_.size() * sizeof(float));
  if (state) std::memcpy(state, state_, sizeof(state_));
}

}  // namespace uav_fusion_nav
