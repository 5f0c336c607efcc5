# The paper's open-loop case: the flight software flies a constant thrust/mass gravity turn from
# ignition at t = 0 (N = 4 m/s^2, beta = 0) until the speed is below 1 m/s, with the paper's
# constant-gravity Moon model (g = 1.623 m/s^2, no rotation).
name: paper-open-loop
base: lander.yaml
moon:
  rotation: false
  paper_mode: true
  paper_g_mps2: 1.623
vehicle:
  max_thrust_N: 10000
rates:
  guidance_hz: 200
site:
  lat_deg: 0
  lon_deg: 15
guidance:
  mode: open_loop
  ignition_time_s: 0
  braking_thrust_to_mass_mps2: 4.0
  open_loop_stop_speed_mps: 1.0
  terminal_speed_mps: 0
