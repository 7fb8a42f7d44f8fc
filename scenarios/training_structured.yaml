# The broad training distribution with its structured families weighted up (docs/training.md):
# the same family files as training_broad.yaml, drawn per episode by weight. Chosen from the
# shipped model's success on its own training families (1 seed x 100 episodes each, 2026-12-16):
# open 100 %, clutter 99 %, left_right 99 %, walls 89 %, rows 90 % (timeouts in front of a wall or
# a row whose opening lies away from the goal). Weights: walls 2 -> 4, rows 1.5 -> 3, clutter
# 3 -> 2, left_right 2.5 -> 1.5 (walls + rows 35 % -> 61 % of episodes). The validation families
# and the paper's five evaluation scenarios are never in it.
description: broad mixture, walls and rows weighted up
mixture:
  - {file: broad/open.yaml, weight: 1.0}
  - {file: broad/clutter.yaml, weight: 2.0}
  - {file: broad/walls.yaml, weight: 4.0}
  - {file: broad/rows.yaml, weight: 3.0}
  - {file: broad/left_right.yaml, weight: 1.5}
