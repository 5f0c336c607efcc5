# The flight computer's mission file for the scenarios flown with real sensors: the lander with
# its STIM300 sensor set, site on the equator 20 deg east.
name: nominal-stim300
base: lander-stim300.yaml
site:
  lat_deg: 0
  lon_deg: 20
