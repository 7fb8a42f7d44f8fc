#include "uav_fusion_nav/core/depth_preprocessor.h"

#include <cmath>
#include <cstring>
#include <opencv2/imgproc.hpp>
#include <stdexcept>
#include <string>

#include "uav_fusion_nav/core/config_error.h"

namespace uav_fusion_nav {

void DepthPreprocessorConfig::validate() const {
  validateFields(kDepthIntFields, *this, "depth.");
  validateFields(kDepthFields, *this, "depth.");
}

void DepthSpacingConfig::validate() const { validateFields(kDepthSpacingFields, *this, ""); }

DepthPreprocessor::DepthPreprocessor(const DepthPreprocessorConfig& config,
                                     const DepthSpacingConfig& spacing)
    : config_(config), spacing_(spacing) {
  config_.validate();
  spacing_.validate();
  ring_.resize(config_.frames);
  for (auto& m : ring_) m.create(config_.out_height, config_.out_width, CV_32FC1);
  if (spaced()) {
    // The stack reaches (frames - 1) spacings back; keep one spacing more of the fastest stream.
    const size_t n = static_cast<size_t>(config_.frames) +
                     static_cast<size_t>(std::ceil(config_.frames * spacing_.frame_spacing_s *
                                                   spacing_.max_rate_hz));
    hist_.resize(n);
    hist_stamp_.assign(n, 0.0);
    for (auto& m : hist_) m.create(config_.out_height, config_.out_width, CV_32FC1);
  }
}

void DepthPreprocessor::push(const cv::Mat& depth) {
  if (spaced()) {
    throw std::logic_error("DepthPreprocessor::push: with frame spacing a frame needs its stamp");
  }
  cv::Mat& slot = ring_[head_];
  normaliseInto(depth, slot);
  if (count_ == 0) {
    for (auto& m : ring_) {
      if (&m != &slot) slot.copyTo(m);
    }
  }
  head_ = (head_ + 1) % config_.frames;
  count_ = std::min(count_ + 1, config_.frames);
}

bool DepthPreprocessor::push(const cv::Mat& depth, double stamp_s) {
  if (!spaced()) {
    push(depth);
    return true;
  }
  const size_t n = hist_.size();
  size_t slot = hist_head_;
  if (hist_count_ > 0) {
    const size_t newest = (hist_head_ + n - 1) % n;
    if (stamp_s < hist_stamp_[newest]) return false;
    if (stamp_s == hist_stamp_[newest]) slot = newest;
  }
  normaliseInto(depth, hist_[slot]);  // throws before anything changes on a bad image
  hist_stamp_[slot] = stamp_s;
  if (slot == hist_head_) {
    hist_head_ = (hist_head_ + 1) % n;
    hist_count_ = std::min(hist_count_ + 1, n);
  }
  return true;
}

const cv::Mat& DepthPreprocessor::nearest(double t_s) const {
  // Walk from the newest back while the frames come nearer (stamps increase along the ring).
  const size_t n = hist_.size();
  size_t best = (hist_head_ + n - 1) % n;
  for (size_t k = 1; k < hist_count_; ++k) {
    const size_t i = (hist_head_ + n - 1 - k) % n;
    if (std::abs(hist_stamp_[i] - t_s) > std::abs(hist_stamp_[best] - t_s)) break;
    best = i;
  }
  return hist_[best];
}

int DepthPreprocessor::framesValid() const {
  if (!spaced()) return count_;
  if (hist_count_ == 0) return 0;
  const size_t n = hist_.size();
  const double span =
      hist_stamp_[(hist_head_ + n - 1) % n] - hist_stamp_[(hist_head_ + n - hist_count_) % n];
  const int reached = 1 + static_cast<int>(std::floor(span / spacing_.frame_spacing_s + 0.5));
  return std::min(reached, config_.frames);
}

void DepthPreprocessor::normaliseInto(const cv::Mat& depth, cv::Mat& slot) {
  if (depth.empty() || depth.channels() != 1 ||
      (depth.depth() != CV_32F && depth.depth() != CV_16U)) {
    throw std::invalid_argument(
        "depth image must be non-empty, single-channel 32FC1 (metres) or 16UC1 (millimetres); "
        "got " +
        std::to_string(depth.cols) + "x" + std::to_string(depth.rows) + " with " +
        std::to_string(depth.channels()) + " channel(s), cv depth " +
        std::to_string(depth.depth()));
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
  if (depth.cols == config_.out_width && depth.rows == config_.out_height) {
    normalised_.copyTo(slot);
  } else {
    cv::resize(normalised_, slot, slot.size(), 0, 0, cv::INTER_AREA);
  }
}

void DepthPreprocessor::stack(float* out) const {
  const size_t frame = static_cast<size_t>(config_.out_width) * config_.out_height;
  if (spaced()) {
    if (hist_count_ == 0)
      throw std::logic_error("DepthPreprocessor::stack: no frame since reset()");
    const double newest = hist_stamp_[(hist_head_ + hist_.size() - 1) % hist_.size()];
    for (int i = 0; i < config_.frames; ++i) {  // oldest first
      const cv::Mat& m = nearest(newest - (config_.frames - 1 - i) * spacing_.frame_spacing_s);
      std::memcpy(out + i * frame, m.ptr<float>(0), frame * sizeof(float));
    }
    return;
  }
  for (int i = 0; i < config_.frames; ++i) {
    const cv::Mat& m = ring_[(head_ + i) % config_.frames];  // head_ is the oldest
    std::memcpy(out + i * frame, m.ptr<float>(0), frame * sizeof(float));
  }
}

}  // namespace uav_fusion_nav
