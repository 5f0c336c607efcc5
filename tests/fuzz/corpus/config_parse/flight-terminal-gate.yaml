# The flight computer of the terminal-gate scenarios (deploy/scenarios/terminal-gate.yaml): the
# lander with its STIM300 sensor set, handed over at the terminal gate 1.5 km above a site on the
# equator, with the terminal phase of the benchmarks' terminal descent.
name: terminal-gate
base: lander-stim300.yaml
site:
  lat_deg: 0
  lon_deg: 0.04
guidance:
  terminal_max_descent_mps: 25
  terminal_decel_mps2: 2.0
  terminal_constant_rate_altitude_m: 3
