# The benchmarks' short closed-loop flight: the hil tests' terminal descent
# (tests/hil/scenarios/terminal.yaml: 1.5 km at 40 m/s to a vertical touchdown at 80 s, ideal
# sensors) at the nominal scenario's rates (5 ms bus step, 200 Hz IMU, 20 Hz altimeter and
# velocimeter, 50 Hz guidance): 16,030 bus steps, a few seconds on the lockstep bench.
name: terminal-5ms
seed: 1
duration_s: 120
flight: ../flight/terminal-5ms.yaml
moon:
  rotation: true
vehicle:
  name: lander
  dry_mass_kg: 700
  propellant_kg: 900
  max_thrust_N: 6500
  isp_s: 320
  throttle_min: 0.1
  throttle_max: 1.0
  max_slew_rate_dps: 20
  slew_time_constant_s: 0.2
start:
  altitude_m: 1500
  speed_mps: 40
  alpha_deg: 100
  lat_deg: 0
  lon_deg: 0
  heading_deg: 90
site:
  lat_deg: 0
  lon_deg: 0.04
rates:
  bus_step_ms: 5
  plant_hz: 1000
  imu_hz: 200
  altimeter_hz: 20
  velocimeter_hz: 20
  guidance_hz: 50
sensors:
  imu: ideal
commands:
  - {t_s: 1, command: arm}
  - {t_s: 2, command: descend}
