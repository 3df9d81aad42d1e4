# Stand-in for the real config/smoke.yaml while the main workflow is being written.
study:
  name: mock-smoke
cases: [A, B, C]
ranks: 2
