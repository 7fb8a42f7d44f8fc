// scan_128 + odom + goal -> cmd_vel_raw: the classical baselines, apf_planner and dwa_planner, as
// thin shells over the core planners (the same C++ the evaluation harness runs through the Python
// bindings). Parameters: ~sim (the simulator config: UAV limits and the scan layout), ~apf or ~dwa
// (config/planners.yaml's section); synchronisation, watchdog and stats are DecisionNodelet's.
#include <cmath>
#include <memory>
#include <pluginlib/class_list_macros.hpp>
#include <stdexcept>
#include <string>

#include "uav_fusion_nav/core/planner.h"
#include "uav_fusion_nav/core/simulator.h"
#include "uav_fusion_nav/ros/decision_nodelet.h"
#include "uav_fusion_nav/ros/params.h"

namespace uav_fusion_nav {

class PlannerNodelet : public DecisionNodelet {
 protected:
  explicit PlannerNodelet(std::string kind) : kind_(std::move(kind)) {}

 private:
  Inputs initDecider(ros::NodeHandle& pnh) override {
    std::string ns = "sim";
    try {
      const SimConfig sim = parseSimConfig(ros_params::getTree(pnh, "sim"), "ROS parameters");
      bins_ = sim.lidar_bins;
      decision_period_s_ = sim.uav.decisionPeriod();
      ns = kind_;
      planner_ = makePlanner(kind_, ros_params::getTree(pnh, kind_), "ROS parameters", sim.uav);
    } catch (const ConfigError& e) {
      NODELET_FATAL("%s refuses to start: invalid parameter '%s': %s", getName().c_str(),
                    ros_params::paramName(pnh, ns, e.field()).c_str(), e.reason().c_str());
      throw;
    }
    Inputs in;
    in.num_bins = bins_.num_bins;
    in.bin0_start_rad = bins_.angle_min_rad;
    in.planner = kind_;
    in.decision_period_s = decision_period_s_;
    return in;
  }

  VelocityCommand decide(const Decision& d) override {
    const sensor_msgs::LaserScan& s = *d.scan;  // of the configured layout (checkScan)
    PlannerInput in;
    in.ranges_m = s.ranges.data();
    in.num_bins = bins_.num_bins;
    in.angle_min_rad = bins_.angle_min_rad;
    in.max_range_m = s.range_max;
    in.goal_distance_m = d.goal_distance_m;
    in.goal_bearing_rad = d.goal_bearing_rad;
    in.v_mps = d.v_mps;
    in.w_radps = d.w_radps;
    return planner_->plan(in);
  }

  std::string describe() const override {
    return std::string(planner_->name()) + " planner on scan_128";
  }

  std::string kind_;
  LidarDownsamplerConfig bins_;
  double decision_period_s_ = 0.4;  // s: the sim config's, the period the planners were tuned at
  std::unique_ptr<Planner> planner_;
};

class ApfPlannerNodelet : public PlannerNodelet {
 public:
  ApfPlannerNodelet() : PlannerNodelet("apf") {}
};

class DwaPlannerNodelet : public PlannerNodelet {
 public:
  DwaPlannerNodelet() : PlannerNodelet("dwa") {}
};

}  // namespace uav_fusion_nav

PLUGINLIB_EXPORT_CLASS(uav_fusion_nav::ApfPlannerNodelet, nodelet::Nodelet)
PLUGINLIB_EXPORT_CLASS(uav_fusion_nav::DwaPlannerNodelet, nodelet::Nodelet)
