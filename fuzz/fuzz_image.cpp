// libFuzzer target: bytes -> a sensor_msgs::Image -> validation::checkDepthImage and, when it
// passes, what depth_encoder does with a valid image: cv_bridge::toCvShare, then
// DepthPreprocessor::push and stack. A crash or a sanitizer report after the validator passed an
// image is a finding.
//
// Input (fuzz::Reader, little-endian): u8 flags (fuzz::Flags); a string encoding (<= 16 bytes);
// u32 height, width, step; the rest is data.
#include <cv_bridge/cv_bridge.h>
#include <sensor_msgs/Image.h>

#include <boost/make_shared.hpp>
#include <cstddef>
#include <cstdint>
#include <vector>

#include "fuzz_common.h"
#include "uav_fusion_nav/core/depth_preprocessor.h"
#include "uav_fusion_nav/ros/validation.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace uav_fusion_nav;
  fuzz::Reader in(data, size);
  auto msg = boost::make_shared<sensor_msgs::Image>();
  const uint8_t flags = in.u8();
  msg->header.frame_id = (flags & fuzz::kEmptyFrame) ? "" : "camera_depth_optical_frame";
  msg->header.stamp = (flags & fuzz::kZeroStamp) ? ros::Time() : ros::Time(1, 500);
  msg->is_bigendian = (flags & fuzz::kBigEndian) != 0;
  msg->encoding = in.str(16);
  msg->height = in.u32();
  msg->width = in.u32();
  msg->step = in.u32();
  msg->data = in.rest();
  fuzz::fitData(flags, static_cast<uint64_t>(msg->step) * msg->height, &msg->data);

  if (validation::checkDepthImage(*msg)) return 0;  // refused: fine

  static DepthPreprocessor stack{DepthPreprocessorConfig{}};
  static std::vector<float> out(stack.stackSize());
  const cv_bridge::CvImageConstPtr cv = cv_bridge::toCvShare(msg);
  stack.push(cv->image);
  stack.stack(out.data());
  return 0;
}
