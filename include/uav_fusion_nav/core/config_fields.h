// Field tables for Config structs: each numeric field once (key, member, valid range, unit), so
// that validation, parsing (a YAML file or a ROS parameter tree), comparison and the bindings all
// iterate one list instead of naming the fields again. Header-only: a table is a constexpr array
// next to its struct (one of doubles, and one of ints where the struct has counts); the fields a
// table cannot hold (bools, enums, vectors, rules joining several fields) stay written out by
// hand beside the loop.
#pragma once

#include <cstddef>
#include <limits>
#include <string>
#include <utility>
#include <vector>

#include "uav_fusion_nav/core/config_error.h"

namespace uav_fusion_nav {

/// An upper bound that is not one (with Bound::kAbove, or a range open to the top).
inline constexpr double kNoUpperBound = std::numeric_limits<double>::infinity();

/// How a field's range reads: kClosed, lo <= value <= hi (requireInRange); kAbove, value > lo
/// (requireGreater; hi is not checked); kAboveAtMost, lo < value <= hi (requireAboveAtMost).
/// Either way the value must be finite.
enum class Bound { kClosed, kAbove, kAboveAtMost };

/// One numeric field of Config `C` (a double, or an int with T = int): its key (the YAML / ROS
/// parameter / Python name, appended to the prefix of its section, e.g. "reward." + "c_d"), the
/// member, the range validate() accepts, its unit ("1": dimensionless) and, where a bound is
/// another field's value (range_max_m above range_min_m), that field in place of lo or hi.
template <class C, class T = double>
struct NumberField {
  const char* key;
  T C::*member;
  double lo, hi;
  const char* unit;
  Bound bound = Bound::kClosed;
  double C::*lo_field = nullptr;  //!< if set, the lower bound is this field's value
  double C::*hi_field = nullptr;  //!< if set, the upper bound is this field's value

  double lower(const C& c) const { return lo_field ? c.*lo_field : lo; }
  double upper(const C& c) const { return hi_field ? c.*hi_field : hi; }
};

/// Throws ConfigError naming `prefix` + key of the first field outside its range (or not finite).
template <class C, class T, std::size_t N>
void validateFields(const NumberField<C, T> (&fields)[N], const C& c, const std::string& prefix) {
  for (const NumberField<C, T>& f : fields) {
    const double v = static_cast<double>(c.*f.member);
    if (f.bound == Bound::kAbove) {
      requireGreater(prefix + f.key, v, f.lower(c));
    } else if (f.bound == Bound::kAboveAtMost) {
      requireAboveAtMost(prefix + f.key, v, f.lower(c), f.upper(c));
    } else {
      requireInRange(prefix + f.key, v, f.lower(c), f.upper(c));
    }
  }
}

/// Reads every field present under its key through `reader.get(key, T&)` (a YamlReader: a
/// missing key keeps the default, a value of another type is an error naming the field).
template <class C, class T, std::size_t N, class Reader>
void readFields(const NumberField<C, T> (&fields)[N], Reader& reader, C& c) {
  for (const NumberField<C, T>& f : fields) reader.get(f.key, c.*f.member);
}

/// Whether every field of the table is equal in `a` and `b`.
template <class C, class T, std::size_t N>
bool fieldsEqual(const NumberField<C, T> (&fields)[N], const C& a, const C& b) {
  for (const NumberField<C, T>& f : fields) {
    if (a.*f.member != b.*f.member) return false;
  }
  return true;
}

/// (key, value) of every field, in the table's order (for the Python dicts and manifests).
template <class C, class T, std::size_t N>
std::vector<std::pair<const char*, double>> fieldValues(const NumberField<C, T> (&fields)[N],
                                                        const C& c) {
  std::vector<std::pair<const char*, double>> out;
  out.reserve(N);
  for (const NumberField<C, T>& f : fields) {
    out.emplace_back(f.key, static_cast<double>(c.*f.member));
  }
  return out;
}

}  // namespace uav_fusion_nav
