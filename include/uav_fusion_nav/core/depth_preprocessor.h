// Depth image -> normalised 64 x 64 frames -> stack of the last four (oldest first).
//
// Used by the simulator's observation builder and by the depth_encoder nodelet, so training and
// deployment see the same pixels.
#pragma once

#include <opencv2/core.hpp>

#include <vector>

namespace uav_fusion_nav {

struct DepthPreprocessorConfig {
  int out_width = 64;          //!< pixels
  int out_height = 64;         //!< pixels
  int frames = 4;              //!< frames in the stack
  double max_range_m = 10.0;   //!< metres: invalid pixels (0, NaN, Inf, beyond) read this; 1.0 after normalising
  void validate() const;
};

class DepthPreprocessor {
 public:
  explicit DepthPreprocessor(const DepthPreprocessorConfig& config);

  /// Adds a frame. `depth` is CV_32FC1 in metres or CV_16UC1 in millimetres (as a D435 publishes);
  /// anything else throws std::invalid_argument saying what was expected. Pixels that are 0, NaN,
  /// Inf or beyond max_range_m read max_range_m; the frame is resized with cv::INTER_AREA and
  /// normalised to [0, 1] by max_range_m. The first frame after reset() fills the whole stack.
  void push(const cv::Mat& depth);

  /// Writes the stack, oldest frame first, as frames x out_height x out_width floats (row-major).
  void stack(float* out) const;
  /// Newest frame only (out_height x out_width floats).
  const cv::Mat& newest() const { return ring_[(head_ + config_.frames - 1) % config_.frames]; }
  void reset() { count_ = 0; }
  /// Frames pushed since reset(), saturating at `frames`.
  int framesValid() const { return count_; }
  const DepthPreprocessorConfig& config() const { return config_; }
  size_t stackSize() const {
    return static_cast<size_t>(config_.frames) * config_.out_width * config_.out_height;
  }

 private:
  DepthPreprocessorConfig config_;
  cv::Mat normalised_;         // input in [0, 1] (metres / max_range_m), invalid pixels 1
  std::vector<cv::Mat> ring_;  // out_height x out_width CV_32FC1, normalised
  int head_ = 0;               // slot the next frame goes to
  int count_ = 0;
};

}  // namespace uav_fusion_nav
