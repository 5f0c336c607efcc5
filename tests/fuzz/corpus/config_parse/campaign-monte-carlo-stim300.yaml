# The nominal descent with real sensors (deploy/scenarios/nominal-stim300.yaml: STIM300-class IMU,
# laser altimeter, Doppler velocimeter, the ground's handover dispersed by each run's seed), 1000
# Monte Carlo runs with the truth dispersed around what the flight computer's configuration says
# (the model mismatch): engine thrust (1-sigma 1 %) and Isp (0.5 %), dry mass (5 kg), propellant
# loaded (5 kg), the IMU's noise and bias (x0.5 to x2 the datasheet) and the altimeter's bias.
# Pass: the nominal-stim300 limits (2.0 / 0.5 m/s, 12 deg), 20 kg of propellant left, no safe
# mode, a complete recording. Each run flies 900 s of sim time: hours on two cores (see the
# campaign section of services/bench/README.md for the measured rate).
name: monte-carlo-stim300
base: ../scenarios/nominal-stim300.yaml
seed: 300
runs: 1000
timeout_s: 900
dispersions:
  - {field: vehicle.max_thrust_N, dist: normal, sigma: 65}
  - {field: vehicle.isp_s, dist: normal, sigma: 1.6}
  - {field: vehicle.dry_mass_kg, dist: normal, sigma: 5}
  - {field: vehicle.propellant_kg, dist: truncated_normal, sigma: 5, min: 880, max: 900}
  - {field: sensors.imu_noise_scale, dist: truncated_normal, mean: 1.0, sigma: 0.3, min: 0.5, max: 2.0}
  - {field: sensors.imu_bias_scale, dist: truncated_normal, mean: 1.0, sigma: 0.3, min: 0.5, max: 2.0}
  - {field: sensors.altimeter_bias_m, dist: normal, mean: 0.2, sigma: 0.5}
pass:
  propellant_margin_kg: 20
  no_safe_mode: true
  zero_recording_gaps: true
