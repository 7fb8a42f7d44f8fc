// libFuzzer target: bytes -> a sensor_msgs::PointCloud2 -> validation::checkPointCloud and, when it
// passes, what the nodelets do with a valid cloud: pcl::fromROSMsg into LidarDownsampler::compute
// (lidar_downsample), and tf2::doTransform plus conversions::cloudXyz (safety_filter). The
// validator must refuse every layout those readers cannot handle: a crash or a sanitizer report
// after it passed a cloud is a finding.
//
// Input (fuzz::Reader, little-endian): u8 flags (fuzz::Flags); u8 field count (mod 9); per field
// a string name (<= 12 bytes), u32 offset, u8 datatype, u32 count; u32 height, width, point_step,
// row_step; the rest is data.
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>
#include <pcl_conversions/pcl_conversions.h>
#include <sensor_msgs/PointCloud2.h>
#include <tf2_sensor_msgs/tf2_sensor_msgs.h>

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

  // lidar_downsample
  pcl::PointCloud<pcl::PointXYZ> cloud;
  pcl::fromROSMsg(msg, cloud);
  static LidarDownsampler downsampler{LidarDownsamplerConfig{}};
  std::vector<float> ranges(downsampler.config().num_bins);
  downsampler.compute(cloud, ranges.data());

  // safety_filter
  geometry_msgs::TransformStamped t;
  t.transform.rotation.w = 1.0;
  t.transform.translation.x = 1.0;
  sensor_msgs::PointCloud2 world;
  tf2::doTransform(msg, world, t);
  std::vector<float> xyz;
  conversions::cloudXyz(world, &xyz);
  return 0;
}
