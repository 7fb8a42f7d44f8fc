#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <vector>

#include "uav_fusion_nav/core/config_error.h"
#include "uav_fusion_nav/core/depth_preprocessor.h"

namespace uav_fusion_nav {
namespace {

TEST(DepthPreprocessor, MetresAndMillimetresGiveTheSameFrame) {
  DepthPreprocessor a({}), b({});
  cv::Mat m(48, 80, CV_32FC1), mm(48, 80, CV_16UC1);
  for (int v = 0; v < 48; ++v) {
    for (int u = 0; u < 80; ++u) {
      const float d = 0.5f + 0.1f * ((u + v) % 50);
      m.at<float>(v, u) = d;
      mm.at<uint16_t>(v, u) = static_cast<uint16_t>(std::lround(d * 1000));
    }
  }
  a.push(m);
  b.push(mm);
  std::vector<float> sa(a.stackSize()), sb(b.stackSize());
  a.stack(sa.data());
  b.stack(sb.data());
  for (size_t i = 0; i < sa.size(); ++i) ASSERT_NEAR(sa[i], sb[i], 1e-5);
}

TEST(DepthPreprocessor, InvalidPixelsReadMaxRange) {
  DepthPreprocessorConfig c;
  c.out_width = c.out_height = 8;
  DepthPreprocessor p(c);
  cv::Mat m(8, 8, CV_32FC1, cv::Scalar(5.0f));
  m.at<float>(0, 0) = 0.f;
  m.at<float>(0, 1) = std::numeric_limits<float>::quiet_NaN();
  m.at<float>(0, 2) = std::numeric_limits<float>::infinity();
  m.at<float>(0, 3) = 25.f;  // beyond max_range
  p.push(m);
  std::vector<float> s(p.stackSize());
  p.stack(s.data());
  for (int i = 0; i < 4; ++i) EXPECT_FLOAT_EQ(s[i], 1.0f) << i;
  EXPECT_FLOAT_EQ(s[4], 0.5f);
  for (float x : s) EXPECT_TRUE(std::isfinite(x));
}

TEST(DepthPreprocessor, StackIsOldestFirstAndFirstFrameRepeats) {
  DepthPreprocessorConfig c;
  c.out_width = c.out_height = 8;
  DepthPreprocessor p(c);
  std::vector<float> s(p.stackSize());
  auto frameValue = [&](int i) { return s[i * 64]; };
  p.push(cv::Mat(8, 8, CV_32FC1, cv::Scalar(1.0f)));
  p.stack(s.data());
  for (int i = 0; i < 4; ++i) EXPECT_FLOAT_EQ(frameValue(i), 0.1f);
  EXPECT_EQ(p.framesValid(), 1);
  p.push(cv::Mat(8, 8, CV_32FC1, cv::Scalar(2.0f)));
  p.push(cv::Mat(8, 8, CV_32FC1, cv::Scalar(3.0f)));
  p.stack(s.data());
  EXPECT_FLOAT_EQ(frameValue(0), 0.1f);
  EXPECT_FLOAT_EQ(frameValue(1), 0.1f);
  EXPECT_FLOAT_EQ(frameValue(2), 0.2f);
  EXPECT_FLOAT_EQ(frameValue(3), 0.3f);
  p.push(cv::Mat(8, 8, CV_32FC1, cv::Scalar(4.0f)));
  p.push(cv::Mat(8, 8, CV_32FC1, cv::Scalar(5.0f)));
  p.stack(s.data());
  EXPECT_FLOAT_EQ(frameValue(0), 0.2f);
  EXPECT_FLOAT_EQ(frameValue(3), 0.5f);
  EXPECT_EQ(p.framesValid(), 4);
  p.reset();
  p.push(cv::Mat(8, 8, CV_32FC1, cv::Scalar(7.0f)));
  p.stack(s.data());
  for (int i = 0; i < 4; ++i) EXPECT_FLOAT_EQ(frameValue(i), 0.7f);
}

TEST(DepthPreprocessor, ResizeAveragesAreas) {
  DepthPreprocessorConfig c;
  c.out_width = c.out_height = 8;  // 16 x 16 -> 8 x 8: each output pixel averages a 2 x 2 block
  DepthPreprocessor p(c);
  cv::Mat m(16, 16, CV_32FC1);
  for (int v = 0; v < 16; ++v)
    for (int u = 0; u < 16; ++u) m.at<float>(v, u) = (u % 2) ? 2.0f : 4.0f;
  p.push(m);
  EXPECT_NEAR(p.newest().at<float>(3, 3), 0.3f, 1e-6);  // mean of 2 m and 4 m, over 10 m
}

TEST(DepthPreprocessor, WrongEncodingsAreRejectedClearly) {
  DepthPreprocessor p({});
  try {
    p.push(cv::Mat(10, 10, CV_8UC3));
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("32FC1"), std::string::npos);
  }
  EXPECT_THROW(p.push(cv::Mat()), std::invalid_argument);
  EXPECT_EQ(p.framesValid(), 0);
  DepthPreprocessorConfig c;
  c.frames = 0;
  EXPECT_THROW(DepthPreprocessor{c}, ConfigError);
}

/// Frame k: constant depth 0.1 + 0.15 k metres (within range up to k = 66), 8 x 8 pixels.
cv::Mat constantFrame(int k) { return cv::Mat(8, 8, CV_32FC1, cv::Scalar(0.1f + 0.15f * k)); }

/// The index k of each frame of the stack (each is constant), oldest first.
std::vector<int> stackFrames(const DepthPreprocessor& p) {
  std::vector<float> s(p.stackSize());
  p.stack(s.data());
  std::vector<int> out;
  for (int i = 0; i < p.config().frames; ++i) {
    out.push_back(static_cast<int>(std::lround((s[i * 64] * 10.0 - 0.1) / 0.15)));
  }
  return out;
}

DepthPreprocessorConfig small() {
  DepthPreprocessorConfig c;
  c.out_width = c.out_height = 8;
  return c;
}

TEST(DepthPreprocessor, SpacedStackTakesTheFramesOneDecisionApartFromA30HzStream) {
  DepthSpacingConfig spacing;
  spacing.frame_spacing_s = 0.4;
  DepthPreprocessor p(small(), spacing);
  // 30 Hz from t = 1 s: frame k at 1 + k / 30, depth k + 1 m.
  for (int k = 0; k <= 40; ++k) {
    ASSERT_TRUE(p.push(constantFrame(k), 1.0 + k / 30.0));
    if (k == 0) {  // the first frame fills the stack, as after reset() in training
      EXPECT_EQ(stackFrames(p), std::vector<int>(4, 0));
      EXPECT_EQ(p.framesValid(), 1);
    }
    if (k == 21) {  // 0.7 s: frames at 0.3 (9), 0.0 (0, the oldest, for -0.1 and -0.5)
      EXPECT_EQ(stackFrames(p), (std::vector<int>{0, 0, 9, 21}));
      EXPECT_EQ(p.framesValid(), 3);  // 0.7 s reaches 1.75 spacings: 2 back
    }
  }
  // Newest frame 40 (t = 1.333 s after the first): 12 frames (0.4 s) apart, oldest first.
  EXPECT_EQ(stackFrames(p), (std::vector<int>{4, 16, 28, 40}));
  EXPECT_EQ(p.framesValid(), 4);
  // A frame older than the newest is refused and changes nothing; the newest's stamp replaces it.
  EXPECT_FALSE(p.push(constantFrame(49), 1.0 + 39 / 30.0));
  EXPECT_EQ(stackFrames(p), (std::vector<int>{4, 16, 28, 40}));
  EXPECT_TRUE(p.push(constantFrame(50), 1.0 + 40 / 30.0));
  EXPECT_EQ(stackFrames(p), (std::vector<int>{4, 16, 28, 50}));
  p.reset();
  EXPECT_EQ(p.framesValid(), 0);
  ASSERT_TRUE(p.push(constantFrame(2), 0.5));  // an earlier stamp after reset() is a new start
  EXPECT_EQ(stackFrames(p), std::vector<int>(4, 2));
}

TEST(DepthPreprocessor, SpacedStackOfOneFramePerDecisionIsTheTrainingStack) {
  // The lockstep sim's stream (one image per 0.4 s decision) gives the stack of pushes alone.
  DepthSpacingConfig spacing;
  spacing.frame_spacing_s = 0.4;
  DepthPreprocessor timed(small(), spacing), plain(small());
  for (int k = 0; k < 9; ++k) {
    // Stamps as the sim makes them: sim time summed 0.1 s at a time, then ROS nanoseconds.
    double t = 1.0;
    for (int i = 0; i < 4 * k; ++i) t += 0.1;
    timed.push(constantFrame(k), std::round(t * 1e9) * 1e-9);
    plain.push(constantFrame(k));
    EXPECT_EQ(stackFrames(timed), stackFrames(plain)) << "decision " << k;
    EXPECT_EQ(timed.framesValid(), plain.framesValid()) << "decision " << k;
  }
}

TEST(DepthPreprocessor, SpacedStackForgetsBeyondItsHistoryAndNeedsStamps) {
  DepthSpacingConfig spacing;
  spacing.frame_spacing_s = 0.4;
  spacing.max_rate_hz = 10.0;  // history: 4 + 4 x 0.4 x 10 = 20 frames
  DepthPreprocessor p(small(), spacing);
  EXPECT_THROW(p.push(constantFrame(0)), std::logic_error);
  for (int k = 0; k <= 60; ++k) p.push(constantFrame(k), k / 30.0);
  // 30 Hz is faster than the history holds: the oldest kept frame (41) stands in for 0.8 and 1.2 s.
  EXPECT_EQ(stackFrames(p), (std::vector<int>{41, 41, 48, 60}));
  spacing.frame_spacing_s = -0.1;
  EXPECT_THROW(DepthPreprocessor(small(), spacing), ConfigError);
}

}  // namespace
}  // namespace uav_fusion_nav
