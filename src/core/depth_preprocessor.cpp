#include "uav_fusion_nav/core/depth_preprocessor.h"

#include <opencv2/imgproc.hpp>

#include <cmath>
#include <cstring>
#include <stdexcept>
#include <string>

#include "uav_fusion_nav/core/config_error.h"

namespace uav_fusion_nav {

void DepthPreprocessorConfig::validate() const {
  requireInRange("depth.out_width", out_width, 8, 1024);
  requireInRange("depth.out_height", out_height, 8, 1024);
  requireInRange("depth.frames", frames, 1, 16);
  requireInRange("depth.max_range_m", max_range_m, 0.5, 100.0);
}

DepthPreprocessor::DepthPreprocessor(const DepthPreprocessorConfig& config) : config_(config) {
  config_.validate();
  ring_.resize(config_.frames);
  for (auto& m : ring_) m.create(config_.out_height, config_.out_width, CV_32FC1);
}

void DepthPreprocessor::push(const cv::Mat& depth) {
  if (depth.empty() || depth.channels() != 1 ||
      (depth.depth() != CV_32F && depth.depth() != CV_16U)) {
    throw std::invalid_argument(
        "depth image must be non-empty, single-channel 32FC1 (metres) or 16UC1 (millimetres); got " +
        std::to_string(depth.cols) + "x" + std::to_string(depth.rows) + " with " +
        std::to_string(depth.channels()) + " channel(s), cv depth " + std::to_string(depth.depth()));
  }
  // Invalid pixels -> max range, then normalise (INTER_AREA is linear, so normalising before the
  // resize is the same as after).
  const float max_m = static_cast<float>(config_.max_range_m), inv = 1.0f / max_m;
  normalised_.create(depth.rows, depth.cols, CV_32FC1);
  for (int v = 0; v < depth.rows; ++v) {
    float* out = normalised_.ptr<float>(v);
    if (depth.depth() == CV_32F) {
      const float* in = depth.ptr<float>(v);
      for (int u = 0; u < depth.cols; ++u) {
        const float d = in[u];
        out[u] = (std::isfinite(d) && d > 0.f && d <= max_m) ? d * inv : 1.0f;
      }
    } else {
      const uint16_t* in = depth.ptr<uint16_t>(v);
      for (int u = 0; u < depth.cols; ++u) {
        const float d = 0.001f * in[u];
        out[u] = (d > 0.f && d <= max_m) ? d * inv : 1.0f;
      }
    }
  }
  cv::Mat& slot = ring_[head_];
  if (depth.cols == config_.out_width && depth.rows == config_.out_height) {
    normalised_.copyTo(slot);
  } else {
    cv::resize(normalised_, slot, slot.size(), 0, 0, cv::INTER_AREA);
  }
  if (count_ == 0) {
    for (auto& m : ring_) {
      if (&m != &slot) slot.copyTo(m);
    }
  }
  head_ = (head_ + 1) % config_.frames;
  count_ = std::min(count_ + 1, config_.frames);
}

void DepthPreprocessor::stack(float* out) const {
  const size_t frame = static_cast<size_t>(config_.out_width) * config_.out_height;
  for (int i = 0; i < config_.frames; ++i) {
    const cv::Mat& m = ring_[(head_ + i) % config_.frames];  // head_ is the oldest
    std::memcpy(out + i * frame, m.ptr<float>(0), frame * sizeof(float));
  }
}

}  // namespace uav_fusion_nav
