// depth image -> depth_features: a thin shell over core::DepthPreprocessor (the 4-frame stack the
// simulator's observation also uses) and the TorchScript depth CNN of the model's manifest. The
// stack's frames are frame_spacing_s apart (default: the manifest's decision period, the spacing
// the model was trained with) whatever the camera's rate. An image that fails
// validation::checkDepthImage is dropped (InputGuard).
#include <cv_bridge/cv_bridge.h>
#include <nodelet/nodelet.h>
#include <ros/ros.h>
#include <sensor_msgs/Image.h>
#include <sensor_msgs/image_encodings.h>

#include <atomic>
#include <chrono>
#include <memory>
#include <pluginlib/class_list_macros.hpp>
#include <vector>

#include "uav_fusion_nav/DepthFeatures.h"
#include "uav_fusion_nav/EpisodeStatus.h"
#include "uav_fusion_nav/core/torch_model.h"
#include "uav_fusion_nav/ros/health.h"
#include "uav_fusion_nav/ros/input_guard.h"
#include "uav_fusion_nav/ros/params.h"

namespace uav_fusion_nav {

class DepthEncoderNodelet : public nodelet::Nodelet {
 private:
  void onInit() override {
    ros::NodeHandle& nh = getNodeHandle();
    ros::NodeHandle& pnh = getPrivateNodeHandle();
    policy_ = ros_params::loadPolicy(pnh, "depth_encoder");
    health_ = std::make_unique<Health>(getName(), "depth encoder", nh, pnh, guard_);
    health_->addReport([this](double, const HealthConfig&, auto& stat) {
      stat.add("model id", policy_->manifest().model_id);
      stat.add("features published", published_.load());
      if (!policy_->manifest().usesDepth() && stat.message.empty()) {
        stat.message = "idle: the model is LiDAR-only";
      }
    });
    if (!policy_->manifest().usesDepth()) {
      NODELET_WARN("depth_encoder: model '%s' is LiDAR-only; no depth features will be published",
                   policy_->manifest().model_id.c_str());
      health_->start();
      return;
    }
    DepthSpacingConfig spacing;
    spacing.frame_spacing_s = policy_->manifest().decision_period_s;
    try {
      ros_params::getFields(pnh, kDepthSpacingFields, spacing);
      ros_params::validate(pnh, "", spacing);
    } catch (const std::invalid_argument& e) {
      NODELET_FATAL("depth_encoder refuses to start: %s", e.what());
      throw;
    }
    stack_ = std::make_unique<DepthPreprocessor>(policy_->manifest().depth, spacing);
    buffer_.resize(stack_->stackSize());
    features_.resize(policy_->manifest().feature_dim);
    ros_params::get(pnh, "episode_sync", episode_sync_);
    pub_ = nh.advertise<DepthFeatures>("depth_features", 2);
    guard_.setOwner(getName());
    image_sub_ = guard_.subscribe(nh, "camera/depth/image_rect_raw", 2, validation::checkDepthImage,
                                  &DepthEncoderNodelet::onImage, this);
    // A new episode (sim) starts a new stack, as the simulator's observation does.
    episode_sub_ = guard_.subscribe(nh, "episode", 10, validation::checkEpisode,
                                    &DepthEncoderNodelet::onEpisode, this);
    health_->setRole("episode", InputRole::kEvent);
    health_->start();
    NODELET_INFO("depth_encoder: model '%s' (%s), stack %d x %d x %d, frames %s",
                 policy_->manifest().model_id.c_str(),
                 policy_->manifest().depth_encoder_file.c_str(), policy_->manifest().depth.frames,
                 policy_->manifest().depth.out_height, policy_->manifest().depth.out_width,
                 spacing.frame_spacing_s > 0
                     ? (std::to_string(spacing.frame_spacing_s) + " s apart").c_str()
                     : "one per image");
  }

  void onEpisode(const EpisodeStatusConstPtr& msg) {
    noteStamp(msg->header.stamp);
    if (episode_sync_) {
      // The status of this stamp says whether its image starts an episode: encode it now.
      status_stamp_ = msg->header.stamp;
      status_starts_episode_ = msg->step == 0;
      if (pending_ && pending_->header.stamp == status_stamp_) {
        const sensor_msgs::ImageConstPtr img = pending_;
        pending_.reset();
        onImage(img);
      }
      return;
    }
    if (msg->step != 0) return;
    // The first image of the episode may have arrived before this status: redo it on a new stack.
    stack_->reset();
    if (last_ && last_->header.stamp == msg->header.stamp)
      onImage(last_);
    else
      reset_pending_ = true;
  }

  /// `msg` has passed validation::checkDepthImage (32FC1 or 16UC1, consistent size); NaN and 0
  /// pixels are no return, which the preprocessor reads as max range.
  void onImage(const sensor_msgs::ImageConstPtr& msg) {
    noteStamp(msg->header.stamp);
    if (episode_sync_) {
      if (msg->header.stamp != status_stamp_) {  // its status has not arrived yet: wait for it
        pending_ = msg;
        return;
      }
      reset_pending_ = status_starts_episode_;
    }
    const cv_bridge::CvImageConstPtr cv = cv_bridge::toCvShare(msg);
    if (reset_pending_) {
      stack_->reset();
      reset_pending_ = false;
    }
    if (!stack_->push(cv->image, msg->header.stamp.toSec())) {
      guard_.reject(image_sub_.getTopic(),
                    {validation::kOutOfOrder, "stamp " + std::to_string(msg->header.stamp.toSec()) +
                                                  " is older than the newest image's; expected "
                                                  "images in stamp order"},
                    false);
      return;
    }
    last_ = msg;
    stack_->stack(buffer_.data());
    policy_->encodeDepth(buffer_.data(), features_.data());
    DepthFeaturesPtr out(new DepthFeatures);
    out->header = msg->header;
    out->model_id = policy_->manifest().model_id;
    out->frames_valid = static_cast<uint8_t>(stack_->framesValid());
    out->features = features_;
    pub_.publish(out);
    ++published_;
  }

  /// Time went back by more than 1 s (a looping bag): the stack starts over, as at an episode.
  void noteStamp(const ros::Time& stamp) {
    double back_s = 0;
    if (!time_.jumpedBack(stamp, &back_s)) return;
    NODELET_WARN("depth_encoder: time went back by %.2f s; depth stack reset", back_s);
    stack_->reset();
    last_.reset();
    pending_.reset();
    reset_pending_ = false;
  }

  InputGuard guard_;  // before the subscribers, which call into it
  TimeJumpDetector time_;
  std::unique_ptr<Policy> policy_;
  std::unique_ptr<DepthPreprocessor> stack_;
  std::vector<float> buffer_, features_;
  sensor_msgs::ImageConstPtr last_;
  bool reset_pending_ = false;
  // episode_sync (the simulator, which stamps an EpisodeStatus with every sensor frame): each
  // image is encoded once the status of its stamp has arrived, so the first image of an episode
  // always starts a new stack, whatever order the two topics arrive in.
  bool episode_sync_ = false;
  ros::Time status_stamp_;
  bool status_starts_episode_ = false;
  sensor_msgs::ImageConstPtr pending_;
  ros::Publisher pub_;
  ros::Subscriber image_sub_, episode_sub_;
  std::atomic<uint64_t> published_{0};
  std::unique_ptr<Health> health_;  // last: its timer reads the guard and the model
};

}  // namespace uav_fusion_nav

PLUGINLIB_EXPORT_CLASS(uav_fusion_nav::DepthEncoderNodelet, nodelet::Nodelet)
