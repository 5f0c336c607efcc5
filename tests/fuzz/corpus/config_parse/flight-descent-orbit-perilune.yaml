# The flight computer's mission file for the descent-orbit-perilune scenario: the lander's configuration and the
# landing site loaded before launch.
name: descent-orbit-perilune
base: lander.yaml
site:
  lat_deg: 0
  lon_deg: 10
