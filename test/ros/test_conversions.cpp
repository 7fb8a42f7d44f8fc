// The ROS side's units without a roscore: the message validators (each defect is named, each
// message the stack itself publishes passes), the drop counter, the input guard's catch-all and the
// time-jump detector.
#include <gtest/gtest.h>
#include <sensor_msgs/image_encodings.h>
#include <sensor_msgs/point_cloud2_iterator.h>

#include <cmath>
#include <cstring>
#include <functional>
#include <limits>
#include <stdexcept>
#include <string>
#include <vector>

#include "uav_fusion_nav/ros/conversions.h"
#include "uav_fusion_nav/ros/input_guard.h"
#include "uav_fusion_nav/ros/validation.h"

namespace uav_fusion_nav {
namespace {

namespace v = validation;
using sensor_msgs::PointField;

constexpr double kNan = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();
const ros::Time kStamp(12.5);

/// Expects `r` to be a defect of `cause` whose detail contains `needle`.
void expectDefect(const v::Result& r, const std::string& cause, const std::string& needle) {
  ASSERT_TRUE(r.has_value()) << "accepted; expected a '" << cause << "' defect";
  EXPECT_EQ(r->cause, cause) << r->detail;
  EXPECT_NE(r->detail.find(needle), std::string::npos)
      << "'" << r->detail << "' does not mention '" << needle << "'";
}

void expectValid(const v::Result& r) { EXPECT_FALSE(r.has_value()) << r->detail; }

/// A cloud as the sim publishes it (x y z intensity float32, ring uint16), one NaN point.
sensor_msgs::PointCloud2 simCloud() {
  std::vector<LidarPoint> pts(4);
  for (size_t i = 0; i < pts.size(); ++i) {
    pts[i].x = 1.0f + i;
    pts[i].y = 0.5f;
    pts[i].z = 0.1f;
  }
  pts[2].x = std::numeric_limits<float>::quiet_NaN();  // no return: normal sensor data
  sensor_msgs::PointCloud2 c;
  conversions::toPointCloud2(pts, "velodyne", kStamp, &c);
  return c;
}

/// A cloud with the given fields (name, offset, datatype, count) and point_step, 3 points.
sensor_msgs::PointCloud2 cloudWith(const std::vector<PointField>& fields, uint32_t point_step) {
  sensor_msgs::PointCloud2 c;
  c.header.frame_id = "velodyne";
  c.header.stamp = kStamp;
  c.height = 1;
  c.width = 3;
  c.fields = fields;
  c.point_step = point_step;
  c.row_step = point_step * c.width;
  c.data.assign(c.row_step, 0);
  return c;
}

PointField field(const std::string& name, uint32_t offset, uint8_t type = PointField::FLOAT32,
                 uint32_t count = 1) {
  PointField f;
  f.name = name;
  f.offset = offset;
  f.datatype = type;
  f.count = count;
  return f;
}

TEST(ValidateCloud, CloudsOfTheSimAndOfOtherValidLayoutsPass) {
  expectValid(v::checkPointCloud(simCloud()));
  // Padding between points, fields in another order, several rows.
  auto c = cloudWith(
      {field("z", 8), field("y", 4), field("x", 0), field("t", 12, PointField::FLOAT64)}, 24);
  expectValid(v::checkPointCloud(c));
  c.height = 2;
  c.data.assign(c.row_step * 2, 0);
  expectValid(v::checkPointCloud(c));
  auto empty = simCloud();
  sensor_msgs::PointCloud2Modifier(empty).resize(0);
  empty.width = 0;
  empty.row_step = 0;
  expectValid(v::checkPointCloud(empty));
}

TEST(ValidateCloud, EachDefectIsNamed) {
  const std::vector<PointField> xyz = {field("x", 0), field("y", 4), field("z", 8)};
  struct Case {
    const char* what;
    std::function<void(sensor_msgs::PointCloud2&)> mutate;
    const char* cause;
    const char* needle;
  };
  const std::vector<Case> cases = {
      {"no z (x, y, intensity)",
       [](auto& c) {
         c.fields = {field("x", 0), field("y", 4), field("intensity", 8)};
       },
       v::kMissingField, "'z'"},
      {"x twice", [](auto& c) { c.fields.push_back(field("x", 8)); }, v::kDuplicateField, "'x'"},
      {"float64 x", [](auto& c) { c.fields[0].datatype = PointField::FLOAT64; }, v::kFieldType,
       "FLOAT64"},
      {"count 3", [](auto& c) { c.fields[1].count = 3; }, v::kFieldType, "count 3"},
      {"z beyond point_step", [](auto& c) { c.fields[2].offset = 10; }, v::kLayout, "point_step"},
      {"extra field beyond point_step", [](auto& c) { c.fields.push_back(field("intensity", 12)); },
       v::kLayout, "'intensity'"},
      {"unknown datatype", [](auto& c) { c.fields.push_back(field("ring", 0, 42)); }, v::kFieldType,
       "datatype 42"},
      {"point_step 0", [](auto& c) { c.point_step = 0; }, v::kLayout, "point_step is 0"},
      {"row_step short", [](auto& c) { c.row_step = 20; }, v::kLayout, "row_step 20"},
      {"row padding",
       [](auto& c) {
         c.row_step = 40;
         c.data.resize(40);
       },
       v::kLayout, "row_step 40"},
      {"data truncated", [](auto& c) { c.data.resize(20); }, v::kSize, "20 bytes"},
      {"data too long", [](auto& c) { c.data.resize(100); }, v::kSize, "100 bytes"},
      {"big-endian", [](auto& c) { c.is_bigendian = true; }, v::kBigEndian, "big-endian"},
      {"empty frame", [](auto& c) { c.header.frame_id.clear(); }, v::kFrame, "frame_id"},
      {"zero stamp", [](auto& c) { c.header.stamp = ros::Time(); }, v::kStamp, "stamp"},
  };
  for (const auto& k : cases) {
    SCOPED_TRACE(k.what);
    auto c = cloudWith(xyz, 12);
    k.mutate(c);
    expectDefect(v::checkPointCloud(c), k.cause, k.needle);
  }
}

TEST(ValidateCloud, WhatPassesCanBeTransformedAndRead) {
  // The nodelets' path: cloudXyz moved by the transform tf gives. Without the validator, a cloud
  // without z would be read at offset 0 for z (the bug this guards against: tf2::doTransform
  // threw out of the callback).
  geometry_msgs::Transform t;
  t.rotation.w = 1.0;
  t.translation.z = 1.5;
  auto no_z = cloudWith({field("x", 0), field("y", 4), field("intensity", 8)}, 12);
  ASSERT_TRUE(v::checkPointCloud(no_z).has_value());
  std::vector<float> plain, moved;
  for (auto c : {simCloud(), cloudWith({field("z", 8), field("y", 4), field("x", 0)}, 16)}) {
    ASSERT_FALSE(v::checkPointCloud(c).has_value());
    conversions::cloudXyz(c, &plain);
    conversions::cloudXyz(c, t, &moved);
    ASSERT_EQ(moved.size(), 3u * c.width * c.height);
    for (size_t i = 0; i < moved.size(); i += 3) {
      if (std::isnan(plain[i] + plain[i + 1] + plain[i + 2])) {  // no return stays no return
        EXPECT_TRUE(std::isnan(moved[i] + moved[i + 1] + moved[i + 2])) << i / 3;
        continue;
      }
      EXPECT_FLOAT_EQ(moved[i], plain[i]) << i / 3;
      EXPECT_FLOAT_EQ(moved[i + 1], plain[i + 1]) << i / 3;
      EXPECT_FLOAT_EQ(moved[i + 2], plain[i + 2] + 1.5f) << i / 3;
    }
  }
}

TEST(CloudXyz, TheSimsCloudMovedByItsMountIsTheSimulatorsPoints) {
  // The sim node publishes its LiDAR points and the mount's tf; the lidar_downsample nodelet moves
  // them to base_link: the floats the simulator bins in-process, bit for bit, for any mount yaw
  // (the ROS path then flies the in-process episodes exactly: trainer/tests/test_harness.py).
  std::vector<LidarPoint> pts;
  std::vector<float> raw;
  for (int i = 0; i < 300; ++i) {
    const float a = 0.021f * i, d = 0.3f + 0.031f * i;
    pts.push_back({d * std::cos(a), d * std::sin(a), 0.002f * i - 0.3f, 100.f, 0});
    raw.insert(raw.end(), {pts.back().x, pts.back().y, pts.back().z});
  }
  sensor_msgs::PointCloud2 msg;
  conversions::toPointCloud2(pts, "lidar", ros::Time(1, 0), &msg);
  for (const SensorMount m :
       {SensorMount{0.0, 0.0, 0.1, 0.0}, SensorMount{0.12, -0.05, 0.1, 0.7}}) {
    SCOPED_TRACE(m.yaw_rad);
    const auto t = conversions::mountTransform(m, "base_link", "lidar", false, ros::Time(1, 0));
    std::vector<float> got, want(raw.size());
    conversions::cloudXyz(msg, t.transform, &got);
    PointTransform::fromMount(m).apply(raw.data(), pts.size(), want.data());
    ASSERT_EQ(got.size(), want.size());
    EXPECT_EQ(std::memcmp(got.data(), want.data(), got.size() * sizeof(float)), 0);
  }
}

TEST(CloudXyz, ReadsEachFieldAtItsOwnOffset) {
  // Regression (fuzz_pointcloud): the safety filter read y and z as the 4 and 8 bytes after x
  // (it[1], it[2] of an "x" iterator): wrong points when the fields were in another order, and a
  // heap-buffer-overflow past the last point when x was not first.
  std::vector<float> xyz;
  conversions::cloudXyz(simCloud(), &xyz);
  ASSERT_EQ(xyz.size(), 12u);
  EXPECT_FLOAT_EQ(xyz[3], 2.0f);
  EXPECT_FLOAT_EQ(xyz[4], 0.5f);
  EXPECT_FLOAT_EQ(xyz[5], 0.1f);
  EXPECT_TRUE(std::isnan(xyz[6]));  // no return: kept, the core skips it
  // z y x at 0 4 8 and, packed (point_step 13), x at 9: off 4-byte alignment.
  for (uint32_t step : {12u, 13u}) {
    SCOPED_TRACE(step);
    auto c = cloudWith({field("z", 0), field("y", 4), field("x", step - 4)}, step);
    ASSERT_FALSE(v::checkPointCloud(c).has_value());
    for (uint32_t i = 0; i < c.width; ++i) {
      const float p[3] = {10.0f + i, 20.0f + i, 30.0f + i};  // x y z
      std::memcpy(&c.data[i * step + step - 4], &p[0], 4);
      std::memcpy(&c.data[i * step + 4], &p[1], 4);
      std::memcpy(&c.data[i * step + 0], &p[2], 4);
    }
    conversions::cloudXyz(c, &xyz);
    ASSERT_EQ(xyz.size(), 9u);
    for (uint32_t i = 0; i < c.width; ++i) {
      EXPECT_FLOAT_EQ(xyz[3 * i + 0], 10.0f + i);
      EXPECT_FLOAT_EQ(xyz[3 * i + 1], 20.0f + i);
      EXPECT_FLOAT_EQ(xyz[3 * i + 2], 30.0f + i);
    }
  }
  // Regression (fuzz_pointcloud: a 10 s time-out in pcl::fromROSMsg): 2e9 rows of no points
  // passed the validator, and the readers walk every row. Refused; one empty row still passes.
  auto empty = cloudWith({field("x", 0), field("y", 4), field("z", 8)}, 12);
  empty.width = 0;
  empty.height = 2000000000u;
  empty.row_step = 0;
  empty.data.clear();
  expectDefect(v::checkPointCloud(empty), v::kSize, "height 2000000000");
  empty.height = 1;
  ASSERT_FALSE(v::checkPointCloud(empty).has_value());
  conversions::cloudXyz(empty, &xyz);
  EXPECT_TRUE(xyz.empty());
}

TEST(ValidateCloud, RowPaddingIsRefusedSinceTheIteratorsIgnoreRowStep) {
  // Regression (fuzz_pointcloud): row_step > width x point_step passed, but PointCloud2Iterator
  // walks all of data point_step at a time. Padding that is a multiple of point_step reads as
  // extra points (below); any other padding never meets the end and reads past the buffer (the
  // heap-buffer-overflow the fuzzer found in tf2::doTransform).
  auto c = cloudWith({field("x", 0), field("y", 4), field("z", 8)}, 12);
  c.height = 2;
  c.row_step = 12 * 3 + 12;
  c.data.assign(c.row_step * c.height, 0);
  size_t n = 0;
  for (sensor_msgs::PointCloud2ConstIterator<float> it(c, "x"); it != it.end(); ++it) ++n;
  EXPECT_EQ(n, 8u) << "the iterator reads the padding as points";
  expectDefect(v::checkPointCloud(c), v::kLayout, "packed rows");
  c.row_step = 12 * 3 + 4;  // would overrun: refused before any reader sees it
  c.data.assign(c.row_step * c.height, 0);
  expectDefect(v::checkPointCloud(c), v::kLayout, "row_step 40");
}

sensor_msgs::Image simImage() {
  std::vector<float> depth(6 * 4, 3.0f);
  depth[0] = std::numeric_limits<float>::quiet_NaN();  // no return
  depth[1] = 0.0f;                                     // no return
  sensor_msgs::Image m;
  conversions::toDepthImage(depth, 6, 4, "camera_depth_optical_frame", kStamp, &m);
  return m;
}

TEST(ValidateDepthImage, ImagesOfTheSimMillimetresAndPaddedRowsPass) {
  expectValid(v::checkDepthImage(simImage()));
  auto mm = simImage();
  mm.encoding = sensor_msgs::image_encodings::TYPE_16UC1;
  mm.step = 6 * 2;
  mm.data.resize(mm.step * mm.height);
  expectValid(v::checkDepthImage(mm));
  auto padded = simImage();
  padded.step = 6 * 4 + 8;
  padded.data.resize(padded.step * padded.height);
  expectValid(v::checkDepthImage(padded));
}

TEST(ValidateDepthImage, EachDefectIsNamed) {
  struct Case {
    const char* what;
    std::function<void(sensor_msgs::Image&)> mutate;
    const char* cause;
    const char* needle;
  };
  const std::vector<Case> cases = {
      {"rgb8", [](auto& m) { m.encoding = "rgb8"; }, v::kEncoding, "'rgb8'"},
      {"64FC1", [](auto& m) { m.encoding = "64FC1"; }, v::kEncoding, "32FC1"},
      {"step short", [](auto& m) { m.step = 20; }, v::kLayout, "step 20"},
      {"step not a multiple", [](auto& m) { m.step = 26; }, v::kLayout, "step 26"},
      {"data truncated", [](auto& m) { m.data.resize(50); }, v::kSize, "50 bytes"},
      {"zero width", [](auto& m) { m.width = 0; }, v::kSize, "zero size"},
      {"zero height",
       [](auto& m) {
         m.height = 0;
         m.data.clear();
       },
       v::kSize, "zero size"},
      {"big-endian", [](auto& m) { m.is_bigendian = true; }, v::kBigEndian, "big-endian"},
      {"empty frame", [](auto& m) { m.header.frame_id.clear(); }, v::kFrame, "frame_id"},
      {"zero stamp", [](auto& m) { m.header.stamp = ros::Time(); }, v::kStamp, "stamp"},
  };
  for (const auto& k : cases) {
    SCOPED_TRACE(k.what);
    auto m = simImage();
    k.mutate(m);
    expectDefect(v::checkDepthImage(m), k.cause, k.needle);
  }
}

nav_msgs::Odometry simOdom() {
  UavState s;
  s.x_m = 2.0;
  s.y_m = -1.0;
  s.yaw_rad = 0.7;
  s.v_mps = 0.5;
  s.w_radps = -0.2;
  return conversions::odometry(s, 1.5, "odom", "base_link", kStamp);
}

TEST(ValidateOdometry, OdometryOfTheSimPasses) {
  expectValid(v::checkOdometry(simOdom(), "odom"));
  expectValid(v::checkOdometry(simOdom(), ""));
  auto o = simOdom();
  o.pose.pose.orientation.w *= 1.0 + 0.5 * v::kQuaternionTolerance;  // within tolerance
  expectValid(v::checkOdometry(o, "odom"));
}

TEST(ValidateOdometry, EachDefectIsNamed) {
  struct Case {
    const char* what;
    std::function<void(nav_msgs::Odometry&)> mutate;
    const char* cause;
    const char* needle;
  };
  const std::vector<Case> cases = {
      {"NaN x", [](auto& o) { o.pose.pose.position.x = kNan; }, v::kNonFinite, "position.x"},
      {"Inf orientation", [](auto& o) { o.pose.pose.orientation.z = kInf; }, v::kNonFinite,
       "orientation.z"},
      {"NaN v", [](auto& o) { o.twist.twist.linear.x = kNan; }, v::kNonFinite, "linear.x"},
      {"Inf w", [](auto& o) { o.twist.twist.angular.z = -kInf; }, v::kNonFinite, "angular.z"},
      {"quaternion norm 0.5",
       [](auto& o) {
         auto& q = o.pose.pose.orientation;
         q.x = q.y = 0;
         q.z = 0.3;
         q.w = 0.4;
       },
       v::kQuaternion, "norm 0.5"},
      {"zero quaternion", [](auto& o) { o.pose.pose.orientation = geometry_msgs::Quaternion(); },
       v::kQuaternion, "norm 0"},
      {"norm 1.002",
       [](auto& o) { o.pose.pose.orientation.w *= 1.0 + 3 * v::kQuaternionTolerance; },
       v::kQuaternion, "unit quaternion"},
      {"frame map", [](auto& o) { o.header.frame_id = "map"; }, v::kFrame, "'map'"},
      {"empty frame", [](auto& o) { o.header.frame_id.clear(); }, v::kFrame, "frame_id"},
      {"zero stamp", [](auto& o) { o.header.stamp = ros::Time(); }, v::kStamp, "stamp"},
  };
  for (const auto& k : cases) {
    SCOPED_TRACE(k.what);
    auto o = simOdom();
    k.mutate(o);
    expectDefect(v::checkOdometry(o, "odom"), k.cause, k.needle);
  }
}

TEST(ValidateGoal, FiniteGoalsPassNonFiniteOrFramelessOnesDoNot) {
  Episode e;
  e.goal_x_m = 8.0;
  e.goal_y_m = 3.0;
  auto g = conversions::goalPose(e, 1.5, "odom", kStamp);
  expectValid(v::checkGoal(g));
  g.pose.orientation = geometry_msgs::Quaternion();  // unused: `rostopic pub` sends zeros
  g.header.stamp = ros::Time();                      // zero stamp: tf's latest
  expectValid(v::checkGoal(g));
  g.pose.position.y = kNan;
  expectDefect(v::checkGoal(g), v::kNonFinite, "position.y");
  g.pose.position.y = 3.0;
  g.pose.orientation.w = kInf;
  expectDefect(v::checkGoal(g), v::kNonFinite, "orientation.w");
  g.pose.orientation.w = 1.0;
  g.header.frame_id.clear();
  expectDefect(v::checkGoal(g), v::kFrame, "frame_id");
}

sensor_msgs::LaserScan scan(int n) {
  sensor_msgs::LaserScan s;
  s.header.frame_id = "base_link";
  s.header.stamp = kStamp;
  s.angle_increment = static_cast<float>(2 * M_PI / n);
  s.angle_min = static_cast<float>(-M_PI) + 0.5f * s.angle_increment;
  s.angle_max = s.angle_min + s.angle_increment * (n - 1);
  s.range_min = 0.1f;
  s.range_max = 10.0f;
  s.ranges.assign(n, 10.0f);
  return s;
}

TEST(ValidateScan, EachDefectIsNamed) {
  expectValid(v::checkScan(scan(128), 128, -M_PI));
  expectDefect(v::checkScan(scan(64), 128, -M_PI), v::kSize, "64 ranges; expected 128");
  auto s = scan(128);
  s.ranges[7] = std::numeric_limits<float>::quiet_NaN();
  expectDefect(v::checkScan(s, 128, -M_PI), v::kNonFinite, "range 7");
  s.ranges[7] = std::numeric_limits<float>::infinity();
  expectDefect(v::checkScan(s, 128, -M_PI), v::kNonFinite, "range 7");
  s.ranges[7] = -1.0f;
  expectDefect(v::checkScan(s, 128, -M_PI), v::kValue, "range 7");
  s = scan(128);
  s.range_max = std::numeric_limits<float>::quiet_NaN();
  expectDefect(v::checkScan(s, 128, -M_PI), v::kNonFinite, "range_max");
  s.range_max = 0.0f;
  expectDefect(v::checkScan(s, 128, -M_PI), v::kValue, "range_max");
  s = scan(128);
  s.header.frame_id.clear();
  expectDefect(v::checkScan(s, 128, -M_PI), v::kFrame, "frame_id");
  s = scan(128);
  s.header.stamp = ros::Time();
  expectDefect(v::checkScan(s, 128, -M_PI), v::kStamp, "stamp");
  // the layout: 128 beams over 360 deg, bin 0 from -pi (the first beam half a bin later)
  s = scan(128);
  s.angle_min = 0.5f * s.angle_increment;  // bin 0 from 0 rad: every range in another bin
  expectDefect(v::checkScan(s, 128, -M_PI), v::kLayout, "angle_min 0.024544");
  expectValid(v::checkScan(s, 128, 0.0));  // where the decider's layout starts at 0 rad
  s = scan(128);
  s.angle_increment *= 0.5f;  // 128 beams over 180 deg
  expectDefect(v::checkScan(s, 128, -M_PI), v::kLayout, "angle_increment 0.024544");
  s = scan(128);
  s.angle_min = s.angle_max = s.angle_increment = 0.0f;  // no layout at all (a bare LaserScan)
  expectDefect(v::checkScan(s, 128, -M_PI), v::kLayout, "expected -3.117049, 0.049087");
}

TEST(ValidateDepthFeatures, EachDefectIsNamed) {
  DepthFeatures f;
  f.header.stamp = kStamp;  // no frame: not used
  f.model_id = "m1";
  f.features.assign(128, 0.1f);
  expectValid(v::checkDepthFeatures(f, "m1", 128));
  expectDefect(v::checkDepthFeatures(f, "m2", 128), v::kModel, "'m1'; expected 'm2'");
  expectDefect(v::checkDepthFeatures(f, "m1", 64), v::kSize, "128 features; expected 64");
  f.features[5] = std::numeric_limits<float>::quiet_NaN();
  expectDefect(v::checkDepthFeatures(f, "m1", 128), v::kNonFinite, "feature 5");
  f.features[5] = 0.0f;
  f.header.stamp = ros::Time();
  expectDefect(v::checkDepthFeatures(f, "m1", 128), v::kStamp, "stamp");
}

TEST(ValidateTwist, AnyNonFiniteComponentIsNamed) {
  geometry_msgs::Twist t;
  t.linear.x = 0.8;
  t.angular.z = -0.3;
  expectValid(v::checkTwist(t));
  t.linear.y = kNan;
  expectDefect(v::checkTwist(t), v::kNonFinite, "linear.y");
  t.linear.y = 0;
  t.angular.z = kInf;
  expectDefect(v::checkTwist(t), v::kNonFinite, "angular.z");
}

TEST(ValidateEpisode, UnknownOutcomeAndZeroStampAreNamed) {
  EpisodeStatus e;
  e.header.stamp = kStamp;
  e.outcome = EpisodeStatus::COLLISION;
  expectValid(v::checkEpisode(e));
  e.outcome = 9;
  expectDefect(v::checkEpisode(e), v::kValue, "outcome 9");
  e.outcome = EpisodeStatus::RUNNING;
  e.header.stamp = ros::Time();
  expectDefect(v::checkEpisode(e), v::kStamp, "stamp");
}

TEST(DropCounter, CountsPerTopicAndCause) {
  DropCounter d;
  d.add("/uav/odom", "non_finite");
  d.add("/uav/odom", "non_finite");
  d.add("/uav/odom", "quaternion");
  d.add("/uav/goal", "frame");
  EXPECT_EQ(d.count("/uav/odom", "non_finite"), 2u);
  EXPECT_EQ(d.count("/uav/odom", "quaternion"), 1u);
  EXPECT_EQ(d.count("/uav/odom", "frame"), 0u);
  EXPECT_EQ(d.count("/uav/scan_128", "size"), 0u);
  EXPECT_EQ(d.total("/uav/odom"), 3u);
  EXPECT_EQ(d.total("/uav/goal"), 1u);
  const auto s = d.snapshot();
  ASSERT_EQ(s.size(), 2u);
  EXPECT_EQ(s.at("/uav/odom").at("non_finite"), 2u);
}

TEST(InputGuard, CatchesWhatACallbackThrowsAndCountsIt) {
  InputGuard g("test");
  bool after = false;
  g.run("/uav/velodyne_points", [] { throw std::runtime_error("Field z does not exist"); });
  g.run("/uav/velodyne_points", [] { throw 42; });
  g.run("/uav/odom", [&] { after = true; });
  EXPECT_TRUE(after);
  EXPECT_EQ(g.drops().count("/uav/velodyne_points", v::kException), 2u);
  EXPECT_EQ(g.drops().total("/uav/odom"), 0u);
  // Rejections are counted every time, even when the log line is throttled.
  for (int i = 0; i < 5; ++i) g.reject("/uav/odom", {v::kNonFinite, "pose position.x is nan"});
  g.reject("/uav/odom", {v::kNoTransform, "no tf"}, false);
  EXPECT_EQ(g.drops().count("/uav/odom", v::kNonFinite), 5u);
  EXPECT_EQ(g.drops().count("/uav/odom", v::kNoTransform), 1u);
}

TEST(TimeJumpDetector, ReportsOnlyJumpsBackLargerThanItsThreshold) {
  TimeJumpDetector d(1.0);
  double back = 0;
  EXPECT_FALSE(d.jumpedBack(ros::Time(100.0), &back));
  EXPECT_FALSE(d.jumpedBack(ros::Time(100.4), &back));
  EXPECT_FALSE(d.jumpedBack(ros::Time(99.6), &back));  // reordering: 0.8 s back
  EXPECT_TRUE(d.jumpedBack(ros::Time(10.0), &back));   // a looping bag
  EXPECT_NEAR(back, 90.4, 1e-9);
  EXPECT_FALSE(d.jumpedBack(ros::Time(10.1), &back));  // the new timeline goes on
  EXPECT_FALSE(d.jumpedBack(ros::Time(9.5), &back));
}

TEST(TimeJumpDetector, AClockBehindTheStampsIsLagNotTimeGoneBack) {
  ros::Time::init();
  TimeJumpDetector d(1.0);
  // under use_sim_time, before this process's first /clock: the clock reads zero while messages
  // already carry the sim's stamps (their connections came up first)
  ros::Time::setNow(ros::Time());
  EXPECT_TRUE(d.now().isZero());  // nothing seen yet
  EXPECT_FALSE(d.clockWentBack(ros::Time::now()));
  EXPECT_FALSE(d.jumpedBack(ros::Time(1.8)));
  EXPECT_EQ(d.now(), ros::Time(1.8));  // the newest stamp stands in for the clock
  EXPECT_FALSE(isStale(d.now(), ros::Time(1.8), 1.0));
  // the clock lags the sensors by seconds of lockstep sim time (its connection batches)
  ros::Time::setNow(ros::Time(2.2));
  EXPECT_FALSE(d.clockWentBack(ros::Time::now()));
  EXPECT_FALSE(d.jumpedBack(ros::Time(9.4)));
  EXPECT_FALSE(d.clockWentBack(ros::Time::now()));  // 7.2 s behind the stamps, still not back
  EXPECT_EQ(d.now(), ros::Time(9.4));
  EXPECT_FALSE(isStale(d.now(), ros::Time(9.4), 1.0));
  ros::Time::setNow(ros::Time(12.0));  // a clock ahead of the stamps is the time
  EXPECT_FALSE(d.clockWentBack(ros::Time::now()));
  EXPECT_EQ(d.now(), ros::Time(12.0));
  EXPECT_TRUE(isStale(d.now(), ros::Time(9.4), 1.0));  // no input for 2.6 s
  ros::Time::setNow(ros::Time(11.5));  // back by less than the threshold: not reported
  EXPECT_FALSE(d.clockWentBack(ros::Time::now()));
  ros::Time::setNow(ros::Time(3.0));  // the clock itself went back (a bag looped)
  EXPECT_TRUE(d.clockWentBack(ros::Time::now()));
  EXPECT_TRUE(d.jumpedBack(ros::Time::now()));    // so the nodelet starts over
  EXPECT_FALSE(d.clockWentBack(ros::Time(3.4)));  // the new timeline goes on
}

TEST(IsStale, OldAndFutureStampsAreStale) {
  const ros::Time now(50.0);
  EXPECT_FALSE(isStale(now, ros::Time(49.6), 0.5));
  EXPECT_FALSE(isStale(now, ros::Time(50.0), 0.5));
  EXPECT_TRUE(isStale(now, ros::Time(49.4), 0.5));
  EXPECT_TRUE(isStale(now, ros::Time(51.0), 0.5));  // from before time went back
}

}  // namespace
}  // namespace uav_fusion_nav
