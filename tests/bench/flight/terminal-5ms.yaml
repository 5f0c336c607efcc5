# The flight computer of the benchmarks' terminal descent (tests/bench/scenarios/terminal-5ms.yaml):
# the hil tests' configuration (tests/hil/flight/terminal.yaml) at the nominal rates.
name: terminal-5ms
base: ../../../deploy/flight/lander.yaml
rates:
  imu_hz: 200
  altimeter_hz: 20
  velocimeter_hz: 20
  guidance_hz: 50
site:
  lat_deg: 0
  lon_deg: 0.04
guidance:
  terminal_max_descent_mps: 25
  terminal_decel_mps2: 2.0
  terminal_constant_rate_altitude_m: 3
