<launch>
  <!-- The navigation stack in one nodelet manager: lidar_downsample (PCL), depth_encoder
       (TorchScript CNN), policy (TorchScript SAC-P actor) and safety_filter (OctoMap).
       Topics relative to ns: policy -> cmd_vel_raw -> safety_filter -> cmd_topic. -->
  <arg name="ns" default="uav" doc="namespace of the UAV's topics"/>
  <arg name="model_dir" default="$(find uav_fusion_nav)/models/sacp_fusion_compact"
       doc="exported model directory (manifest.json, actor.pt, depth_encoder.pt); default: the shipped SAC-P actor with its distilled depth CNN (models/sacp_fusion has the paper's CNN)"/>
  <arg name="voxel_leaf_m" default="0.05" doc="PCL VoxelGrid leaf of lidar_downsample (0: off)"/>
  <arg name="num_threads" default="1" doc="LibTorch intra-op threads"/>
  <arg name="stale_timeout_s" default="1.0" doc="policy: zero velocity when inputs are older (s)"/>
  <arg name="safety" default="true" doc="OctoMap safety filter on (false: pass-through, evaluates the raw policy)"/>
  <arg name="safety_resolution_m" default="0.1" doc="safety filter: OctoMap voxel size (m)"/>
  <arg name="safety_planar" default="true"
       doc="safety filter: map the altitude band onto the sensor plane (false: the band in 3D)"/>
  <arg name="cmd_topic" default="cmd_vel" doc="the command the stack sends to the vehicle"/>
  <arg name="config" default="$(find uav_fusion_nav)/config/sim.yaml"
       doc="vehicle and sensor config (config/sim.yaml's layout): the safety filter's kinematics, and the observation the policy refuses to start without (its model must have been trained on the same bins, depth stack, normalisation and decision period)"/>
  <arg name="geofence" default=""
       doc="policy with a goal guide: [x_min, x_max, y_min, y_max] in metres (odom frame) its planned path stays inside; empty: the sim's arena (episode_sync), else 20 m around the UAV and the goal"/>
  <arg name="manager" default="nav_manager"/>
  <arg name="num_worker_threads" default="0"
       doc="the nodelet manager's worker threads (0: nodelet's default, one per CPU); each nodelet's callbacks run one at a time, on whichever worker is free"/>
  <arg name="decision_mode" default="sync"
       doc="policy: sync (decide on each set of inputs of one stamp, as behind the lockstep sim) or timer (every trained decision period on the latest inputs: sensors at rates of their own)"/>
  <arg name="episode_sync" default="false"
       doc="behind the simulator, which publishes an EpisodeStatus per state: depth_encoder waits for the status of each image's stamp, the policy (sync mode) for the status of its inputs' stamp and that episode's goal"/>

  <group ns="$(arg ns)">
    <node pkg="nodelet" type="nodelet" name="$(arg manager)" args="manager" output="screen" required="true">
      <param name="num_worker_threads" value="$(arg num_worker_threads)"/>
    </node>
    <node pkg="nodelet" type="nodelet" name="lidar_downsample"
          args="load uav_fusion_nav/lidar_downsample $(arg manager)" output="screen" required="true">
      <param name="model_dir" value="$(arg model_dir)"/>
      <param name="voxel_leaf_m" value="$(arg voxel_leaf_m)"/>
    </node>
    <node pkg="nodelet" type="nodelet" name="depth_encoder"
          args="load uav_fusion_nav/depth_encoder $(arg manager)" output="screen" required="true">
      <param name="model_dir" value="$(arg model_dir)"/>
      <param name="num_threads" value="$(arg num_threads)"/>
      <param name="episode_sync" value="$(arg episode_sync)"/>
    </node>
    <node pkg="nodelet" type="nodelet" name="policy"
          args="load uav_fusion_nav/policy $(arg manager)" output="screen" required="true">
      <param name="model_dir" value="$(arg model_dir)"/>
      <param name="num_threads" value="$(arg num_threads)"/>
      <param name="stale_timeout_s" value="$(arg stale_timeout_s)"/>
      <param name="decision_mode" value="$(arg decision_mode)"/>
      <param name="episode_sync" value="$(arg episode_sync)"/>
      <rosparam param="geofence" subst_value="true" if="$(eval arg('geofence') != '')">$(arg geofence)</rosparam>
      <rosparam command="load" file="$(arg config)" ns="sim"/>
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
