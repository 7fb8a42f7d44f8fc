// Turning ROS parameters into core Config structs, in one place. An invalid value stops the nodelet
// at start-up with a message naming the parameter, its value and why it was refused.
#pragma once

#include <ros/node_handle.h>
#include <yaml-cpp/yaml.h>

#include <cstddef>
#include <memory>
#include <stdexcept>
#include <string>

#include "uav_fusion_nav/core/config_error.h"
#include "uav_fusion_nav/core/config_fields.h"
#include "uav_fusion_nav/core/torch_model.h"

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

/// Reads every field of a Config's table (config_fields.h) from the parameter named by its key
/// under `nh` (under `ns`/ if given: "diagnostics" reads ~diagnostics/KEY), as get() does: unset
/// keeps the default, a wrong type is an error.
template <class C, class T, std::size_t N>
void getFields(const ros::NodeHandle& nh, const NumberField<C, T> (&fields)[N], C& config,
               const std::string& ns = "") {
  for (const NumberField<C, T>& f : fields) {
    get(nh, ns.empty() ? std::string(f.key) : ns + "/" + f.key, config.*f.member);
  }
}

/// The parameter tree under `name` as YAML (an empty map if unset), for the core's YAML parsers:
/// one parser serves config files (Python, tests) and ROS parameters alike.
YAML::Node getTree(const ros::NodeHandle& nh, const std::string& name);

/// "lidar.range_max_m" under namespace ~sim -> "/sim_node/sim/lidar/range_max_m".
std::string paramName(const ros::NodeHandle& nh, const std::string& ns, const std::string& field);

/// Runs config.validate(); on ConfigError rethrows with the fully resolved parameter name
/// (`prefix` + field, with `strip` removed from the field's start, e.g. "safety." when the
/// struct's fields are the nodelet's own private parameters) so the user sees which one to fix.
template <typename Config>
void validate(const ros::NodeHandle& nh, const std::string& prefix, const Config& config,
              const std::string& strip = "") {
  try {
    config.validate();
  } catch (const ConfigError& e) {
    std::string field = e.field();
    if (!strip.empty() && field.rfind(strip, 0) == 0) field = field.substr(strip.size());
    throw std::invalid_argument("invalid parameter '" + paramName(nh, prefix, field) +
                                "': " + e.reason());
  }
}

/// The exported model named by ~model_dir (default: the package's models/sacp_fusion) with
/// ~num_threads LibTorch threads. On any error logs why `who` refuses to start (parameter, file,
/// field) and throws.
std::unique_ptr<Policy> loadPolicy(const ros::NodeHandle& pnh, const std::string& who);

}  // namespace ros_params
}  // namespace uav_fusion_nav
