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

VelocityCommand actionToCommand(const StateNormalization& n, double a_v, double a_w) {
  return {std::clamp(a_v, -1.0, 1.0) * n.v_max_mps, std::clamp(a_w, -1.0, 1.0) * n.w_max_radps};
}

void commandToAction(const StateNormalization& n, const VelocityCommand& c, float* action) {
  action[0] = static_cast<float>(c.v_mps / n.v_max_mps);
  action[1] = static_cast<float>(c.w_radps / n.w_max_radps);
}

void goalGeometry(double x_m, double y_m, double yaw_rad, double goal_x_m, double goal_y_m,
                  double* d_m, double* theta_diff_rad) {
  const double dx = goal_x_m - x_m, dy = goal_y_m - y_m;
  *d_m = std::hypot(dx, dy);
  *theta_diff_rad = wrapAngle(std::atan2(dy, dx) - yaw_rad);
}

void validateLidarFrames(const std::string& field, int frames) {
  if (frames < 1 || frames > kMaxLidarFrames) {
    throw ConfigError(field, "value " + std::to_string(frames) +
                                 " is outside the allowed range [1, " +
                                 std::to_string(kMaxLidarFrames) + "] (scans in the observation)");
  }
}

LidarHistory::LidarHistory(int num_bins, int frames)
    : num_bins_(num_bins),
      frames_((validateLidarFrames("observation.lidar_frames", frames), frames)) {
  if (num_bins < 1) throw ConfigError("num_bins", "must be >= 1");
  ring_.assign(static_cast<size_t>(frames_) * num_bins_, 0.f);
}

void LidarHistory::push(const float* bins) {
  const size_t n = static_cast<size_t>(num_bins_) * sizeof(float);
  if (empty_) {  // the first scan stands in for the ones before it
    for (int k = 0; k < frames_; ++k) std::memcpy(ring_.data() + k * num_bins_, bins, n);
    newest_ = frames_ - 1;
    empty_ = false;
    return;
  }
  newest_ = (newest_ + 1) % frames_;
  std::memcpy(ring_.data() + newest_ * num_bins_, bins, n);
}

void LidarHistory::write(float* out) const {
  const size_t n = static_cast<size_t>(num_bins_) * sizeof(float);
  for (int k = 0; k < frames_; ++k) {  // slot newest_ + 1 is the oldest
    const int slot = (newest_ + 1 + k) % frames_;
    std::memcpy(out + k * num_bins_, ring_.data() + slot * num_bins_, n);
  }
}

ObservationBuilder::ObservationBuilder(const LidarDownsamplerConfig& lidar,
                                       const DepthPreprocessorConfig& depth,
                                       const StateNormalization& state, int lidar_frames)
    : lidar_(lidar), depth_(depth), state_norm_(state), history_(lidar.num_bins, lidar_frames) {
  state_norm_.validate();
  bins_m_.resize(lidar.num_bins);
  bins_norm_.resize(lidar.num_bins);
}

void ObservationBuilder::setLidarXyz(const float* xyz, size_t num_points) {
  lidar_.computeXyz(xyz, num_points, bins_m_.data());
  lidar_.normalize(bins_m_.data(), bins_norm_.data());
  history_.push(bins_norm_.data());
  min_range_m_ = *std::min_element(bins_m_.begin(), bins_m_.end());
}

void ObservationBuilder::setState(double d_m, double theta_diff_rad, double v_mps, double w_radps) {
  normalizeState(state_norm_, d_m, theta_diff_rad, v_mps, w_radps, state_);
}

void ObservationBuilder::write(float* depth, float* lidar, float* state) const {
  if (depth) depth_.stack(depth);
  if (lidar) history_.write(lidar);
  if (state) std::memcpy(state, state_, sizeof(state_));
}

}  // namespace uav_fusion_nav
