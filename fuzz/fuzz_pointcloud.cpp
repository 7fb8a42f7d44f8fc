// libFuzzer target: bytes -> a sensor_msgs::PointCloud2 -> validation::checkPointCloud and, when it
// passes, what the nodelets do with a valid cloud: conversions::cloudXyz moved by a transform
// (both), then LidarDownsampler::computeCloud (lidar_downsample). The
// validator must refuse every layout those readers cannot handle: a crash or a sanitizer report
// after it passed a cloud is a finding.
//
// Input (fuzz::Reader, little-endian): u8 flags (fuzz::Flags); u8 field count (mod 9); per field
// a string name (<= 12 bytes), u32 offset, u8 datatype, u32 count; u32 height, width, point_step,
// row_step; the rest is data.
#include <sensor_msgs/PointCloud2.h>

#include <cstddef>
#include <cstdint>
#include <vector>

#include "fuzz_common.h"
#include "uav_fusion_nav/core/lidar_downsampler.h"
#include "uav_fusion_nav/ros/conversions.h"
#include "uav_fusion_nav/ros/validation.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace uav_fusion_nav;
  fuzz::Reader in(data, size);
  sensor_msgs::PointCloud2 msg;
  const uint8_t flags = in.u8();
  msg.header.frame_id = (flags & fuzz::kEmptyFrame) ? "" : "velodyne";
  msg.header.stamp = (flags & fuzz::kZeroStamp) ? ros::Time() : ros::Time(1, 500);
  msg.is_bigendian = (flags & fuzz::kBigEndian) != 0;
  const int num_fields = in.u8() % 9;
  for (int i = 0; i < num_fields; ++i) {
    sensor_msgs::PointField f;
    f.name = in.str(12);
    f.offset = in.u32();
    f.datatype = in.u8();
    f.count = in.u32();
    msg.fields.push_back(f);
  }
  msg.height = in.u32();
  msg.width = in.u32();
  msg.point_step = in.u32();
  msg.row_step = in.u32();
  msg.data = in.rest();
  fuzz::fitData(flags, static_cast<uint64_t>(msg.row_step) * msg.height, &msg.data);

  if (validation::checkPointCloud(msg)) return 0;  // refused: fine

  // both nodelets: the points in the target frame
  geometry_msgs::Transform t;
  t.rotation.w = 1.0;
  t.translation.x = 1.0;
  std::vector<float> xyz;
  conversions::cloudXyz(msg, t, &xyz);
  // lidar_downsample
  static LidarDownsampler downsampler{LidarDownsamplerConfig{}};
  std::vector<float> ranges(downsampler.config().num_bins);
  downsampler.computeCloud(xyz.data(), xyz.size() / 3, ranges.data());
  return 0;
}
