// Field tables for Config structs: each numeric field once (key, member, valid range, unit), so
// that validation, parsing (a YAML file or a ROS parameter tree), comparison and the bindings all
// iterate one list instead of naming the fields again. Header-only: a table is a constexpr array
// next to its struct; the fields a table cannot hold (bools, enums, vectors, ranges that depend on
// another field) stay written out by hand beside the loop.
#pragma once

#include <cstddef>
#include <string>
#include <utility>
#include <vector>

#include "uav_fusion_nav/core/config_error.h"

namespace uav_fusion_nav {

/// One numeric field of Config `C`: its key (the YAML / ROS parameter / Python name, appended to
/// the prefix of its section, e.g. "reward." + "c_d"), the member, the closed range [lo, hi] that
/// validate() accepts, and its unit ("1": dimensionless).
template <class C>
struct NumberField {
  const char* key;
  double C::*member;
  double lo, hi;
  const char* unit;
};

/// Throws ConfigError naming `prefix` + key of the first field outside its range (or not finite).
template <class C, std::size_t N>
void validateFields(const NumberField<C> (&fields)[N], const C& c, const std::string& prefix) {
  for (const NumberField<C>& f : fields) requireInRange(prefix + f.key, c.*f.member, f.lo, f.hi);
}

/// Reads every field present under its key through `reader.get(key, double&)` (a YamlReader: a
/// missing key keeps the default, a non-number is an error naming the field).
template <class C, std::size_t N, class Reader>
void readFields(const NumberField<C> (&fields)[N], Reader& reader, C& c) {
  for (const NumberField<C>& f : fields) reader.get(f.key, c.*f.member);
}

/// Whether every field of the table is equal in `a` and `b`.
template <class C, std::size_t N>
bool fieldsEqual(const NumberField<C> (&fields)[N], const C& a, const C& b) {
  for (const NumberField<C>& f : fields) {
    if (a.*f.member != b.*f.member) return false;
  }
  return true;
}

/// (key, value) of every field, in the table's order (for the Python dicts and manifests).
template <class C, std::size_t N>
std::vector<std::pair<const char*, double>> fieldValues(const NumberField<C> (&fields)[N],
                                                        const C& c) {
  std::vector<std::pair<const char*, double>> out;
  out.reserve(N);
  for (const NumberField<C>& f : fields) out.emplace_back(f.key, c.*f.member);
  return out;
}

}  // namespace uav_fusion_nav
