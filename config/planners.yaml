# Classical baselines (docs/baselines.md): parameters of the C++ APF and DWA planners, with units
# in the names. Read by the apf_planner / dwa_planner nodelets (as ROS parameters ~apf, ~dwa) and
# by the Python access (uav_fusion_nav_sim.Planner); one core parser each, unknown keys are errors.
# Tuned on the training distribution only (scripts/tune_planners.py: best of 30 random trials x 120
# training episodes, docs/baselines.md); UAV limits come from sim.yaml.
apf:
  k_att: 1.0                 # attractive pull (unit vector to the goal, times this)
  k_rep: 0.087               # m^2, Khatib repulsion gain
  k_tan: 2.918               # tangential escape share of each repulsion (0: plain APF)
  influence_m: 3.203         # clearance beyond which a return does not repel
  safety_distance_m: 1.093   # clearance is measured from here (the sim's collision distance d_coll)
  min_clearance_m: 0.05      # floor of the clearance in the repulsion (bounds the force)
  k_w: 3.432                 # 1/s, yaw rate per radian of heading error
  slow_distance_m: 1.116     # clearance ahead over which the speed ramps down to zero
  front_half_angle_rad: 0.8  # the sector counted as "ahead"
  tie_angle_rad: 0.3         # tangents within this of square to the goal share one sense
dwa:
  v_samples: 7               # grid over the dynamic window's speeds
  w_samples: 15              # grid over its yaw rates
  horizon_s: 2.107           # rollout of each candidate (heading and safety)
  v_min_mps: 0.0             # no reversing
  heading_weight: 0.874
  clearance_weight: 1.101
  velocity_weight: 0.896
  safety_distance_m: 1.091   # closer than this to a return counts as a collision (d_coll)
  clearance_cap_m: 3.681     # free travel along an arc that scores the maximum
  arc_step_m: 0.1            # spacing of the arc samples checked
