# Robustness curves (docs/evaluation.md, "Robustness curves"): every method on one scenario while
# one disturbance grows and the others stay at config/sim.yaml's defaults (all off: no wind, no
# delay, no drift, LiDAR noise 0.03 m, depth noise 0.002 m at 1 m, no latency), then all of them
# at once at realistic levels. One eval cell per (axis, level), all methods in it, into
# OUT/cells/AXIS_LEVEL, each cell's records tagged axis, level and unit; then one report cell
# merges them into OUT and draws OUT/robustness_AXIS.png and OUT/robustness.md (and the usual
# summary.csv and tables.md, one table per level).
#
#   uav-fusion-sweep sweeps/robustness.yaml                                 # -> results/robustness
#   uav-fusion-sweep sweeps/robustness.yaml --set methods=apf,dwa --set episodes=20 --set out=OUT
#   uav-fusion-sweep sweeps/robustness.yaml --only 'robustness/wind/*'      # one axis (no report)
#   uav-fusion-eval --report-only --merge OUT/cells/* --out OUT             # redraw the curves
#
# A level is a mapping: `level` (the curve's x, the tag) and `sets`, the level's --sim-set items
# (several keys per level: wind's gusts grow with its mean, drift's yaw walk with its position
# walk). The cells read them as {p.level} and {p.sets} (grid {p: AXIS}), and the report lists
# every cell's output as {AXIS.level} (docs/sweeps.md). Each axis sets its keys at every level,
# the default included, so the level-0 cells of different axes fly the same (default) episodes.
#
# Moving obstacles: the axes `walkers` (a number of walkers at 0.8 m/s) and `walker_speed` (6
# walkers at a speed) fly scenarios/dynamic/levels/walkers_nN.yaml and walkers_vV.yaml in place
# of `scenario` (a sparse static layout with a static path), at T_max dynamic_t_max (140: waiting
# for traffic to pass is allowed); `--set walkers=` and `--set walker_speeds=` (empty) drop them.
workdir: ..
vars:
  methods: [models/sacp_fusion, apf, dwa, oracle]
  scenario: generalization_2
  seeds: [0]
  episodes: 50
  path: in-process              # in-process, ros or both (the oracle runs in-process only)
  out: results/robustness
  wind:                         # wind.mean_mps (m/s), gusts' SD = mean / 3
    - {level: 0, sets: [wind.mean_mps=0, wind.gust_std_mps=0]}
    - {level: 1, sets: [wind.mean_mps=1, wind.gust_std_mps=0.3333]}
    - {level: 2, sets: [wind.mean_mps=2, wind.gust_std_mps=0.6667]}
    - {level: 3, sets: [wind.mean_mps=3, wind.gust_std_mps=1.0]}
    - {level: 4, sets: [wind.mean_mps=4, wind.gust_std_mps=1.3333]}
  delay:                        # uav.command_delay_s (s)
    - {level: 0, sets: [uav.command_delay_s=0]}
    - {level: 0.1, sets: [uav.command_delay_s=0.1]}
    - {level: 0.2, sets: [uav.command_delay_s=0.2]}
    - {level: 0.4, sets: [uav.command_delay_s=0.4]}
  drift:                        # odometry.position_walk_m_sqrt_s; yaw walk 0.01 rad/sqrt(s) x level / 0.1
    - {level: 0, sets: [odometry.position_walk_m_sqrt_s=0, odometry.yaw_walk_rad_sqrt_s=0]}
    - {level: 0.05, sets: [odometry.position_walk_m_sqrt_s=0.05, odometry.yaw_walk_rad_sqrt_s=0.005]}
    - {level: 0.1, sets: [odometry.position_walk_m_sqrt_s=0.1, odometry.yaw_walk_rad_sqrt_s=0.01]}
    - {level: 0.2, sets: [odometry.position_walk_m_sqrt_s=0.2, odometry.yaw_walk_rad_sqrt_s=0.02]}
  lidar_noise:                  # lidar.noise_std_m (m); at the two highest also 0.002 m per m of range
    - {level: 0.03, sets: [lidar.noise_std_m=0.03, lidar.noise_std_per_m=0]}
    - {level: 0.06, sets: [lidar.noise_std_m=0.06, lidar.noise_std_per_m=0]}
    - {level: 0.1, sets: [lidar.noise_std_m=0.1, lidar.noise_std_per_m=0.002]}
    - {level: 0.15, sets: [lidar.noise_std_m=0.15, lidar.noise_std_per_m=0.002]}
  depth_noise:                  # camera.noise_std_at_1m_m (m at 1 m; grows with depth squared)
    - {level: 0.002, sets: [camera.noise_std_at_1m_m=0.002]}
    - {level: 0.01, sets: [camera.noise_std_at_1m_m=0.01]}
    - {level: 0.02, sets: [camera.noise_std_at_1m_m=0.02]}
    - {level: 0.04, sets: [camera.noise_std_at_1m_m=0.04]}
  all:                          # 0: everything at the defaults; 1: everything on, realistic levels
    - level: 0
      sets: [wind.mean_mps=0, wind.gust_std_mps=0, uav.command_delay_s=0,
             odometry.position_walk_m_sqrt_s=0, odometry.yaw_walk_rad_sqrt_s=0,
             lidar.noise_std_m=0.03, camera.noise_std_at_1m_m=0.002, lidar.latency_s=0,
             camera.latency_s=0]
    - level: 1
      sets: [wind.mean_mps=2, wind.gust_std_mps=0.7, uav.command_delay_s=0.1,
             odometry.position_walk_m_sqrt_s=0.05, odometry.yaw_walk_rad_sqrt_s=0.005,
             lidar.noise_std_m=0.05, camera.noise_std_at_1m_m=0.01, lidar.latency_s=0.05,
             camera.latency_s=0.05]
  dynamic: scenarios/dynamic/levels  # the moving-obstacle levels (walkers_nN.yaml, walkers_vV.yaml)
  walkers: [0, 2, 4, 6, 8, 10]  # moving obstacles: this many walkers at 0.8 m/s
  walker_speeds: ["0.2", "0.5", "1.0", "1.5"]  # moving obstacles: 6 walkers at this speed (m/s)
  dynamic_t_max: 140            # T_max of the moving-obstacle cells: waiting for traffic is allowed
