<launch>
  <!-- A classical planner nodelet (planner:=apf|dwa) drives the sim in lockstep to the goal in an
       easy scenario, through baselines.launch with the safety filter as a pass-through. -->
  <arg name="planner"/>
  <include file="$(find uav_fusion_nav)/launch/sim.launch">
    <arg name="scenario" value="$(find uav_fusion_nav)/test/data/easy.yaml"/>
    <arg name="max_episodes" value="0"/>
  </include>
  <include file="$(find uav_fusion_nav)/launch/baselines.launch">
    <arg name="planner" value="$(arg planner)"/>
    <arg name="voxel_leaf_m" value="0.0"/>
    <arg name="safety" value="false"/>
  </include>
  <param name="uav/expected_planner" value="$(arg planner)"/>
  <test test-name="$(arg planner)_planner_to_goal" pkg="uav_fusion_nav" type="test_planner_nodelet.py"
        ns="uav" time-limit="120.0"/>
</launch>
