# The smoke campaign (part of the test suite, tests/integration/campaign_test.sh): ten short flights
# from the terminal gate, two engines (the design thrust, and 3 % short of what the flight
# computer believes) times five Monte Carlo draws of the handover state, the engine's Isp, the dry
# mass and the altimeter's bias. Every run must land within the limits with 50 kg to spare, no
# safe mode and a complete recording.
name: smoke
base: ../scenarios/terminal-gate.yaml
seed: 2026
runs: 5
sweep:
  - {field: vehicle.max_thrust_N, values: [6500, 6305]}
dispersions:
  - {field: start.altitude_m, dist: truncated_normal, sigma: 30, min: 1400, max: 1600}
  - {field: start.speed_mps, dist: normal, sigma: 1.0}
  - {field: vehicle.isp_s, dist: normal, sigma: 2.0}
  - {field: vehicle.dry_mass_kg, dist: uniform, delta: 10}
  - {field: sensors.altimeter_bias_m, dist: uniform, min: -1.0, max: 1.0}
limits:
  vertical_speed_mps: 2.0
  horizontal_speed_mps: 0.5
  tilt_deg: 12
pass:
  propellant_margin_kg: 50
  no_safe_mode: true
  zero_recording_gaps: true
