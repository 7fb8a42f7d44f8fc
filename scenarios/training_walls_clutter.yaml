# The broad training distribution with its structured families weighted up and its clutter kept
# (docs/training.md): the same family files as training_broad.yaml, drawn per episode by weight.
# Why: training_structured.yaml (walls 4, rows 3, clutter 2) lifted validation/baffles from 77 to
# 87 % but doubled validation/forest's collision rate (1.7 -> 4.0 %), its clutter share having
# fallen from 30 to 17 %. Here clutter keeps its weight of 3 (25 % of episodes) and open space,
# which every model already flies at 100 %, gives up half of its own: walls + rows 58 %.
# The validation families and the paper's five evaluation scenarios are never in it.
description: broad mixture, walls and rows weighted up, clutter kept
mixture:
  - {file: broad/open.yaml, weight: 0.5}
  - {file: broad/clutter.yaml, weight: 3.0}
  - {file: broad/walls.yaml, weight: 4.0}
  - {file: broad/rows.yaml, weight: 3.0}
  - {file: broad/left_right.yaml, weight: 1.5}
