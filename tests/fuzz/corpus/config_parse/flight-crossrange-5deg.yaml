# The flight computer's mission file for the crossrange-5deg scenario: the lander's configuration and the
# landing site loaded before launch.
name: crossrange-5deg
base: lander.yaml
site:
  lat_deg: 1.45
  lon_deg: 20
