// Core data -> ROS messages (and back), shared by the nodelets. No logic beyond packing.
#pragma once

#include <geometry_msgs/PoseStamped.h>
#include <geometry_msgs/TransformStamped.h>
#include <nav_msgs/Odometry.h>
#include <sensor_msgs/CameraInfo.h>
#include <sensor_msgs/Image.h>
#include <sensor_msgs/PointCloud2.h>

#include <string>
#include <vector>

#include "uav_fusion_nav/EpisodeStatus.h"
#include "uav_fusion_nav/ObstacleStates.h"
#include "uav_fusion_nav/core/sensors.h"
#include "uav_fusion_nav/core/simulator.h"

namespace uav_fusion_nav {
namespace conversions {

/// velodyne_points layout: x y z intensity (float32) ring (uint16), as the velodyne driver.
void toPointCloud2(const std::vector<LidarPoint>& points, const std::string& frame,
                   const ros::Time& stamp, sensor_msgs::PointCloud2* msg);
/// Replaces `xyz` with x, y, z of every point of `msg` (3 floats per point, NaN "no return"
/// points kept: the core skips them). `msg` must have passed validation::checkPointCloud; each of
/// x, y, z is read at its own offset (any order, not necessarily adjacent), rows at row_step.
void cloudXyz(const sensor_msgs::PointCloud2& msg, std::vector<float>* xyz);
/// cloudXyz(), then moved by `t` (the transform from the cloud's frame, as tf gives it) with
/// core::PointTransform: the simulator's arithmetic, so the sim's cloud lands on the floats of
/// the in-process observation (tf2::doTransform sums in float).
void cloudXyz(const sensor_msgs::PointCloud2& msg, const geometry_msgs::Transform& t,
              std::vector<float>* xyz);
/// 32FC1 depth image in metres, row-major width x height.
void toDepthImage(const std::vector<float>& depth, int width, int height, const std::string& frame,
                  const ros::Time& stamp, sensor_msgs::Image* msg);
/// Pinhole intrinsics of the simulated camera (no distortion).
sensor_msgs::CameraInfo cameraInfo(const DepthCameraConfig& c, const std::string& frame,
                                   const ros::Time& stamp);
/// odom -> base_link pose at the flight altitude; twist in base_link.
nav_msgs::Odometry odometry(const UavState& s, double altitude_m, const std::string& odom_frame,
                            const std::string& base_frame, const ros::Time& stamp);
geometry_msgs::TransformStamped odomTransform(const nav_msgs::Odometry& odom);
/// base_link -> sensor frame for a level mount; `optical` adds the camera optical rotation
/// (z forward, x right, y down).
geometry_msgs::TransformStamped mountTransform(const SensorMount& m, const std::string& base_frame,
                                               const std::string& child, bool optical,
                                               const ros::Time& stamp);
EpisodeStatus episodeStatus(const Simulator& sim, const std::string& frame, const ros::Time& stamp);
/// The world's true obstacles now (static, then moving with their velocities) and the episode's
/// least true clearance: the sim's ground_truth/obstacles, for evaluation only.
ObstacleStates obstacleStates(const Simulator& sim, const std::string& frame,
                              const ros::Time& stamp);
geometry_msgs::PoseStamped goalPose(const Episode& e, double altitude_m, const std::string& frame,
                                    const ros::Time& stamp);

}  // namespace conversions
}  // namespace uav_fusion_nav
