<?xml version="1.0"?>
<package format="3">
  <name>uav_fusion_nav</name>
  <version>0.1.0</version>
  <description>
    UAV navigation and obstacle avoidance with deep reinforcement learning on fused LiDAR and
    depth-camera perception (SAC-P): a headless ODE simulator, C++ nodelets (PCL down-sampling,
    TorchScript depth encoder and actor, OctoMap safety filter, APF/DWA baselines), a Python trainer
    and an evaluation harness.
  </description>
  <maintainer email="dev@uav-fusion-nav.invalid">uav_fusion_nav developers</maintainer>
  <license>BSD-3-Clause</license>

  <buildtool_depend>catkin</buildtool_depend>

  <build_depend>message_generation</build_depend>
  <build_export_depend>message_runtime</build_export_depend>
  <exec_depend>message_runtime</exec_depend>

  <depend>roscpp</depend>
  <depend>roslib</depend>
  <depend>nodelet</depend>
  <depend>pluginlib</depend>
  <depend>std_msgs</depend>
  <depend>std_srvs</depend>
  <depend>sensor_msgs</depend>
  <depend>geometry_msgs</depend>
  <depend>nav_msgs</depend>
  <depend>rosgraph_msgs</depend>
  <depend>tf2</depend>
  <depend>tf2_ros</depend>
  <depend>tf2_eigen</depend>
  <depend>tf2_geometry_msgs</depend>
  <depend>tf2_sensor_msgs</depend>
  <depend>message_filters</depend>
  <depend>diagnostic_updater</depend>
  <depend>diagnostic_msgs</depend>
  <depend>pcl_conversions</depend>
  <depend>cv_bridge</depend>
  <depend>libpcl-all-dev</depend>
  <depend>eigen</depend>
  <depend>octomap</depend>
  <depend>libopencv-dev</depend>
  <depend>libode-dev</depend>
  <depend>libtorch-dev</depend>
  <depend>yaml-cpp</depend>
  <depend>nlohmann-json-dev</depend>
  <depend>pybind11-dev</depend>

  <exec_depend>rosbag</exec_depend>
  <exec_depend>python3-torch</exec_depend>
  <exec_depend>python3-numpy</exec_depend>
  <exec_depend>python3-yaml</exec_depend>

  <test_depend>rostest</test_depend>
  <test_depend>rosunit</test_depend>
  <test_depend>gtest</test_depend>
  <test_depend>python3-pytest</test_depend>

  <export>
    <nodelet plugin="${prefix}/nodelet_plugins.xml"/>
  </export>
</package>
