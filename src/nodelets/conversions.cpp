#include "uav_fusion_nav/ros/conversions.h"

#include <sensor_msgs/image_encodings.h>
#include <sensor_msgs/point_cloud2_iterator.h>
#include <tf2/LinearMath/Quaternion.h>
#include <tf2_geometry_msgs/tf2_geometry_msgs.h>

#include <cmath>
#include <cstring>

namespace uav_fusion_nav {
namespace conversions {

void toPointCloud2(const std::vector<LidarPoint>& points, const std::string& frame,
                   const ros::Time& stamp, sensor_msgs::PointCloud2* msg) {
  msg->header.frame_id = frame;
  msg->header.stamp = stamp;
  sensor_msgs::PointCloud2Modifier mod(*msg);
  mod.setPointCloud2Fields(
      5, "x", 1, sensor_msgs::PointField::FLOAT32, "y", 1, sensor_msgs::PointField::FLOAT32, "z", 1,
      sensor_msgs::PointField::FLOAT32, "intensity", 1, sensor_msgs::PointField::FLOAT32, "ring", 1,
      sensor_msgs::PointField::UINT16);
  mod.resize(points.size());
  msg->height = 1;
  msg->width = points.size();
  msg->is_dense = true;
  sensor_msgs::PointCloud2Iterator<float> x(*msg, "x");
  sensor_msgs::PointCloud2Iterator<uint16_t> ring(*msg, "ring");
  for (const auto& p : points) {
    x[0] = p.x;
    x[1] = p.y;
    x[2] = p.z;
    x[3] = p.intensity;
    *ring = p.ring;
    ++x;
    ++ring;
  }
}

void cloudXyz(const sensor_msgs::PointCloud2& msg, std::vector<float>* xyz) {
  uint32_t offset[3] = {0, 0, 0};
  for (const auto& f : msg.fields) {
    if (f.name == "x") offset[0] = f.offset;
    if (f.name == "y") offset[1] = f.offset;
    if (f.name == "z") offset[2] = f.offset;
  }
  xyz->resize(3 * static_cast<size_t>(msg.width) * msg.height);
  if (xyz->empty()) return;  // width 0 may come with any height: do not walk empty rows
  float* out = xyz->data();
  for (uint32_t row = 0; row < msg.height; ++row) {
    const uint8_t* p = msg.data.data() + static_cast<size_t>(row) * msg.row_step;
    for (uint32_t col = 0; col < msg.width; ++col, p += msg.point_step) {
      // memcpy: packed clouds (point_step 18) put floats at any byte offset.
      for (int k = 0; k < 3; ++k) std::memcpy(out++, p + offset[k], sizeof(float));
    }
  }
}

void cloudXyz(const sensor_msgs::PointCloud2& msg, const geometry_msgs::Transform& t,
              std::vector<float>* xyz) {
  cloudXyz(msg, xyz);
  const auto& q = t.rotation;
  const auto& o = t.translation;
  PointTransform::fromQuaternion(q.x, q.y, q.z, q.w, o.x, o.y, o.z)
      .apply(xyz->data(), xyz->size() / 3, xyz->data());
}

void toDepthImage(const std::vector<float>& depth, int width, int height, const std::string& frame,
                  const ros::Time& stamp, sensor_msgs::Image* msg) {
  msg->header.frame_id = frame;
  msg->header.stamp = stamp;
  msg->width = width;
  msg->height = height;
  msg->encoding = sensor_msgs::image_encodings::TYPE_32FC1;
  msg->is_bigendian = false;
  msg->step = width * sizeof(float);
  msg->data.resize(static_cast<size_t>(msg->step) * height);
  std::memcpy(msg->data.data(), depth.data(), msg->data.size());
}

sensor_msgs::CameraInfo cameraInfo(const DepthCameraConfig& c, const std::string& frame,
                                   const ros::Time& stamp) {
  sensor_msgs::CameraInfo info;
  info.header.frame_id = frame;
  info.header.stamp = stamp;
  info.width = c.width;
  info.height = c.height;
  info.distortion_model = "plumb_bob";
  info.D.assign(5, 0.0);
  info.K = {c.fx(), 0, c.cx(), 0, c.fy(), c.cy(), 0, 0, 1};
  info.R = {1, 0, 0, 0, 1, 0, 0, 0, 1};
  info.P = {c.fx(), 0, c.cx(), 0, 0, c.fy(), c.cy(), 0, 0, 0, 1, 0};
  return info;
}

nav_msgs::Odometry odometry(const UavState& s, double altitude_m, const std::string& odom_frame,
                            const std::string& base_frame, const ros::Time& stamp) {
  nav_msgs::Odometry o;
  o.header.frame_id = odom_frame;
  o.header.stamp = stamp;
  o.child_frame_id = base_frame;
  o.pose.pose.position.x = s.x_m;
  o.pose.pose.position.y = s.y_m;
  o.pose.pose.position.z = altitude_m;
  tf2::Quaternion q;
  q.setRPY(0, 0, s.yaw_rad);
  o.pose.pose.orientation = tf2::toMsg(q);
  o.twist.twist.linear.x = s.v_mps;
  o.twist.twist.angular.z = s.w_radps;
  return o;
}

geometry_msgs::TransformStamped odomTransform(const nav_msgs::Odometry& odom) {
  geometry_msgs::TransformStamped t;
  t.header = odom.header;
  t.child_frame_id = odom.child_frame_id;
  t.transform.translation.x = odom.pose.pose.position.x;
  t.transform.translation.y = odom.pose.pose.position.y;
  t.transform.translation.z = odom.pose.pose.position.z;
  t.transform.rotation = odom.pose.pose.orientation;
  return t;
}

geometry_msgs::TransformStamped mountTransform(const SensorMount& m, const std::string& base_frame,
                                               const std::string& child, bool optical,
                                               const ros::Time& stamp) {
  geometry_msgs::TransformStamped t;
  t.header.frame_id = base_frame;
  t.header.stamp = stamp;
  t.child_frame_id = child;
  t.transform.translation.x = m.x_m;
  t.transform.translation.y = m.y_m;
  t.transform.translation.z = m.z_m;
  tf2::Quaternion q;
  q.setRPY(0, 0, m.yaw_rad);
  if (optical) {
    tf2::Quaternion o;
    o.setRPY(-M_PI / 2, 0, -M_PI / 2);  // REP-103 optical frame
    q = q * o;
  }
  t.transform.rotation = tf2::toMsg(q);
  return t;
}

namespace {
void fillTerms(const RewardBreakdown& t, RewardTerms* m) {
  m->distance = t.distance;
  m->forward = t.forward;
  m->heading = t.heading;
  m->smoothness = t.smoothness;
  m->completion = t.completion;
  m->collision = t.collision;
  m->out_of_bounds = t.out_of_bounds;
  m->timeout = t.timeout;
  m->time = t.time;
}
}  // namespace

EpisodeStatus episodeStatus(const Simulator& sim, const std::string& frame,
                            const ros::Time& stamp) {
  EpisodeStatus m;
  m.header.frame_id = frame;
  m.header.stamp = stamp;
  m.outcome = static_cast<uint8_t>(sim.outcome());
  m.scenario = sim.scenario().name;
  m.seed = sim.episode().seed;
  m.episode_index = sim.episode().index;
  m.step = sim.stepCount();
  m.reward = sim.lastReward();
  m.episode_return = sim.episodeReturn();
  fillTerms(sim.lastTerms(), &m.terms);
  fillTerms(sim.termsSum(), &m.terms_sum);
  m.distance_to_goal_m = sim.distanceToGoal();
  m.min_obstacle_range_m = sim.minObstacleRange();
  m.path_length_m = sim.pathLength();
  m.start.x = sim.episode().start_x_m;
  m.start.y = sim.episode().start_y_m;
  m.start.z = sim.config().uav.altitude_m;
  m.goal.x = sim.episode().goal_x_m;
  m.goal.y = sim.episode().goal_y_m;
  m.goal.z = sim.config().uav.altitude_m;
  const Region& a = sim.episode().arena;
  m.arena = {a.x_min, a.x_max, a.y_min, a.y_max};
  return m;
}

ObstacleStates obstacleStates(const Simulator& sim, const std::string& frame,
                              const ros::Time& stamp) {
  ObstacleStates m;
  m.header.frame_id = frame;
  m.header.stamp = stamp;
  const std::vector<Obstacle>& world = sim.worldObstacles();
  const size_t first_moving = sim.episode().obstacles.size();
  m.obstacles.resize(world.size());
  for (size_t i = 0; i < world.size(); ++i) {
    const Obstacle& o = world[i];
    ObstacleState& s = m.obstacles[i];
    s.shape = o.shape == ObstacleShape::kCylinder ? ObstacleState::CYLINDER : ObstacleState::BOX;
    s.moving = i >= first_moving;
    s.x_m = o.x_m;
    s.y_m = o.y_m;
    s.radius_m = o.radius_m;
    s.size_x_m = o.size_x_m;
    s.size_y_m = o.size_y_m;
    s.yaw_rad = o.yaw_rad;
    s.height_m = o.height_m;
  }
  for (const ObstacleMotion& motion : sim.episode().motions) {
    const MotionState st = motion.at(sim.episodeTime());
    ObstacleState& s = m.obstacles[first_moving + motion.obstacle()];
    s.vx_mps = st.vx_mps;
    s.vy_mps = st.vy_mps;
  }
  m.min_clearance_m = std::isfinite(sim.minClearance()) ? sim.minClearance() : -1.0;
  return m;
}

geometry_msgs::PoseStamped goalPose(const Episode& e, double altitude_m, const std::string& frame,
                                    const ros::Time& stamp) {
  geometry_msgs::PoseStamped p;
  p.header.frame_id = frame;
  p.header.stamp = stamp;
  p.pose.position.x = e.goal_x_m;
  p.pose.position.y = e.goal_y_m;
  p.pose.position.z = altitude_m;
  p.pose.orientation.w = 1.0;
  return p;
}

}  // namespace conversions
}  // namespace uav_fusion_nav
