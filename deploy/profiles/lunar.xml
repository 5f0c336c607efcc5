<?xml version="1.0" encoding="UTF-8" ?>
<!--
  Fast DDS 2.9 profiles of the lunar HIL bench. All QoS lives here, chosen by profile name.

  Default participant: UDPv4 bound to 127.0.0.1 only, plus shared memory; discovery by unicast to
  the initial peer 127.0.0.1 (no multicast: the metatraffic unicast locator is set, so Fast DDS
  creates no multicast locator). User data has no locator list of its own: Fast DDS then gives
  each participant one locator per transport (shared memory, and UDP on the whitelisted
  127.0.0.1), and peers on one host exchange samples through shared memory. (A UDP-only
  default unicast list, as before, sent every sample through the loopback socket: the raw
  ping-pong's round trip was 119 us on UDP against 92 us on shared memory, and the lockstep
  bench 14.5x against 16.6x real time; tests/bench/README.md.) No packet of the bench leaves through any other interface
  (tests/integration/network_isolation_test.sh proves it).
  maxInitialPeersRange 32: a peer probes participant ids 0-31 on 127.0.0.1 (the default, 4, is fewer
  than the participants of one bench plus its tools).
  Reliable writers send a heartbeat every 100 ms (default 3 s), so acknowledgements, and with them
  a writer's flush at the end of a run, take at most that long.
