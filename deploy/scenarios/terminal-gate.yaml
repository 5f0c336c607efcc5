# The last 1.5 km: the lander handed over at the terminal gate (40 m/s, descending 10 deg below
# the horizontal, a site 1.2 km ahead) with real sensors in range: a STIM300-class IMU, a laser
# altimeter and a Doppler velocimeter. About 60 s of flight: the short base of
# campaigns (deploy/campaigns/smoke.yaml) and of quick closed-loop checks.
name: terminal-gate
seed: 1
duration_s: 120
flight: ../flight/terminal-gate.yaml  # the flight computer's own configuration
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
  imu: stim300
  imu_gyro_calibrated_bias_dph: 0.3
  altimeter_max_range_m: 20000
  altimeter_noise_m: 0.5
  altimeter_bias_m: 0.2
  altimeter_dropout_probability: 0.01
  velocimeter_max_range_m: 10000
  velocimeter_noise_mps: 0.05
  velocimeter_bias_mps: 0.01
  velocimeter_dropout_probability: 0.01
  velocimeter_beams: 4
handover:
  position_sigma_m: 5
  velocity_sigma_mps: 0.05
  attitude_sigma_deg: 0.02
commands:
  - {t_s: 1, command: arm}
  - {t_s: 2, command: descend}
limits:
  vertical_speed_mps: 2.0
  horizontal_speed_mps: 0.5
  tilt_deg: 12
crash:
  vertical_speed_mps: 3
  horizontal_speed_mps: 2
  tilt_deg: 15
