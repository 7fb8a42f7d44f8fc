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

}  // namespace
}  // namespace uav_fusion_nav
