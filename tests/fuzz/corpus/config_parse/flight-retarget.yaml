# The flight computer's mission file for the retarget scenario: the lander's configuration and the
# landing site loaded before launch.
name: retarget
base: lander.yaml
site:
  lat_deg: 0
  lon_deg: 20
