uav: {dt_s: 0.05}
lidar: {rings: 4}
