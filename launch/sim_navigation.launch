<launch>
  <!-- The main job: the headless simulator (lockstep, or mode:=free with sensors at their own
       rates) with the full navigation stack and the
       shipped policy (or, with planner:=apf|dwa, a classical baseline), no rviz. Logs one JSON line per episode to log_dir/episodes.jsonl and,
       with record:=true, a rosbag of the key topics. -->
  <arg name="scenario" default="mission_1"/>
  <arg name="seed" default="0"/>
  <arg name="episodes" default="10" doc="episodes to run, then shut down (0: run forever)"/>
  <arg name="mode" default="lockstep"/>
  <arg name="real_time_factor" default="1.0"/>
  <arg name="lidar_rate_hz" default="10.0" doc="free mode: LiDAR rate (Hz, sim time)"/>
  <arg name="camera_rate_hz" default="30.0" doc="free mode: depth camera rate (Hz, sim time)"/>
  <arg name="odom_rate_hz" default="50.0" doc="free mode: odometry rate (Hz, sim time)"/>
  <arg name="model_dir" default="$(find uav_fusion_nav)/models/sacp_fusion_compact"
       doc="exported model directory; default: the shipped SAC-P actor with its distilled depth CNN (models/sacp_fusion has the paper's CNN)"/>
  <arg name="log_dir" default="$(env HOME)/.ros/uav_fusion_nav" doc="episode log and bag directory"/>
  <arg name="record" default="false" doc="record a rosbag of the key topics"/>
  <arg name="ns" default="uav"/>
  <arg name="safety" default="true" doc="OctoMap safety filter (false: evaluate the raw policy)"/>
  <arg name="safety_resolution_m" default="0.1" doc="safety filter: OctoMap voxel size (m)"/>
  <arg name="safety_planar" default="true"
       doc="safety filter: map the altitude band onto the sensor plane (false: the band in 3D)"/>
  <arg name="planner" default="policy" doc="policy (the TorchScript model), apf or dwa"/>
  <arg name="config" default="$(find uav_fusion_nav)/config/sim.yaml"
       doc="simulator config, shared by the sim and the stack (the policy checks its model against it)"/>
  <arg name="sim_in_stack" default="false"
       doc="load the sim into the stack's nodelet manager (messages by pointer, as sensor driver nodelets in the same manager); false: the sim is a process of its own (messages over TCP)"/>

  <arg name="num_worker_threads" default="0"
       doc="the stack's nodelet manager's worker threads (0: one per CPU)"/>
  <include file="$(find uav_fusion_nav)/launch/sim.launch">
    <arg name="scenario" value="$(arg scenario)"/>
    <arg name="config" value="$(arg config)"/>
    <arg name="seed" value="$(arg seed)"/>
    <arg name="mode" value="$(arg mode)"/>
    <arg name="real_time_factor" value="$(arg real_time_factor)"/>
    <arg name="lidar_rate_hz" value="$(arg lidar_rate_hz)"/>
    <arg name="camera_rate_hz" value="$(arg camera_rate_hz)"/>
    <arg name="odom_rate_hz" value="$(arg odom_rate_hz)"/>
    <arg name="max_episodes" value="$(arg episodes)"/>
    <arg name="episode_log" value="$(arg log_dir)/episodes.jsonl"/>
    <arg name="ns" value="$(arg ns)"/>
    <arg name="manager" value="$(eval 'nav_manager' if sim_in_stack else '')"/>
  </include>
  <!-- The sim's rays are distinct points: no voxel filter, so the bins equal the training ones. -->
  <include if="$(eval planner == 'policy')" file="$(find uav_fusion_nav)/launch/navigation.launch">
    <arg name="ns" value="$(arg ns)"/>
    <arg name="model_dir" value="$(arg model_dir)"/>
    <arg name="config" value="$(arg config)"/>
    <arg name="episode_sync" value="true"/>
    <!-- free mode: the policy decides every trained period on the latest sensor data -->
    <arg name="decision_mode" value="$(eval 'timer' if mode == 'free' else 'sync')"/>
    <arg name="voxel_leaf_m" value="0.0"/>
    <arg name="safety" value="$(arg safety)"/>
    <arg name="safety_resolution_m" value="$(arg safety_resolution_m)"/>
    <arg name="safety_planar" value="$(arg safety_planar)"/>
    <arg name="num_worker_threads" value="$(arg num_worker_threads)"/>
  </include>
  <include unless="$(eval planner == 'policy')" file="$(find uav_fusion_nav)/launch/baselines.launch">
    <arg name="planner" value="$(arg planner)"/>
    <arg name="config" value="$(arg config)"/>
    <arg name="ns" value="$(arg ns)"/>
    <arg name="episode_sync" value="true"/>
    <arg name="decision_mode" value="$(eval 'timer' if mode == 'free' else 'sync')"/>
    <arg name="voxel_leaf_m" value="0.0"/>
    <arg name="safety" value="$(arg safety)"/>
    <arg name="safety_resolution_m" value="$(arg safety_resolution_m)"/>
    <arg name="safety_planar" value="$(arg safety_planar)"/>
    <arg name="num_worker_threads" value="$(arg num_worker_threads)"/>
  </include>
  <node if="$(arg record)" pkg="rosbag" type="record" name="record"
        args="-o $(arg log_dir)/sim_navigation $(arg ns)/episode $(arg ns)/odom $(arg ns)/goal
              $(arg ns)/cmd_vel $(arg ns)/cmd_vel_raw $(arg ns)/decision_stats $(arg ns)/safety_status $(arg ns)/scan_128 /tf /tf_static /clock"/>
</launch>
