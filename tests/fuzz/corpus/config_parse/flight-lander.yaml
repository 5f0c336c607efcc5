# The lander's flight software configuration: everything the flight computer may know, as its
# designers wrote it down, and nothing of the world it flies in (no truth vehicle, no sensor error
# realisation, no seed, no initial state: that arrives as the HandoverState message). The
# guidance core's Config is built from this file alone (services/guidance/README.md); a mission
# file names it as `base:` and adds the landing site.
#
# This set is tuned for ideal sensors (exact increments, an exact handover): the navigation
# filter's process noise is a small floor.
name: lander
moon:  # the flight software's gravity and rotation model (IAU mean radius, LP-class mu)
  mu_m3ps2: 4.9028e12
  radius_m: 1737400
  rotation: true
  rotation_rate_radps: 2.6616995e-6
vehicle:  # design values: the truth vehicle of a scenario may differ
  dry_mass_kg: 700
  propellant_kg: 900
  max_thrust_N: 6500
  isp_s: 320
  throttle_min: 0.1
  throttle_max: 1.0
  thrust_time_constant_s: 0
rates:  # what the flight software expects of its sensors and runs at (the bench must deliver it)
  imu_hz: 200
  altimeter_hz: 20
  velocimeter_hz: 20
  guidance_hz: 50
sensors:  # the specifications the navigation filter was tuned for
  imu:
    accel_sigma_mps2: 0.001    # accelerometer error density [m/s^2/sqrt(Hz)]
    accel_bias_sigma_mps2: 0   # turn-on bias, 1-sigma per axis
    accel_bias_walk: 1.0e-6    # [m/s^2/sqrt(s)]
    gyro_arw_dpsh: 0.01        # angle random walk [deg/sqrt(h)]
    gyro_bias_sigma_dph: 0     # turn-on bias left after the in-orbit calibration [deg/h]
    gyro_bias_walk: 0          # [deg/h/sqrt(s)]
  altimeter:
    noise_m: 0
    bias_m: 0
    max_range_m: 20000
  velocimeter:
    noise_mps: 0
    bias_mps: 0
navigation:
  zero_g_calibration: true
guidance:
  mode: closed_loop
  predictor: analytical
  gate_altitude_m: 500
  gate_speed_mps: 30
  throttle_margin: 0.85
  terminal_decel_mps2: 0.8
  terminal_max_descent_mps: 15
  velocity_gain_per_s: 1.0
  touchdown_speed_mps: 0.6
  # The last 10 m at the touchdown speed (Apollo's P66, Chang'e's slow descent): an altitude error
  # of metres (an altimeter bias the filter does not know) no longer changes the speed at contact.
  terminal_constant_rate_altitude_m: 10
