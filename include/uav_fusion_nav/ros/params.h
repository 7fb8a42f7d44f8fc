// Turning ROS parameters into core Config structs, in one place. An invalid value stops the nodelet
// at start-up with a message naming the parameter, its value and why it was refused.
#pragma once

#include <ros/node_handle.h>

#include <stdexcept>
#include <string>

#include "uav_fusion_nav/core/config_error.h"

namespace uav_fusion_nav {
namespace ros_params {

/// Reads `name` into `value` if set; keeps the in-code default otherwise. A parameter of the wrong
/// type is an error (never silently ignored).
template <typename T>
void get(const ros::NodeHandle& nh, const std::string& name, T& value) {
  if (!nh.hasParam(name)) return;
  if (!nh.getParam(name, value)) {
    throw std::invalid_argument("parameter '" + nh.resolveName(name) + "' has the wrong type");
  }
}

/// Runs config.validate(); on ConfigError rethrows with the fully resolved parameter name
/// (`prefix` + field) so the user sees which parameter to fix.
template <typename Config>
void validate(const ros::NodeHandle& nh, const std::string& prefix, const Config& config) {
  try {
    config.validate();
  } catch (const ConfigError& e) {
    throw std::invalid_argument("invalid parameter '" + nh.resolveName(prefix + e.field()) +
                                "': " + e.what());
  }
}

}  // namespace ros_params
}  // namespace uav_fusion_nav
