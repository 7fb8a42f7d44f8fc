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
</library>
