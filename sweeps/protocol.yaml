# scripts/run_protocol.sh as a grid: the paper's comparative and generalization protocol
# (docs/evaluation.md) for one method, missions 1-3 and generalization 1-2, 3 seeds x 100
# episodes, in-process. One cell per scenario (all seeds, so decision times are measured on seed
# 0 as the script does) into OUT/cells/SCENARIO, then one report cell that merges them into OUT:
# OUT/episodes.jsonl holds the script's episodes in the script's order.
#
#   uav-fusion-sweep sweeps/protocol.yaml --set method=apf --set out=results/protocol_apf
#   uav-fusion-sweep sweeps/protocol.yaml --set method=models/sacp_fusion --set out=results/sacp
#   uav-fusion-sweep sweeps/protocol.yaml --set path=ros ...      # through the ROS stack
workdir: ..
vars:
  method: models/sacp_fusion     # apf, dwa, oracle or an exported model directory
  out: results/protocol
  scenarios: [mission_1, mission_2, mission_3, generalization_1, generalization_2]
  seeds: [0, 1, 2]
  episodes: 100
  path: in-process               # in-process, ros or both (ROS cells: docs/sweeps.md)
cells:
  - name: "protocol/{scenario}"
    kind: eval
    grid: {scenario: scenarios}
    args:
      methods: "{method}"
      out: "{out}/cells/{scenario}"
      seeds: "{seeds}"
      episodes: "{episodes}"
      scenarios: "{scenario}"
      path: "{path}"
  - name: protocol/report
    kind: eval
    after: ["protocol/{scenarios}"]
    args:
      report_only: true
      merge: ["{out}/cells/{scenarios}"]
      out: "{out}"