defaults:
  kind: eval
  num_cpus: 1
  args: &common                 # the options every eval cell shares; each merges them with <<
    methods: "{methods}"
    scenarios: "{scenario}"
    seeds: "{seeds}"
    episodes: "{episodes}"
    path: "{path}"
    timing_decisions: 0         # decision times are not what this sweep measures
cells:
  - name: "robustness/wind/{p.level}"
    grid: {p: wind}
    args: {<<: *common, sim_set: "{p.sets}", tag: [axis=wind, "level={p.level}", unit=m/s],
           out: "{out}/cells/wind_{p.level}"}
  - name: "robustness/delay/{p.level}"
    grid: {p: delay}
    args: {<<: *common, sim_set: "{p.sets}", tag: [axis=delay, "level={p.level}", unit=s],
           out: "{out}/cells/delay_{p.level}"}
  - name: "robustness/drift/{p.level}"
    grid: {p: drift}
    args: {<<: *common, sim_set: "{p.sets}", tag: [axis=drift, "level={p.level}", "unit=m/sqrt(s)"],
           out: "{out}/cells/drift_{p.level}"}
  - name: "robustness/lidar_noise/{p.level}"
    grid: {p: lidar_noise}
    args: {<<: *common, sim_set: "{p.sets}", tag: [axis=lidar_noise, "level={p.level}", unit=m],
           out: "{out}/cells/lidar_noise_{p.level}"}
  - name: "robustness/depth_noise/{p.level}"
    grid: {p: depth_noise}
    args: {<<: *common, sim_set: "{p.sets}",
           tag: [axis=depth_noise, "level={p.level}", "unit=m at 1 m"],
           out: "{out}/cells/depth_noise_{p.level}"}
  - name: "robustness/all/{p.level}"
    grid: {p: all}
    args: {<<: *common, sim_set: "{p.sets}", tag: [axis=all, "level={p.level}", unit=off/on],
           out: "{out}/cells/all_{p.level}"}
  # moving obstacles: the walkers' scenario files in place of `scenario`, T_max dynamic_t_max
  - name: "robustness/walkers/{n}"
    grid: {n: walkers}
    args: {<<: *common, scenarios: "{dynamic}/walkers_n{n}.yaml",
           sim_set: ["episode.max_decisions={dynamic_t_max}"],
           tag: [axis=walkers, "level={n}", unit=moving obstacles],
           out: "{out}/cells/walkers_{n}"}
  - name: "robustness/walker_speed/{v}"
    grid: {v: walker_speeds}
    args: {<<: *common, scenarios: "{dynamic}/walkers_v{v}.yaml",
           sim_set: ["episode.max_decisions={dynamic_t_max}"],
           tag: [axis=walker_speed, "level={v}", unit=m/s],
           out: "{out}/cells/walker_speed_{v}"}
  - name: robustness/report
    after: ["robustness/*"]
    args:
      report_only: true
      merge: ["{out}/cells/wind_{wind.level}", "{out}/cells/delay_{delay.level}",
              "{out}/cells/drift_{drift.level}", "{out}/cells/lidar_noise_{lidar_noise.level}",
              "{out}/cells/depth_noise_{depth_noise.level}", "{out}/cells/all_{all.level}",
              "{out}/cells/walkers_{walkers}", "{out}/cells/walker_speed_{walker_speeds}"]
      out: "{out}"
