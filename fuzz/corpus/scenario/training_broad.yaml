# The broad training distribution (docs/training.md): a mixture of the families in broad/, one
# drawn per episode by weight. Every layout is feasible: each family rejects layouts whose
# shortest path keeping 1.15 m from obstacles is missing or longer than 24 m. The validation
# families (scenarios/validation/) and the paper's five evaluation scenarios are never in it.
description: broad mixture of open, clutter, walls, rows and left-to-right families
mixture:
  - {file: broad/open.yaml, weight: 1.0}
  - {file: broad/clutter.yaml, weight: 3.0}
  - {file: broad/walls.yaml, weight: 2.0}
  - {file: broad/rows.yaml, weight: 1.5}
  - {file: broad/left_right.yaml, weight: 2.5}
