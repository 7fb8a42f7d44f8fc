// velodyne_points (PointCloud2) -> scan_128 (LaserScan): a thin shell over core::LidarDownsampler.
// The cloud is first transformed into target_frame (base_link) with tf2's transform: the LiDAR
// sits off the body centre, and the bins (and the collision distance) are measured from the body
// centre. The points are moved by core::PointTransform, the simulator's arithmetic, so a cloud of
// the sim gives the bins of the in-process observation bit for bit. A cloud that fails
// validation::checkPointCloud is dropped (InputGuard); NaN points are no return.
#include <nodelet/nodelet.h>
#include <ros/ros.h>
#include <sensor_msgs/LaserScan.h>
#include <sensor_msgs/PointCloud2.h>
#include <tf2_ros/buffer.h>
#include <tf2_ros/transform_listener.h>

#include <memory>
#include <pluginlib/class_list_macros.hpp>

#include "uav_fusion_nav/core/lidar_downsampler.h"
#include "uav_fusion_nav/core/torch_model.h"
#include "uav_fusion_nav/ros/conversions.h"
#include "uav_fusion_nav/ros/health.h"
#include "uav_fusion_nav/ros/input_guard.h"
#include "uav_fusion_nav/ros/params.h"

namespace uav_fusion_nav {

class LidarDownsampleNodelet : public nodelet::Nodelet {
 private:
  void onInit() override {
    ros::NodeHandle& nh = getNodeHandle();
    ros::NodeHandle& pnh = getPrivateNodeHandle();
    LidarDownsamplerConfig config;
    // With model_dir set, the bins are the ones the model was trained on (its manifest).
    std::string model_dir;
    ros_params::get(pnh, "model_dir", model_dir);
    if (!model_dir.empty()) {
      try {
        const double leaf = config.voxel_leaf_m;
        config = ModelManifest::load(model_dir + "/manifest.json").lidar;
        config.voxel_leaf_m = leaf;
      } catch (const std::exception& e) {
        NODELET_FATAL("lidar_downsample refuses to start: parameter '%s': %s",
                      pnh.resolveName("model_dir").c_str(), e.what());
        throw;
      }
    }
    try {
      ros_params::get(pnh, "target_frame", target_frame_);
      ros_params::getFields(pnh, kLidarBinsIntFields, config);
      ros_params::getFields(pnh, kLidarBinsFields, config);
      ros_params::validate(pnh, "", config);
    } catch (const std::exception& e) {
      NODELET_FATAL("lidar_downsample refuses to start: %s", e.what());
      throw;
    }
    downsampler_ = std::make_unique<LidarDownsampler>(config);
    ranges_.resize(config.num_bins);
    tf_listener_ = std::make_unique<tf2_ros::TransformListener>(tf_buffer_);

    scan_pub_ = nh.advertise<sensor_msgs::LaserScan>("scan_128", 1);
    guard_.setOwner(getName());
    cloud_sub_ = guard_.subscribe(nh, "velodyne_points", 1, validation::checkPointCloud,
                                  &LidarDownsampleNodelet::onCloud, this);
    health_ = std::make_unique<Health>(getName(), "LiDAR downsampling", nh, pnh, guard_);
    health_->addReport([bins = config.num_bins](double, const HealthConfig&, auto& stat) {
      stat.add("bins", bins);
    });
    health_->start();
    NODELET_INFO("lidar_downsample: %d bins, range %.2f..%.2f m, band z %.2f..%.2f m, leaf %.3f m",
                 config.num_bins, config.min_range_m, config.max_range_m, config.z_min_m,
                 config.z_max_m, config.voxel_leaf_m);
  }

  /// `msg` has passed validation::checkPointCloud (float32 x, y, z inside a consistent layout).
  void onCloud(const sensor_msgs::PointCloud2ConstPtr& msg) {
    std_msgs::Header header = msg->header;
    if (target_frame_.empty() || msg->header.frame_id == target_frame_) {
      conversions::cloudXyz(*msg, &xyz_);  // each of x, y, z at its own offset
    } else {
      geometry_msgs::TransformStamped t;
      try {
        // The mount is static: the latest transform serves. Never wait on tf (lockstep sim time
        // stands still until the stack answers).
        t = tf_buffer_.lookupTransform(target_frame_, msg->header.frame_id, ros::Time(0));
      } catch (const tf2::TransformException& e) {
        guard_.reject(cloud_sub_.getTopic(),
                      {validation::kNoTransform, "no transform " + msg->header.frame_id + " -> " +
                                                     target_frame_ + ": " + e.what()},
                      false);
        return;
      }
      conversions::cloudXyz(*msg, t.transform, &xyz_);
      header.frame_id = target_frame_;
    }
    downsampler_->computeCloud(xyz_.data(), xyz_.size() / 3, ranges_.data());

    const LidarDownsamplerConfig& c = downsampler_->config();
    sensor_msgs::LaserScan scan;
    scan.header = header;
    scan.angle_increment = static_cast<float>(2.0 * M_PI / c.num_bins);
    // Each beam reports its bin's centre angle.
    scan.angle_min = static_cast<float>(c.angle_min_rad) + 0.5f * scan.angle_increment;
    scan.angle_max = scan.angle_min + scan.angle_increment * (c.num_bins - 1);
    scan.range_min = static_cast<float>(c.min_range_m);
    scan.range_max = static_cast<float>(c.max_range_m);
    scan.ranges = ranges_;
    scan_pub_.publish(scan);
  }

  InputGuard guard_;  // before the subscriber, which calls into it
  std::unique_ptr<LidarDownsampler> downsampler_;
  std::string target_frame_ = "base_link";
  tf2_ros::Buffer tf_buffer_;
  std::unique_ptr<tf2_ros::TransformListener> tf_listener_;
  std::vector<float> xyz_;  // the cloud's points, then in target_frame
  std::vector<float> ranges_;
  ros::Publisher scan_pub_;
  ros::Subscriber cloud_sub_;
  std::unique_ptr<Health> health_;  // last: its timer reads the guard
};

}  // namespace uav_fusion_nav

PLUGINLIB_EXPORT_CLASS(uav_fusion_nav::LidarDownsampleNodelet, nodelet::Nodelet)
