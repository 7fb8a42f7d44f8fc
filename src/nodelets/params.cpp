#include "uav_fusion_nav/ros/params.h"

#include <ros/package.h>
#include <ros/ros.h>
#include <xmlrpcpp/XmlRpcValue.h>

#include <algorithm>
#include <vector>

#include "uav_fusion_nav/core/simulator.h"

namespace uav_fusion_nav {
namespace ros_params {

namespace {

YAML::Node toYaml(XmlRpc::XmlRpcValue& v) {
  switch (v.getType()) {
    case XmlRpc::XmlRpcValue::TypeBoolean:
      return YAML::Node(static_cast<bool>(v));
    case XmlRpc::XmlRpcValue::TypeInt:
      return YAML::Node(static_cast<int>(v));
    case XmlRpc::XmlRpcValue::TypeDouble:
      return YAML::Node(static_cast<double>(v));
    case XmlRpc::XmlRpcValue::TypeString:
      return YAML::Node(static_cast<std::string>(v));
    case XmlRpc::XmlRpcValue::TypeArray: {
      YAML::Node n(YAML::NodeType::Sequence);
      for (int i = 0; i < v.size(); ++i) n.push_back(toYaml(v[i]));
      return n;
    }
    case XmlRpc::XmlRpcValue::TypeStruct: {
      YAML::Node n(YAML::NodeType::Map);
      for (auto& kv : v) n[kv.first] = toYaml(kv.second);
      return n;
    }
    default:
      return YAML::Node();
  }
}

}  // namespace

YAML::Node getTree(const ros::NodeHandle& nh, const std::string& name) {
  XmlRpc::XmlRpcValue v;
  if (!nh.getParam(name, v)) return YAML::Node(YAML::NodeType::Map);
  return toYaml(v);
}

std::string paramName(const ros::NodeHandle& nh, const std::string& ns, const std::string& field) {
  std::string f = field;
  std::replace(f.begin(), f.end(), '.', '/');
  return nh.resolveName(ns.empty() ? f : ns + "/" + f);
}

std::unique_ptr<Policy> loadPolicy(const ros::NodeHandle& pnh, const std::string& who) {
  std::string model_dir = ros::package::getPath("uav_fusion_nav") + "/models/sacp_fusion";
  TorchModelConfig tc;
  get(pnh, "model_dir", model_dir);
  try {
    getFields(pnh, kTorchModelIntFields, tc);
    validate(pnh, "", tc);
  } catch (const std::invalid_argument& e) {
    ROS_FATAL("%s refuses to start: %s", who.c_str(), e.what());
    throw;
  }
  std::unique_ptr<Policy> policy;
  try {
    policy = std::make_unique<Policy>(ModelManifest::load(model_dir + "/manifest.json"), tc);
  } catch (const std::exception& e) {
    ROS_FATAL("%s refuses to start: parameter '%s' = '%s': %s", who.c_str(),
              pnh.resolveName("model_dir").c_str(), model_dir.c_str(), e.what());
    throw;
  }
  // ~sim (optional): the simulator / vehicle config the stack runs with; the model must have
  // been trained on what it gives (bins, depth stack, normalisation, limits, decision period).
  // The LiDAR frames and track lags are the model's: the decision nodelet keeps them as its
  // manifest says.
  if (pnh.hasParam("sim")) {
    std::vector<std::string> diff;
    try {
      const SimConfig sim = parseSimConfig(getTree(pnh, "sim"), "ROS parameters");
      diff = policy->manifest().mismatches(sim.lidar_bins, sim.depth, sim.stateNormalization(),
                                           sim.uav.decisionPeriod());
    } catch (const ConfigError& e) {
      ROS_FATAL("%s refuses to start: invalid parameter '%s': %s", who.c_str(),
                paramName(pnh, "sim", e.field()).c_str(), e.reason().c_str());
      throw;
    }
    if (!diff.empty()) {
      std::string all;
      for (const auto& d : diff) all += "\n  " + d;
      ROS_FATAL(
          "%s refuses to start: the model '%s' was trained on another observation than "
          "the config in '%s' describes (manifest field: model, running):%s",
          who.c_str(), model_dir.c_str(), pnh.resolveName("sim").c_str(), all.c_str());
      throw std::invalid_argument("model and running config disagree");
    }
  }
  return policy;
}

}  // namespace ros_params
}  // namespace uav_fusion_nav
