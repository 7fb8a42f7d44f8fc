// The reference of every numeric private parameter of the nodelets, rendered from the field tables
// that the nodelets read them through (default, valid range, unit): docs/parameters.md is its
// output (`rosrun uav_fusion_nav print_parameters > docs/parameters.md`), and a gtest fails when
// the committed file differs, so the document cannot drift from the code.
#pragma once

#include <string>

namespace uav_fusion_nav {

/// docs/parameters.md, as Markdown.
std::string parameterReference();

}  // namespace uav_fusion_nav
