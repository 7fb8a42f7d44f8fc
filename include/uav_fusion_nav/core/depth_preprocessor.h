// Depth image -> normalised 64 x 64 frames -> stack of the last four (oldest first).
//
// Used by the simulator's observation builder and by the depth_encoder nodelet, so training and
// deployment see the same pixels.
#pragma once

#include <opencv2/core.hpp>
#include <vector>

#include "uav_fusion_nav/core/config_fields.h"

namespace uav_fusion_nav {

struct DepthPreprocessorConfig {
  int out_width = 64;   //!< pixels
  int out_height = 64;  //!< pixels
  int frames = 4;       //!< frames in the stack
  double max_range_m =
      10.0;  //!< metres: invalid pixels (0, NaN, Inf, beyond) read this; 1.0 after normalising
  void validate() const;
};

/// How pushed frames become the stack's frames. Training pushes one frame per decision
/// (frame_spacing_s 0: the stack is the last `frames` pushed). A camera faster than the decisions
/// (30 Hz against 0.4 s) pushes every image with its stamp, and the stack holds the newest one and
/// those nearest frame_spacing_s, 2 x frame_spacing_s, ... before it: the spacing the model was
/// trained with (its manifest's decision_period_s).
struct DepthSpacingConfig {
  double frame_spacing_s = 0.0;  //!< seconds between the stack's frames; 0: each push is one frame
  double max_rate_hz = 100.0;    //!< Hz: the fastest stream whose history is kept whole
  void validate() const;
};
/// The stack's numeric fields, once (depth.KEY in the sim config; the manifest's depth shape).
inline constexpr NumberField<DepthPreprocessorConfig, int> kDepthIntFields[] = {
    {"out_width", &DepthPreprocessorConfig::out_width, 8, 1024, "px"},
    {"out_height", &DepthPreprocessorConfig::out_height, 8, 1024, "px"},
    {"frames", &DepthPreprocessorConfig::frames, 1, 16, "1"},
};
inline constexpr NumberField<DepthPreprocessorConfig> kDepthFields[] = {
    {"max_range_m", &DepthPreprocessorConfig::max_range_m, 0.5, 100.0, "m"},
};
/// The frame spacing's fields, once (the depth_encoder nodelet's private parameters).
inline constexpr NumberField<DepthSpacingConfig> kDepthSpacingFields[] = {
    {"frame_spacing_s", &DepthSpacingConfig::frame_spacing_s, 0.0, 10.0, "s"},
    {"max_rate_hz", &DepthSpacingConfig::max_rate_hz, 1.0, 1000.0, "Hz"},
};

class DepthPreprocessor {
 public:
  explicit DepthPreprocessor(const DepthPreprocessorConfig& config,
                             const DepthSpacingConfig& spacing = {});

  /// Adds a frame. `depth` is CV_32FC1 in metres or CV_16UC1 in millimetres (as a D435 publishes);
  /// anything else throws std::invalid_argument saying what was expected. Pixels that are 0, NaN,
  /// Inf or beyond max_range_m read max_range_m; the frame is resized with cv::INTER_AREA and
  /// normalised to [0, 1] by max_range_m. The first frame after reset() fills the whole stack.
  /// Without frame spacing only; with it, throws std::logic_error (a frame needs its stamp).
  void push(const cv::Mat& depth);
  /// Adds a frame taken at `stamp_s` (seconds). Without frame spacing the same as push(depth).
  /// With it, the frame joins the history (the oldest frame beyond the capacity is forgotten); a
  /// stamp equal to the newest replaces that frame (a republished image), an older one is refused
  /// (returns false, nothing changes). Until the history reaches back far enough, the stack's older
  /// frames are the oldest frame it has (as the first frame after reset() fills the stack).
  bool push(const cv::Mat& depth, double stamp_s);

  /// Writes the stack, oldest frame first, as frames x out_height x out_width floats (row-major).
  void stack(float* out) const;
  /// Newest frame only (out_height x out_width floats).
  const cv::Mat& newest() const {
    return spaced() ? hist_[(hist_head_ + hist_.size() - 1) % hist_.size()]
                    : ring_[(head_ + config_.frames - 1) % config_.frames];
  }
  void reset() {
    count_ = 0;
    hist_count_ = 0;
  }
  /// Frames of the stack that are frames of their own since reset(), saturating at `frames`:
  /// without spacing the frames pushed; with it, those whose time the history reaches (within half
  /// a spacing).
  int framesValid() const;
  const DepthSpacingConfig& spacing() const { return spacing_; }
  const DepthPreprocessorConfig& config() const { return config_; }
  size_t stackSize() const {
    return static_cast<size_t>(config_.frames) * config_.out_width * config_.out_height;
  }

 private:
  bool spaced() const { return spacing_.frame_spacing_s > 0.0; }
  void normaliseInto(const cv::Mat& depth, cv::Mat& slot);
  /// History slot of the frame nearest `t_s`.
  const cv::Mat& nearest(double t_s) const;

  DepthPreprocessorConfig config_;
  DepthSpacingConfig spacing_;
  std::vector<cv::Mat> hist_;       // with spacing: the history ring, normalised frames
  std::vector<double> hist_stamp_;  // seconds, per slot
  size_t hist_head_ = 0;            // slot the next frame goes to
  size_t hist_count_ = 0;           // frames in the history
  cv::Mat normalised_;              // input in [0, 1] (metres / max_range_m), invalid pixels 1
  std::vector<cv::Mat> ring_;       // out_height x out_width CV_32FC1, normalised
  int head_ = 0;                    // slot the next frame goes to
  int count_ = 0;
};

}  // namespace uav_fusion_nav
