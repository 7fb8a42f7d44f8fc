<launch>
  <!-- A classical baseline in place of the learned policy: lidar_downsample (PCL) -> apf_planner or
       dwa_planner -> cmd_vel_raw -> safety_filter (OctoMap; safety:=false makes it a pass-through
       for evaluation) -> cmd_topic. Same topics and nodelet manager layout as navigation.launch. -->
  <arg name="planner" default="dwa" doc="apf or dwa"/>
  <arg name="ns" default="uav" doc="namespace of the UAV's topics"/>
  <arg name="planners_config" default="$(find uav_fusion_nav)/config/planners.yaml"
       doc="planner parameters (sections apf, dwa; docs/baselines.md)"/>
  <arg name="config" default="$(find uav_fusion_nav)/config/sim.yaml"
       doc="UAV limits and scan layout (the sim config)"/>
  <arg name="voxel_leaf_m" default="0.05" doc="PCL VoxelGrid leaf of lidar_downsample (0: off)"/>
  <arg name="stale_timeout_s" default="1.0" doc="zero velocity when inputs are older (s)"/>
  <arg name="safety" default="true" doc="OctoMap safety filter on (false: pass-through)"/>
  <arg name="safety_resolution_m" default="0.1" doc="safety filter: OctoMap voxel size (m)"/>
  <arg name="safety_planar" default="true"
       doc="safety filter: map the altitude band onto the sensor plane (false: the band in 3D)"/>
  <arg name="cmd_topic" default="cmd_vel" doc="the command the stack sends to the vehicle"/>
  <arg name="manager" default="nav_manager"/>
  <arg name="num_worker_threads" default="0"
       doc="the nodelet manager's worker threads (0: nodelet's default, one per CPU); each nodelet's callbacks run one at a time, on whichever worker is free"/>
  <arg name="decision_mode" default="sync"
       doc="sync (decide on each set of inputs of one stamp) or timer (every decision period of the sim config on the latest inputs)"/>
  <arg name="episode_sync" default="false"
       doc="sync mode behind the simulator: each decision waits for the EpisodeStatus of its inputs' stamp and that episode's goal"/>

  <group ns="$(arg ns)">
    <node pkg="nodelet" type="nodelet" name="$(arg manager)" args="manager" output="screen" required="true">
      <param name="num_worker_threads" value="$(arg num_worker_threads)"/>
    </node>
    <!-- lidar_downsample's defaults are sim.yaml's lidar_bins (128 bins from -pi, 0.1-10 m) -->
    <node pkg="nodelet" type="nodelet" name="lidar_downsample"
          args="load uav_fusion_nav/lidar_downsample $(arg manager)" output="screen" required="true">
      <param name="voxel_leaf_m" value="$(arg voxel_leaf_m)"/>
    </node>
    <node pkg="nodelet" type="nodelet" name="$(arg planner)_planner"
          args="load uav_fusion_nav/$(arg planner)_planner $(arg manager)" output="screen" required="true">
      <rosparam command="load" file="$(arg config)" ns="sim"/>
      <rosparam command="load" file="$(arg planners_config)"/>
      <param name="stale_timeout_s" value="$(arg stale_timeout_s)"/>
      <param name="decision_mode" value="$(arg decision_mode)"/>
      <param name="episode_sync" value="$(arg episode_sync)"/>
    </node>
    <node pkg="nodelet" type="nodelet" name="safety_filter"
          args="load uav_fusion_nav/safety_filter $(arg manager)" output="screen" required="true">
      <rosparam command="load" file="$(arg config)" ns="sim"/>
      <param name="enabled" value="$(arg safety)"/>
      <param name="resolution_m" value="$(arg safety_resolution_m)"/>
      <param name="planar" value="$(arg safety_planar)"/>
      <param name="stale_timeout_s" value="$(arg stale_timeout_s)"/>
      <remap from="cmd_vel" to="$(arg cmd_topic)"/>
    </node>
  </group>
</launch>
