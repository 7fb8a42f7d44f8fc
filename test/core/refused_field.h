// refusedField(): which field a config check refuses (shared by the core and ROS gtests).
#pragma once

#include <string>

#include "uav_fusion_nav/core/config_error.h"

namespace uav_fusion_nav {
namespace testing {

/// The field the ConfigError of `f()` names, or "(accepted)" when `f()` throws none.
template <typename F>
std::string refusedField(F&& f) {
  try {
    f();
  } catch (const ConfigError& e) {
    return e.field();
  }
  return "(accepted)";
}

}  // namespace testing
}  // namespace uav_fusion_nav
