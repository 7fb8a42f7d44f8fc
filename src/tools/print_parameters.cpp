// Prints docs/parameters.md (every numeric private parameter of the nodelets, from the field
// tables): rosrun uav_fusion_nav print_parameters > docs/parameters.md
#include <iostream>

#include "uav_fusion_nav/ros/parameter_reference.h"

int main() {
  std::cout << uav_fusion_nav::parameterReference();
  return 0;
}
