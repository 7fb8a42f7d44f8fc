mixture:
  - {file: !uzz.yaml, weight: 1.0}
