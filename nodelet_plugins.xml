<library path="lib/libuav_fusion_nav_nodelets">
  <class name="uav_fusion_nav/lidar_downsample" type="uav_fusion_nav::LidarDownsampleNodelet"
         base_class_type="nodelet::Nodelet">
    <description>velodyne_points (PointCloud2) -> scan_128 (LaserScan): height-band crop, NaN/range
      filtering, PCL VoxelGrid, minimum range per angular bin.</description>
  </class>
</library>
