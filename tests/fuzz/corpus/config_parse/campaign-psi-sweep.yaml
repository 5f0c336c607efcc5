# The seed paper's crossing angles: its open-loop gravity turn (deploy/scenarios/paper-open-loop.yaml,
# Table 1: 100 km, 1688 m/s, horizontal, N = 3 m/s^2 in the paper's constant gravity) flown with the
# velocity turned psi = 0, 0.1, 0.5, 5, 10, 15, 20 and 25 deg away from the direction to the site.
# Each run must follow the descent library's numerical solution within the scenario's 0.1 % (its
# trajectory_error_pct limit) and end as the paper's does, with no touchdown.
name: psi-sweep
base: ../scenarios/paper-open-loop.yaml
seed: 1
sweep:
  - {field: psi_deg, values: [0, 0.1, 0.5, 5, 10, 15, 20, 25]}
