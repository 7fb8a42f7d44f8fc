<library path="lib/libuav_fusion_nav_nodelets">
  <class name="uav_fusion_nav/lidar_downsample" type="uav_fusion_nav::LidarDownsampleNodelet"
         base_class_type="nodelet::Nodelet">
    <description>velodyne_points (PointCloud2) -> scan_128 (LaserScan): height-band crop, NaN/range
      filtering, PCL VoxelGrid, minimum range per angular bin.</description>
  </class>
  <class name="uav_fusion_nav/sim" type="uav_fusion_nav::SimNodelet" base_class_type="nodelet::Nodelet">
    <description>Headless ODE simulator: velodyne_points, depth image + camera_info, odom, tf, goal,
      episode (EpisodeStatus), /clock; takes cmd_vel; reset_episode service. Lockstep or
      free-running.</description>
  </class>
  <class name="uav_fusion_nav/depth_encoder" type="uav_fusion_nav::DepthEncoderNodelet" base_class_type="nodelet::Nodelet">
    <description>Depth image (32FC1 m or 16UC1 mm) -> 4-frame 64 x 64 stack -> TorchScript CNN ->
      depth_features (DepthFeatures).</description>
  </class>
  <class name="uav_fusion_nav/policy" type="uav_fusion_nav::PolicyNodelet" base_class_type="nodelet::Nodelet">
    <description>scan_128 + depth_features + odom + goal -> TorchScript SAC-P actor -> cmd_vel_raw and
      decision_stats; zero velocity on stale inputs.</description>
  </class>
  <class name="uav_fusion_nav/safety_filter" type="uav_fusion_nav::SafetyFilterNodelet" base_class_type="nodelet::Nodelet">
    <description>cmd_vel_raw + velodyne_points (OctoMap) + odom -> cmd_vel and safety_status; nearest
      collision-free command over a rollout horizon, or stop; pass-through when disabled.</description>
  </class>
  <class name="uav_fusion_nav/apf_planner" type="uav_fusion_nav::ApfPlannerNodelet" base_class_type="nodelet::Nodelet">
    <description>scan_128 + odom + goal -> artificial potential field (with tangential escape) ->
      cmd_vel_raw and decision_stats; the APF baseline. Parameters ~sim, ~apf.</description>
  </class>
  <class name="uav_fusion_nav/dwa_planner" type="uav_fusion_nav::DwaPlannerNodelet" base_class_type="nodelet::Nodelet">
    <description>scan_128 + odom + goal -> dynamic window approach (Fox et al. 1997) -> cmd_vel_raw
      and decision_stats; the DWA baseline. Parameters ~sim, ~dwa.</description>
  </class>
</library>
