<launch>
  <!-- The headless simulator alone (no rviz). Publishes velodyne_points, camera/depth/*, odom, tf,
       goal, episode and /clock; takes cmd_vel; service reset_episode. See docs/simulator.md. -->
  <arg name="scenario" default="training" doc="scenario name in scenarios/ or a path to a scenario file"/>
  <arg name="seed" default="0" doc="episode generator seed"/>
  <arg name="episode_index" default="0" doc="first episode index"/>
  <arg name="mode" default="lockstep" doc="lockstep: one decision per cmd_vel; free: physics and sensors at their rates, at real_time_factor"/>
  <arg name="real_time_factor" default="1.0" doc="free mode: sim seconds per wall second"/>
  <arg name="lidar_rate_hz" default="10.0" doc="free mode: point clouds per sim second (Hz)"/>
  <arg name="camera_rate_hz" default="30.0" doc="free mode: depth images per sim second (Hz)"/>
  <arg name="odom_rate_hz" default="50.0" doc="free mode: odometry (and odom -> base_link) per sim second (Hz)"/>
  <arg name="max_episodes" default="0" doc="shut down after this many episodes (0: never)"/>
  <arg name="episode_log" default="" doc="JSONL file, one line per finished episode (empty: none)"/>
  <arg name="config" default="$(find uav_fusion_nav)/config/sim.yaml" doc="simulator parameters"/>
  <arg name="ns" default="uav" doc="namespace of the UAV's topics"/>
  <arg name="manager" default=""
       doc="nodelet manager (in ns) to load the sim into, sharing messages with the stack by pointer as a sensor driver nodelet would; empty: a process of its own"/>

  <param name="/use_sim_time" value="true"/>
  <group ns="$(arg ns)">
    <node pkg="nodelet" type="nodelet" name="sim" args="$(eval 'standalone uav_fusion_nav/sim' if manager == '' else 'load uav_fusion_nav/sim ' + manager)"
          output="screen" required="true">
      <rosparam command="load" file="$(arg config)" ns="sim"/>
      <param name="scenario" value="$(arg scenario)"/>
      <param name="seed" value="$(arg seed)"/>
      <param name="episode_index" value="$(arg episode_index)"/>
      <param name="mode" value="$(arg mode)"/>
      <param name="real_time_factor" value="$(arg real_time_factor)"/>
      <param name="lidar_rate_hz" value="$(arg lidar_rate_hz)"/>
      <param name="camera_rate_hz" value="$(arg camera_rate_hz)"/>
      <param name="odom_rate_hz" value="$(arg odom_rate_hz)"/>
      <param name="max_episodes" value="$(arg max_episodes)"/>
      <param name="episode_log" value="$(arg episode_log)"/>
    </node>
  </group>
</launch>
