// The field-table check shared by the config gtests (core and ROS side): each entry of a table
// (config_fields.h) against its expected key, member and range, and validate() refusing a value
// just outside either bound naming the field.
#pragma once

#include <gtest/gtest.h>

#include <cmath>
#include <cstddef>
#include <limits>
#include <string>
#include <type_traits>
#include <vector>

#include "refused_field.h"
#include "uav_fusion_nav/core/config_fields.h"

namespace uav_fusion_nav {
namespace testing {

/// What a table entry must be, written out independently of the table: a swapped member or a
/// changed range fails the comparison.
template <class C, class T = double>
struct ExpectedField {
  const char* key;
  T C::*member;
  double lo, hi;
  Bound bound = Bound::kClosed;
  double C::*lo_field = nullptr;
  double C::*hi_field = nullptr;
};

template <class T>
T justBelow(double x) {
  if constexpr (std::is_floating_point_v<T>) {
    return std::nextafter(x, -std::numeric_limits<double>::infinity());
  } else {
    return static_cast<T>(x) - 1;
  }
}
template <class T>
T justAbove(double x) {
  if constexpr (std::is_floating_point_v<T>) {
    return std::nextafter(x, std::numeric_limits<double>::infinity());
  } else {
    return static_cast<T>(x) + 1;
  }
}

/// Checks `fields` entry by entry against `expected`, then, for every field (the others as in
/// `base`): the default (of C{}) lies in its range; a value on each bound is not refused for this
/// field; a value just outside either bound (and NaN, infinity) is refused by `validate` naming
/// prefix + key; keys and members are unique, so setting a field through the table changes that
/// member only.
template <class C, class T, std::size_t N, class Validate>
void expectTable(const NumberField<C, T> (&fields)[N],
                 const std::vector<ExpectedField<C, T>>& expected, const std::string& prefix,
                 Validate validate, const C& base) {
  ASSERT_EQ(N, expected.size());
  const C d{};
  EXPECT_EQ(refusedField([&] { validate(d); }), "(accepted)");
  EXPECT_EQ(refusedField([&] { validate(base); }), "(accepted)");
  for (std::size_t i = 0; i < N; ++i) {
    const NumberField<C, T>& f = fields[i];
    const std::string name = prefix + f.key;
    SCOPED_TRACE(name);
    EXPECT_STREQ(f.key, expected[i].key);
    EXPECT_TRUE(f.member == expected[i].member);
    EXPECT_EQ(f.lo, expected[i].lo);
    EXPECT_EQ(f.hi, expected[i].hi);
    EXPECT_EQ(f.bound, expected[i].bound);
    EXPECT_TRUE(f.lo_field == expected[i].lo_field);
    EXPECT_TRUE(f.hi_field == expected[i].hi_field);
    EXPECT_STRNE(f.unit, "");
    const bool above = f.bound != Bound::kClosed;  // the lower bound is excluded
    const bool capped = f.bound != Bound::kAbove;  // the upper bound is checked
    if (above) {
      EXPECT_GT(d.*f.member, f.lower(d));
    } else {
      EXPECT_GE(d.*f.member, f.lower(d));
    }
    if (capped) {
      EXPECT_LE(d.*f.member, f.upper(d));
    }
    const double lo = f.lower(base), hi = f.upper(base);
    auto with = [&](T v) {
      C c = base;
      c.*f.member = v;
      return refusedField([&] { validate(c); });
    };
    std::vector<T> inside{above ? justAbove<T>(lo) : static_cast<T>(lo)};
    std::vector<T> outside{above ? static_cast<T>(lo) : justBelow<T>(lo)};
    if (std::isfinite(hi) && capped) {
      inside.push_back(static_cast<T>(hi));
      outside.push_back(justAbove<T>(hi));
    }
    if constexpr (std::is_floating_point_v<T>) {
      outside.push_back(std::numeric_limits<T>::quiet_NaN());
      outside.push_back(std::numeric_limits<T>::infinity());
    }
    for (T v : inside) EXPECT_NE(with(v), name) << v;
    for (T v : outside) EXPECT_EQ(with(v), name) << v;
    for (std::size_t j = 0; j < i; ++j) {
      EXPECT_STRNE(fields[j].key, f.key);
      EXPECT_FALSE(fields[j].member == f.member) << fields[j].key;
    }
  }
}

template <class C, class T, std::size_t N>
void expectTable(const NumberField<C, T> (&fields)[N],
                 const std::vector<ExpectedField<C, T>>& expected, const std::string& prefix) {
  expectTable(
      fields, expected, prefix, [](const C& c) { c.validate(); }, C{});
}

}  // namespace testing
}  // namespace uav_fusion_nav
