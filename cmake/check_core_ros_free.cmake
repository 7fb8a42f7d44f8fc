# Fails when a file of the ROS-free core includes a ROS or ROS-message header.
# Usage: cmake -DROOT=<package root> -P check_core_ros_free.cmake
file(GLOB_RECURSE files
  ${ROOT}/include/uav_fusion_nav/core/*.h ${ROOT}/include/uav_fusion_nav/core/*.hpp
  ${ROOT}/src/core/*.cpp ${ROOT}/src/core/*.h ${ROOT}/src/python/*.cpp)
set(pattern "#[ \t]*include[ \t]*[<\"](ros/|nodelet/|pluginlib/|tf2_ros/|tf2_[a-z_]+/|[a-z0-9_]+_msgs/|[a-z0-9_]+_srvs/|uav_fusion_nav/ros/|uav_fusion_nav/[A-Z][A-Za-z]*\\.h|cv_bridge|pcl_conversions|pcl_ros|message_filters|image_transport|rosbag)")
set(bad "")
foreach(f ${files})
  file(STRINGS ${f} hits REGEX "${pattern}")
  foreach(h ${hits})
    string(STRIP "${h}" h)
    list(APPEND bad "${f}: ${h}")
  endforeach()
endforeach()
if(bad)
  string(REPLACE ";" "\n  " bad "${bad}")
  message(FATAL_ERROR "The ROS-free core (include/uav_fusion_nav/core, src/core, src/python) includes ROS headers:\n  ${bad}")
endif()
