#include "uav_fusion_nav/core/observation.h"

#include <algorithm>
#include <cmath>
#include <cstring>

#include "uav_fusion_nav/core/config_error.h"
#include "uav_fusion_nav/core/geometry.h"

namespace uav_fusion_nav {

void GoalGuideConfig::validate() const {
  validateFields(kGoalGuideFields, *this, "observation.guide.");
}

bool GoalGuideConfig::operator==(const GoalGuideConfig& o) const {
  return enabled == o.enabled && fieldsEqual(kGoalGuideFields, *this, o);
}

void StateNormalization::validate() const {
  validateFields(kStateNormalizationFields, *this, "observation.");
  if (track_lags.size() > static_cast<size_t>(kMaxTrackLags)) {
    throw ConfigError(
        "observation.track_lags",
        std::to_string(track_lags.size()) + " lags; at most " + std::to_string(kMaxTrackLags));
  }
  for (size_t i = 0; i < track_lags.size(); ++i) {
    const int k = track_lags[i];
    if (k < 1 || k > kMaxTrackLag || (i > 0 && k <= track_lags[i - 1])) {
      throw ConfigError("observation.track_lags", "lag " + std::to_string(k) +
                                                      ": lags are decisions, increasing, in [1, " +
                                                      std::to_string(kMaxTrackLag) + "]");
    }
  }
  guide.validate();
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

StateVector::StateVector(const StateNormalization& norm)
    : norm_((norm.validate(), norm)),
      values_(norm.size(), 0.f),
      ring_(2 * (kMaxTrackLag + 1), 0.0) {}

void StateVector::set(double d_m, double theta_diff_rad, double v_mps, double w_radps, double x_m,
                      double y_m, double yaw_rad) {
  normalizeState(norm_, d_m, theta_diff_rad, v_mps, w_radps, values_.data());
  if (norm_.track_lags.empty()) return;
  constexpr int slots = kMaxTrackLag + 1;
  newest_ = count_ == 0 ? 0 : (newest_ + 1) % slots;
  count_ = std::min(count_ + 1, slots);
  ring_[2 * newest_] = x_m;
  ring_[2 * newest_ + 1] = y_m;
  const double c = std::cos(yaw_rad), s = std::sin(yaw_rad);
  float* out = values_.data() + kMotionStateSize;
  for (const int k : norm_.track_lags) {
    const int back = std::min(k, count_ - 1);  // before lag k: the episode's first position
    const int slot = (newest_ - back + slots) % slots;
    const double dx = ring_[2 * slot] - x_m, dy = ring_[2 * slot + 1] - y_m;
    const double scale = k * norm_.track_step_m;
    *out++ = static_cast<float>(std::clamp(0.5 * ((c * dx + s * dy) / scale + 1.0), 0.0, 1.0));
    *out++ = static_cast<float>(std::clamp(0.5 * ((-s * dx + c * dy) / scale + 1.0), 0.0, 1.0));
  }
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
    : lidar_(lidar), depth_(depth), history_(lidar.num_bins, lidar_frames), state_(state) {
  bins_m_.resize(lidar.num_bins);
  bins_norm_.resize(lidar.num_bins);
}

void ObservationBuilder::setLidarXyz(const float* xyz, size_t num_points) {
  lidar_.computeXyz(xyz, num_points, bins_m_.data());
  lidar_.normalize(bins_m_.data(), bins_norm_.data());
  history_.push(bins_norm_.data());
  min_range_m_ = *std::min_element(bins_m_.begin(), bins_m_.end());
}

void ObservationBuilder::write(float* depth, float* lidar, float* state) const {
  if (depth) depth_.stack(depth);
  if (lidar) history_.write(lidar);
  if (state) std::memcpy(state, state_.data(), state_.size() * sizeof(float));
}

}  // namespace uav_fusion_nav
