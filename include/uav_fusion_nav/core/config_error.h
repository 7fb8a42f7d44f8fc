// Errors raised by core components for invalid configuration or input.
#pragma once

#include <stdexcept>
#include <string>

namespace uav_fusion_nav {

/// An invalid configuration value. `field()` names the offending field (e.g. "lidar.num_bins") so
/// that a ROS shell can map it back to the parameter and refuse to start.
class ConfigError : public std::invalid_argument {
 public:
  ConfigError(const std::string& field, const std::string& reason);
  const std::string& field() const { return field_; }
  /// The message without the field prefix (what() is "field: reason").
  const std::string& reason() const { return reason_; }

 private:
  std::string field_, reason_;
};

/// Throws ConfigError unless lo <= value <= hi (and value is finite).
void requireInRange(const std::string& field, double value, double lo, double hi);
/// Throws ConfigError unless value > lo (and value is finite).
void requireGreater(const std::string& field, double value, double lo);
/// Throws ConfigError unless lo < value <= hi (and value is finite).
void requireAboveAtMost(const std::string& field, double value, double lo, double hi);

}  // namespace uav_fusion_nav
