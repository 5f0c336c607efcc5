# A bench spread over two hosts: the lander's (the plant and the sensor emulator, where a CAN
# adapter to the board would be) and the ground's (the flight computer, the monitor, and
# lunar-bench itself). Here the hosts are two network namespaces of one machine joined by a
# veth pair (tests/integration/hosts_test.sh makes them: lunar-lander 10.77.0.1, lunar-ground
# 10.77.0.2, the addresses of deploy/profiles/lunar.xml's lunar_hosts_participant); the bench
# runs in lunar-ground:
#   ip netns exec lunar-ground lunar-bench run SCENARIO --hosts deploy/hosts/netns-example.yaml
# On real machines a host's run is how a command is started there, for example
# [ssh, -tt, lander-pc] (the command must be exec'd, so that the pid the bench watches and stops
# is the service's), with the binaries, the scenario and the profiles at the same paths.

# The participant profile (in --profiles) of every participant of the run, the bench's too.
dds_profile: lunar_hosts_participant

hosts:
  lander:
    run: [ip, netns, exec, lunar-lander]
  ground:
    run: []  # the bench's own host

# Where each service runs (monitor, plant, imu, guidance, can-bridge); one not named runs on the
# bench's own host.
services:
  plant: lander
  imu: lander
  guidance: ground
  monitor: ground
