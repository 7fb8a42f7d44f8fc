// scan_128 + odom + goal -> cmd_vel_raw: the classical baselines, apf_planner and dwa_planner, as
// the core Deciders "apf" and "dwa" (the same C++ the evaluation harness runs through the Python
// bindings, on the same normalised observation). Parameters: ~sim (the simulator config: UAV
// limits and the observation layout), ~apf or ~dwa (config/planners.yaml's section); the
// observation, synchronisation, watchdog and stats are DecisionNodelet's.
#include <memory>
#include <pluginlib/class_list_macros.hpp>
#include <string>
#include <utility>

#include "uav_fusion_nav/core/decider.h"
#include "uav_fusion_nav/core/simulator.h"
#include "uav_fusion_nav/ros/decision_nodelet.h"
#include "uav_fusion_nav/ros/params.h"

namespace uav_fusion_nav {

class PlannerNodelet : public DecisionNodelet {
 protected:
  explicit PlannerNodelet(std::string kind) : kind_(std::move(kind)) {}

 private:
  std::unique_ptr<Decider> loadDecider(ros::NodeHandle& pnh) override {
    std::string ns = "sim";
    try {
      DeciderSpec spec;
      spec.kind = kind_;
      spec.sim = parseSimConfig(ros_params::getTree(pnh, "sim"), "ROS parameters");
      ns = kind_;
      spec.params = ros_params::getTree(pnh, kind_);
      spec.params_source = "ROS parameters";
      return makeDecider(spec);
    } catch (const ConfigError& e) {
      NODELET_FATAL("%s refuses to start: invalid parameter '%s': %s", getName().c_str(),
                    ros_params::paramName(pnh, ns, e.field()).c_str(), e.reason().c_str());
      throw;
    }
  }

  std::string kind_;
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
