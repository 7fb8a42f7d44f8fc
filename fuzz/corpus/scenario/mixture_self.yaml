mixture:
  - {file: fuzz.yaml, weight: 1.0}
