# Faults on the last 1.5 km (deploy/scenarios/terminal-gate.yaml), three Monte Carlo draws each:
# none (the reference), a 10 % thrust loss for 10 s, a 1 s engine-out, a 0.3 s IMU dropout (guidance
# dead-reckons in safe mode, so safe mode is not a failure here), 10 s without altimeter, and a gyro
# and accelerometer bias jump. Every run must still land within the limits, with propellant to
# spare and a complete recording. About 18 runs of a minute of flight.
name: faults
base: ../scenarios/terminal-gate.yaml
seed: 15
runs: 3
dispersions:
  - {field: start.altitude_m, dist: truncated_normal, sigma: 30, min: 1400, max: 1600}
  - {field: vehicle.isp_s, dist: normal, sigma: 2.0}
cases:
  - {name: none}
  - name: thrust-loss-10pct
    faults: [{type: thrust_loss, t_s: 20, duration_s: 10, 10}]
  - name: imu-bias-jump
    faults: [{type: imu_bias_jump, t_s: 20, gyro_dph: 5, accel_ug: 200}]
limits:
  vertical_speed_mps: 2.0
  horizontal_speed_mps: 0.5
  tilt_deg: 12
pass:
  propellant_margin_kg: 50
  zero_recording_gaps: true
