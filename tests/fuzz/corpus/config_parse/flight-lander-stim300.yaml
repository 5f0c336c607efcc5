# The lander with its flight sensors: a STIM300-class IMU, a laser altimeter and a 4-beam Doppler
# velocimeter. The navigation filter is tuned from their datasheets, never from a scenario's
# error realisation:
# - IMU (Safran STIM300 datasheet): accelerometer velocity random walk 0.06 m/s/sqrt(h), taken
#   as 2 mm/s^2/sqrt(Hz) to cover the scale-factor (300 ppm) and misalignment (1 mrad) errors that
#   appear under thrust; accelerometer turn-on bias 2 mg (calibrated by the filter in free fall
#   before ignition), bias instability 0.05 mg (walk 2e-4); gyro ARW 0.15 deg/sqrt(h), bias after
#   the in-orbit star-tracker calibration 0.3 deg/h (the bias instability), walk 0.01.
# - Altimeter: 0.5 m 1-sigma range noise, bias 0.5 m 1-sigma (its calibration spec; a scenario's
#   unit has its own bias, which the filter is never told).
# - Velocimeter: 5 cm/s 1-sigma per axis, bias 2 cm/s 1-sigma per axis (spec).
name: lander-stim300
base: lander.yaml
sensors:
  imu:
    accel_sigma_mps2: 0.002
    accel_bias_sigma_mps2: 0.02
    accel_bias_walk: 0.0002
    gyro_arw_dpsh: 0.15
    gyro_bias_sigma_dph: 0.3
    gyro_bias_walk: 0.01
  altimeter:
    noise_m: 0.5
    bias_m: 0.5
    max_range_m: 20000
  velocimeter:
    noise_mps: 0.05
    bias_mps: 0.02
guidance:
  max_divert_m: 300
