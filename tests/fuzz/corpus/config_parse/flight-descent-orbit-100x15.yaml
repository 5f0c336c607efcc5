# The flight computer's mission file for the descent-orbit-100x15 scenario: the lander's configuration and the
# landing site loaded before launch.
name: descent-orbit-100x15
base: lander.yaml
site:
  lat_deg: 0
  lon_deg: -160
