# A bench spread over two hosts: the lander's (the plant and the sensor emulator, where a CAN
# adapter to the board would be) and the ground's (the flight computer, the monitor, and
# lunar-bench itself). Here the hosts are two network namespaces of one machine joined by a
# veth pair (tests/integration/hosts_test.sh makes them: lunar-lander 10.77.0.1, lunar-ground
# 10.77.0.2, the addresses of deploy/profiles/lunar.xml's lunar_hosts_participant); the bench
# runs in lunar-ground:
#   ip netns exec lunar-ground lunar-bench run SCENARIO --hosts deploy/hosts/netns-example.yaml
# A host's run must exec the command in place (ip netns exec, nsenter), so that the pid the bench
# watches and stops is the service's and its output files are where the bench reads them; ssh
# is neither, so separate machines need a remote launcher (not built yet). The DDS side is
# ready for them: put their addresses in lunar_hosts_participant.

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
