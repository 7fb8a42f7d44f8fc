#include "uav_fusion_nav/core/config_error.h"

#include <cmath>
#include <sstream>

namespace uav_fusion_nav {

ConfigError::ConfigError(const std::string& field, const std::string& reason)
    : std::invalid_argument(field + ": " + reason), field_(field), reason_(reason) {}

void requireInRange(const std::string& field, double value, double lo, double hi) {
  if (!std::isfinite(value) || value < lo || value > hi) {
    std::ostringstream msg;
    msg << "value " << value << " is outside the allowed range [" << lo << ", " << hi << "]";
    throw ConfigError(field, msg.str());
  }
}

void requireGreater(const std::string& field, double value, double lo) {
  if (!std::isfinite(value) || value <= lo) {
    std::ostringstream msg;
    msg << "value " << value << " must be finite and greater than " << lo;
    throw ConfigError(field, msg.str());
  }
}

void requireAboveAtMost(const std::string& field, double value, double lo, double hi) {
  if (!std::isfinite(value) || value <= lo || value > hi) {
    std::ostringstream msg;
    msg << "value " << value << " is outside the allowed range (" << lo << ", " << hi << "]";
    throw ConfigError(field, msg.str());
  }
}

}  // namespace uav_fusion_nav