-->
<dds xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <profiles>
    <transport_descriptors>
      <transport_descriptor>
        <transport_id>lunar_udp_loopback</transport_id>
        <type>UDPv4</type>
        <maxInitialPeersRange>32</maxInitialPeersRange>
        <interfaceWhiteList>
          <address>127.0.0.1</address>
        </interfaceWhiteList>
      </transport_descriptor>
      <transport_descriptor>
        <transport_id>lunar_shm</transport_id>
        <type>SHM</type>
        <maxInitialPeersRange>32</maxInitialPeersRange>
        <!-- A participant's segment 16 MiB and its port 16384 messages (defaults 512 KiB, 512).
             The monitor receives every sample, some 20000 a second in lockstep: a default port
             overflows when a busy core holds its reader back for 25 ms, and each lost sample
             waits for a repair (at most 256 a heartbeat) while the writers' histories fill.
             Beside a second bench (descent-orbit-100x15), the defaults failed 1 run of 4 on a
             refused write and ran another at 15x; these sizes landed 4 of 4 at 20-27x
             (tests/bench/README.md). Pages are touched only as used. -->
        <segment_size>16777216</segment_size>
        <port_queue_capacity>16384</port_queue_capacity>
      </transport_descriptor>
      <!-- The recorder's and the supervisor's: UDP on 127.0.0.1 only, with a 4 MiB receive
           buffer (the monitor takes some 20000 samples a second in lockstep). The kernel bounds
           it by net.core.rmem_max (212992 bytes on a stock Debian 12): deploy/setup.sh raises
           that to 4 MiB. A smaller buffer loses nothing (the readers are reliable) but makes
           repairs. See lunar_monitor_participant. -->
      <transport_descriptor>
        <transport_id>lunar_udp_loopback_recorder</transport_id>
        <type>UDPv4</type>
        <maxInitialPeersRange>32</maxInitialPeersRange>
        <receiveBufferSize>4194304</receiveBufferSize>
        <interfaceWhiteList>
          <address>127.0.0.1</address>
        </interfaceWhiteList>
      </transport_descriptor>
      <!-- A bench spread over hosts (lunar-bench run --hosts FILE, deploy/hosts/): UDP only, on
           the hosts' own addresses. Every host's address is in the white list: Fast DDS keeps
           those that are a local interface's (each host binds its own; one profile serves all),
           and not 127.0.0.1 (a peer's locator on loopback would point at the receiver's own
           host). No shared-memory transport: processes on one machine in two network namespaces
           would otherwise meet through /dev/shm instead of the wire between them
           (integration.hosts checks that every command and IMU sample crossed the veth). The
           addresses are those of integration.hosts' two network namespaces, lander 10.77.0.1
           and ground 10.77.0.2 (tests/integration/hosts_test.sh): put your hosts' here and in
           lunar_hosts_participant's initial peers. -->
      <transport_descriptor>
        <transport_id>lunar_udp_hosts</transport_id>
        <type>UDPv4</type>
        <maxInitialPeersRange>32</maxInitialPeersRange>
        <receiveBufferSize>4194304</receiveBufferSize>
        <interfaceWhiteList>
          <address>10.77.0.1</address>
          <address>10.77.0.2</address>
        </interfaceWhiteList>
      </transport_descriptor>
    </transport_descriptors>

    <participant profile_name="lunar_participant" is_default_profile="true">
      <rtps>
        <useBuiltinTransports>false</useBuiltinTransports>
        <userTransports>
          <transport_id>lunar_shm</transport_id>
          <transport_id>lunar_udp_loopback</transport_id>
        </userTransports>
        <builtin>
          <discovery_config>
            <leaseDuration><sec>10</sec></leaseDuration>
            <leaseAnnouncement><sec>1</sec></leaseAnnouncement>
            <initialAnnouncements>
              <count>10</count>
              <period><nanosec>100000000</nanosec></period>
            </initialAnnouncements>
          </discovery_config>
          <metatrafficUnicastLocatorList>
            <locator><udpv4><address>127.0.0.1</address></udpv4></locator>
          </metatrafficUnicastLocatorList>
          <initialPeersList>
            <locator><udpv4><address>127.0.0.1</address></udpv4></locator>
          </initialPeersList>
        </builtin>
      </rtps>
    </participant>

    <!-- The monitor (the recorder) and the bench (the supervisor) have no shared-memory port, and
         the profiles they use (record, control, heartbeat, telemetry and real-time readers,
         control and heartbeat writers) have data sharing OFF: Fast DDS shares the samples of an
         unkeyed type through a shared-memory segment per reader whose notification mutex the
         writers lock, the same hazard (a killed monitor's reader segment made the flight
         computer's writer wait 10 s and die of that exception, integration.restart).
         Fast DDS 2.9's shared-memory port is guarded by an interprocess mutex that is not robust:
         a writer killed (SIGKILL) or stopped (SIGSTOP) while it pushes into a reader's port
         holds that mutex, and whoever locks it next waits 10 s and gets an exception ("Interprocess
         mutex timeout when locking. Possible deadlock: owner died without unlocking?"). Seen
         here: the monitor's listening thread died of it when the plant was killed (its recording
         cut short), and the bench's look was held while a stopped flight computer held a port, so
         the plant's lockstep timeout came before the bench named the stalled one. Over UDP no
         other process can hold anything of theirs; the lockstep's critical path (plant, sensor
         emulator, flight computer) stays on shared memory. What it costs: tests/bench/README.md
         ("The recorder over UDP"). -->
    <participant profile_name="lunar_monitor_participant">
      <rtps>
        <useBuiltinTransports>false</useBuiltinTransports>
        <userTransports>
          <transport_id>lunar_udp_loopback_recorder</transport_id>
        </userTransports>
        <builtin>
          <discovery_config>
            <leaseDuration><sec>10</sec></leaseDuration>
            <leaseAnnouncement><sec>1</sec></leaseAnnouncement>
            <initialAnnouncements>
              <count>10</count>
              <period><nanosec>100000000</nanosec></period>
            </initialAnnouncements>
          </discovery_config>
          <metatrafficUnicastLocatorList>
            <locator><udpv4><address>127.0.0.1</address></udpv4></locator>
          </metatrafficUnicastLocatorList>
          <initialPeersList>
            <locator><udpv4><address>127.0.0.1</address></udpv4></locator>
          </initialPeersList>
        </builtin>
      </rtps>
    </participant>

    <!-- The bench's own: see lunar_monitor_participant. -->
    <participant profile_name="lunar_bench_participant">
      <rtps>
        <useBuiltinTransports>false</useBuiltinTransports>
        <userTransports>
          <transport_id>lunar_udp_loopback_recorder</transport_id>
        </userTransports>
        <builtin>
          <discovery_config>
            <leaseDuration><sec>10</sec></leaseDuration>
            <leaseAnnouncement><sec>1</sec></leaseAnnouncement>
            <initialAnnouncements>
              <count>10</count>
              <period><nanosec>100000000</nanosec></period>
            </initialAnnouncements>
          </discovery_config>
          <metatrafficUnicastLocatorList>
            <locator><udpv4><address>127.0.0.1</address></udpv4></locator>
          </metatrafficUnicastLocatorList>
          <initialPeersList>
            <locator><udpv4><address>127.0.0.1</address></udpv4></locator>
          </initialPeersList>
        </builtin>
      </rtps>
    </participant>

    <!-- Every participant of a bench spread over hosts (lunar-bench run --hosts FILE gives it to
         each service with --dds-profile, and takes it itself): discovery by unicast to every
         host's address (the metatraffic locator without an address is expanded to the white
         list's local ones, so no multicast locator exists), user data on the same. -->
    <participant profile_name="lunar_hosts_participant">
      <rtps>
        <useBuiltinTransports>false</useBuiltinTransports>
        <userTransports>
          <transport_id>lunar_udp_hosts</transport_id>
        </userTransports>
        <builtin>
          <discovery_config>
            <leaseDuration><sec>10</sec></leaseDuration>
            <leaseAnnouncement><sec>1</sec></leaseAnnouncement>
            <initialAnnouncements>
              <count>10</count>
              <period><nanosec>100000000</nanosec></period>
            </initialAnnouncements>
          </discovery_config>
          <metatrafficUnicastLocatorList>
            <locator><udpv4><address>0.0.0.0</address></udpv4></locator>
          </metatrafficUnicastLocatorList>
          <initialPeersList>
            <locator><udpv4><address>10.77.0.1</address></udpv4></locator>
            <locator><udpv4><address>10.77.0.2</address></udpv4></locator>
          </initialPeersList>
        </builtin>
      </rtps>
    </participant>

    <!-- Lockstep samples: nothing may be lost, the writer blocks rather than drop. -->
    <data_writer profile_name="lunar_lockstep_writer">
      <qos>
        <reliability><kind>RELIABLE</kind><max_blocking_time><sec>30</sec></max_blocking_time></reliability>
        <durability><kind>VOLATILE</kind></durability>
        <publishMode><kind>SYNCHRONOUS</kind></publishMode>
      </qos>
      <topic>
        <historyQos><kind>KEEP_ALL</kind></historyQos>
        <resourceLimitsQos>
          <max_samples>80000</max_samples>
          <max_instances>4</max_instances>
          <max_samples_per_instance>20000</max_samples_per_instance>
          <allocated_samples>256</allocated_samples>
        </resourceLimitsQos>
      </topic>
      <historyMemoryPolicy>PREALLOCATED_WITH_REALLOC</historyMemoryPolicy>
      <!-- nackSupressionDuration 10 ms (default 0): Fast DDS arms a nack-supression timer per
           matched reader on every write; at 0 it fires at once, so every write woke the
           participant's event thread once per reader. Armed for 10 ms it absorbs the writes in
           between (an ACKNACK of a sample younger than 10 ms is answered after the timer; on
           shared memory nothing is lost in practice). Lockstep 31.8x -> 43.3x real time, CPU
           per run -28%: tests/bench/README.md. -->
      <times>
        <heartbeatPeriod><sec>0</sec><nanosec>100000000</nanosec></heartbeatPeriod>
        <nackSupressionDuration><sec>0</sec><nanosec>10000000</nanosec></nackSupressionDuration>
      </times>
    </data_writer>
    <data_reader profile_name="lunar_lockstep_reader">
      <qos>
        <reliability><kind>RELIABLE</kind></reliability>
        <durability><kind>VOLATILE</kind></durability>
      </qos>
      <topic>
        <historyQos><kind>KEEP_ALL</kind></historyQos>
        <resourceLimitsQos>
          <max_samples>80000</max_samples>
          <max_instances>4</max_instances>
          <max_samples_per_instance>20000</max_samples_per_instance>
          <allocated_samples>256</allocated_samples>
        </resourceLimitsQos>
      </topic>
      <historyMemoryPolicy>PREALLOCATED_WITH_REALLOC</historyMemoryPolicy>
    </data_reader>

    <!-- Real time: the control loop's readers (lunar_realtime_reader) are best effort, the newest
         sample matters and a late one is worthless; the writers are reliable with a history of
         KEEP_LAST 1000 (5 s of the fastest topic, 200 Hz) so that the recorder's reliable readers
         (lunar_record_reader) get every sample even when the monitor falls behind for a while
         (integration.realtime_recording stops it for 1.5 s). KEEP_LAST: a write never blocks; a
         best-effort reader is never waited for. A lost sample is repaired after the next
         heartbeat (100 ms). -->
    <data_writer profile_name="lunar_realtime_writer">
      <qos>
        <reliability><kind>RELIABLE</kind><max_blocking_time><sec>0</sec><nanosec>10000000</nanosec></max_blocking_time></reliability>
        <durability><kind>VOLATILE</kind></durability>
      </qos>
      <topic>
        <historyQos><kind>KEEP_LAST</kind><depth>1000</depth></historyQos>
        <resourceLimitsQos>
          <max_samples>4000</max_samples>
          <max_instances>4</max_instances>
          <max_samples_per_instance>1000</max_samples_per_instance>
          <allocated_samples>64</allocated_samples>
        </resourceLimitsQos>
      </topic>
      <historyMemoryPolicy>PREALLOCATED_WITH_REALLOC</historyMemoryPolicy>
      <times>
        <heartbeatPeriod><sec>0</sec><nanosec>100000000</nanosec></heartbeatPeriod>
      </times>
    </data_writer>
    <data_reader profile_name="lunar_realtime_reader">
      <qos>
        <reliability><kind>BEST_EFFORT</kind></reliability>
        <durability><kind>VOLATILE</kind></durability>
        <data_sharing><kind>OFF</kind></data_sharing>
      </qos>
      <topic><historyQos><kind>KEEP_LAST</kind><depth>64</depth></historyQos></topic>
    </data_reader>

    <!-- Commands and control: reliable; a late joiner gets the last commands. -->
    <data_writer profile_name="lunar_control_writer">
      <qos>
        <reliability><kind>RELIABLE</kind><max_blocking_time><sec>5</sec></max_blocking_time></reliability>
        <durability><kind>TRANSIENT_LOCAL</kind></durability>
        <data_sharing><kind>OFF</kind></data_sharing>
      </qos>
      <topic><historyQos><kind>KEEP_LAST</kind><depth>32</depth></historyQos></topic>
      <times><heartbeatPeriod><sec>0</sec><nanosec>100000000</nanosec></heartbeatPeriod></times>
    </data_writer>
    <data_reader profile_name="lunar_control_reader">
      <qos>
        <reliability><kind>RELIABLE</kind></reliability>
        <durability><kind>TRANSIENT_LOCAL</kind></durability>
        <data_sharing><kind>OFF</kind></data_sharing>
      </qos>
      <topic><historyQos><kind>KEEP_LAST</kind><depth>32</depth></historyQos></topic>
    </data_reader>

    <!-- Heartbeats: the latest per process. -->
    <data_writer profile_name="lunar_heartbeat_writer">
      <qos>
        <reliability><kind>RELIABLE</kind><max_blocking_time><sec>1</sec></max_blocking_time></reliability>
        <durability><kind>TRANSIENT_LOCAL</kind></durability>
        <data_sharing><kind>OFF</kind></data_sharing>
      </qos>
      <topic><historyQos><kind>KEEP_LAST</kind><depth>1</depth></historyQos></topic>
      <times><heartbeatPeriod><sec>0</sec><nanosec>100000000</nanosec></heartbeatPeriod></times>
    </data_writer>
    <data_reader profile_name="lunar_heartbeat_reader">
      <qos>
        <reliability><kind>RELIABLE</kind></reliability>
        <durability><kind>TRANSIENT_LOCAL</kind></durability>
        <data_sharing><kind>OFF</kind></data_sharing>
      </qos>
      <topic><historyQos><kind>KEEP_LAST</kind><depth>8</depth></historyQos></topic>
    </data_reader>

    <!-- Telemetry view (bench progress line): take what comes, never slow the writer. -->
    <data_reader profile_name="lunar_telemetry_reader">
      <qos>
        <reliability><kind>BEST_EFFORT</kind></reliability>
        <durability><kind>VOLATILE</kind></durability>
        <data_sharing><kind>OFF</kind></data_sharing>
      </qos>
      <topic><historyQos><kind>KEEP_LAST</kind><depth>1</depth></historyQos></topic>
    </data_reader>

    <!-- Recorder: every sample of every writer. -->
    <data_reader profile_name="lunar_record_reader">
      <qos>
        <reliability><kind>RELIABLE</kind></reliability>
        <durability><kind>VOLATILE</kind></durability>
        <data_sharing><kind>OFF</kind></data_sharing>
      </qos>
      <topic>
        <historyQos><kind>KEEP_ALL</kind></historyQos>
        <resourceLimitsQos>
          <max_samples>200000</max_samples>
          <max_instances>4</max_instances>
          <max_samples_per_instance>50000</max_samples_per_instance>
          <allocated_samples>256</allocated_samples>
        </resourceLimitsQos>
      </topic>
      <historyMemoryPolicy>PREALLOCATED_WITH_REALLOC</historyMemoryPolicy>
    </data_reader>
  </profiles>
</dds>
