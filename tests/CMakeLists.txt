include(GoogleTest)

# Sanitizer settings of every test and of the processes the integration tests start.
# new_delete_type_mismatch: libfastrtps 2.9 itself deletes DataReaderImpl through a base pointer
# of another size (StatisticsReaderImpl); not our code, and harmless with the system allocator.
set(LUNAR_TEST_ENV "ASAN_OPTIONS=new_delete_type_mismatch=0:detect_leaks=1:abort_on_error=0"
                   "UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1")

# The long multi-process flights (the closed-loop scenarios, the hil VM flights) use
# LUNAR_FLIGHT_BIN_DIR's binaries when it is set: the ci preset sets the `flight` preset's release
# build, brought up to date by integration.flight_build first. Sanitizers make these flights slow
# (about 1.4x on the host, 5x under TCG) and find nothing there that the unit tests, the in-process
# runs and the other integration tests (bench, failures, isolation: sanitized) do not reach.
set(LUNAR_FLIGHT_BIN_DIR "" CACHE PATH "release binaries for the long flights (empty: this build's)")
# lunar_add_test(NAME name SOURCES ... LIBS ... LABEL unit|integration [FLIGHT_TESTS filter])
# FLIGHT_TESTS: the executable's long in-process flights (a gtest filter: names joined by ':'). With
# a flight build (LUNAR_FLIGHT_BIN_DIR, above) they run on its optimised executable of the same name
# as flight.<suite>.<test> (about 6x faster than under ASan + UBSan; the flights kept here run the
# same code paths but for the scenario's numbers), and this build runs the others; without a flight
# build this build runs them all. The flight preset builds the executable (CMakePresets.json,
# tests/integration/flight_build.sh, which fails when it had to rebuild one of them: the flight.*
# tests are listed when ctest starts).
function(lunar_add_test)
  cmake_parse_arguments(ARG "" "NAME;LABEL;FLIGHT_TESTS" "SOURCES;LIBS" ${ARGN})
  add_executable(${ARG_NAME} ${ARG_SOURCES})
  target_link_libraries(${ARG_NAME} PRIVATE ${ARG_LIBS} GTest::gtest_main lunar_warnings)
  target_compile_definitions(${ARG_NAME} PRIVATE LUNAR_SOURCE_DIR="${LUNAR_SOURCE_DIR}")
  set(filter)
  if(ARG_FLIGHT_TESTS AND LUNAR_FLIGHT_BIN_DIR)
    set(filter TEST_FILTER "-${ARG_FLIGHT_TESTS}")
    add_executable(${ARG_NAME}_flight IMPORTED)
    set_target_properties(${ARG_NAME}_flight PROPERTIES IMPORTED_LOCATION ${LUNAR_FLIGHT_BIN_DIR}/${ARG_NAME})
    # Listed when ctest starts (the flight build is made before, by deploy/test.sh; it is checked
    # current by integration.flight_build, the fixture flight_bin, before any of them runs).
    gtest_discover_tests(${ARG_NAME}_flight DISCOVERY_MODE PRE_TEST TEST_PREFIX flight. TEST_FILTER "${ARG_FLIGHT_TESTS}"
                         PROPERTIES LABELS ${ARG_LABEL} TIMEOUT 300 FIXTURES_REQUIRED flight_bin DISCOVERY_TIMEOUT 60)
  endif()
  gtest_discover_tests(${ARG_NAME} ${filter} PROPERTIES LABELS ${ARG_LABEL} TIMEOUT 300 ENVIRONMENT "${LUNAR_TEST_ENV}"
                       DISCOVERY_TIMEOUT 60)
endfunction()

# HIL: tests that need SocketCAN (this host's kernel may have none) run inside a small qemu VM,
# deploy/vm/run-vm-test.sh. One boot runs the JOBS in turn, each as root in the host's / (read-only)
# with vcan0 and vcan1 (MTU 72) and a clean bus; a job finds the build tree in LUNAR_BUILD_DIR, the
# sources in LUNAR_SOURCE_DIR, and writes to $VM_OUT = <this build dir>/hil/NAME/vm-out/<job>/.
# The VM's 2 vCPUs count as 2 processors. All hil tests together: under 5 minutes (deploy/vm/README.md).
# lunar_add_vm_test(NAME name JOBS job.sh... [ENV NAME=VALUE...] VM_TIMEOUT seconds)
function(lunar_add_vm_test)
  cmake_parse_arguments(ARG "" "NAME;VM_TIMEOUT" "JOBS;ENV" ${ARGN})
  if(NOT ARG_NAME OR NOT ARG_JOBS OR NOT ARG_VM_TIMEOUT)
    message(FATAL_ERROR "lunar_add_vm_test: NAME, JOBS and VM_TIMEOUT are required")
  endif()
  set(env_args)
  foreach(e IN LISTS ARG_ENV)
    list(APPEND env_args --env ${e})
  endforeach()
  add_test(NAME ${ARG_NAME}
    COMMAND ${LUNAR_SOURCE_DIR}/deploy/vm/run-vm-test.sh --timeout ${ARG_VM_TIMEOUT}
            --workdir ${CMAKE_CURRENT_BINARY_DIR}/hil/${ARG_NAME}
            --env LUNAR_BUILD_DIR=${CMAKE_BINARY_DIR} --env LUNAR_SOURCE_DIR=${LUNAR_SOURCE_DIR}
            --env ASAN_OPTIONS --env UBSAN_OPTIONS ${env_args} ${ARG_JOBS})
  # The CTest bound adds 3 minutes for a first build of the VM's kernel and initramfs (download included).
  math(EXPR timeout "${ARG_VM_TIMEOUT} + 180")
  set_tests_properties(${ARG_NAME} PROPERTIES LABELS hil TIMEOUT ${timeout} PROCESSORS 2
                       ENVIRONMENT "${LUNAR_TEST_ENV}")
endfunction()

lunar_add_test(NAME common_test LABEL unit
  SOURCES common/scenario_test.cpp common/geometry_test.cpp common/mcap_writer_test.cpp common/mcap_reader_test.cpp
          common/outcome_test.cpp
          common/duration_stats_test.cpp
  LIBS lunar::common ZLIB::ZLIB PkgConfig::ZSTD)
lunar_add_test(NAME descent_test LABEL unit SOURCES common/descent/descent_test.cpp LIBS lunar::descent)
lunar_add_test(NAME descent_no_alloc_test LABEL unit SOURCES common/descent/no_alloc_test.cpp LIBS lunar::descent)
# GCC 12 reports a false maybe-uninitialized inside Odeint's fehlberg78 copy constructor (system header).
target_compile_options(descent_test PRIVATE -Wno-maybe-uninitialized)
# deploy/bench.sh's regression check against tests/bench/baseline.json.
add_test(NAME bench.compare COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/bench/compare_test.sh)
set_tests_properties(bench.compare PROPERTIES LABELS unit TIMEOUT 60)
add_test(NAME integration.lunar_traj_cli
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/integration/lunar_traj_cli_test.sh $<TARGET_FILE_DIR:lunar-traj>)
set_tests_properties(integration.lunar_traj_cli PROPERTIES LABELS integration TIMEOUT 120 ENVIRONMENT "${LUNAR_TEST_ENV}")
lunar_add_test(NAME plant_core_test LABEL unit SOURCES services/plant/plant_core_test.cpp LIBS lunar_plant_core
  FLIGHT_TESTS PlantCoreTest.EngineOffOrbitMatchesKeplerOverOnePeriodAndConservesEnergy)
# The plant core does not link the descent library; this test compares the two.
lunar_add_test(NAME plant_paper_mode_test LABEL unit SOURCES services/plant/paper_mode_test.cpp
  LIBS lunar_plant_core lunar::descent)
lunar_add_test(NAME imu_core_test LABEL unit SOURCES services/imu/imu_core_test.cpp services/imu/error_model_test.cpp
  LIBS lunar_imu_core lunar_plant_core)
lunar_add_test(NAME guidance_core_test LABEL unit SOURCES services/guidance/guidance_core_test.cpp
  LIBS lunar_bench_core)
lunar_add_test(NAME flight_config_test LABEL unit SOURCES services/guidance/flight_config_test.cpp
  LIBS lunar_bench_core)
lunar_add_test(NAME navigation_test LABEL unit SOURCES services/guidance/navigation_test.cpp
  LIBS lunar_guidance_core)
lunar_add_test(NAME predictor_test LABEL unit SOURCES services/guidance/predictor_test.cpp
  LIBS lunar_guidance_core)
lunar_add_test(NAME guidance_no_alloc_test LABEL unit SOURCES services/guidance/guidance_no_alloc_test.cpp
  LIBS lunar_bench_core FLIGHT_TESTS GuidanceNoAllocTest.PitchedBrakingAllocatesNothing)
lunar_add_test(NAME monitor_core_test LABEL unit SOURCES services/monitor/monitor_core_test.cpp LIBS lunar_monitor_core)
lunar_add_test(NAME monitor_reference_test LABEL unit SOURCES services/monitor/reference_test.cpp
  LIBS lunar_monitor_core nlohmann_json::nlohmann_json)
lunar_add_test(NAME omgidl_test LABEL unit SOURCES services/monitor/omgidl_test.cpp LIBS lunar_monitor_core lunar::dds)
# The live stream: the Foxglove WebSocket protocol core, and its server over loopback sockets.
find_package(Boost 1.74 REQUIRED)
lunar_add_test(NAME live_protocol_test LABEL unit SOURCES services/monitor/live_protocol_test.cpp
  LIBS lunar_live_core nlohmann_json::nlohmann_json)
lunar_add_test(NAME live_server_test LABEL unit SOURCES services/monitor/live_server_test.cpp
  LIBS lunar_live Boost::headers nlohmann_json::nlohmann_json Threads::Threads)
# (Boost.Asio's scheduler: the false -Wnull-dereference of GCC 12 at -O3, as in lunar_live)
set_source_files_properties(services/monitor/live_server_test.cpp PROPERTIES COMPILE_OPTIONS -Wno-null-dereference)
# Kept here: the nominal descent (DeployScenarios/ClosedLoopScenarioTest.LandsWithinItsLimits/0)
# and the pitched braking with an abort (ClosedLoopScenarioTest.AnAbortDuringThePitchedLegHoldsItsAltitude).
set(flights ClosedLoopScenarioTest.Stim300LandsSoftlyWithTheMissReported
  ClosedLoopScenarioTest.PastALowPeriluneItBrakesPitchedThenFliesTheGravityTurn
  ClosedLoopScenarioTest.ARetargetDuringThePitchedLegIsFlownWhenWithinReach
  ClosedLoopScenarioTest.WithoutPitchedBrakingThatSiteIsUnreachable ClosedLoopScenarioTest.AbortDuringBrakingIsReportedAsAborted
  DeployScenarios/ClosedLoopScenarioTest.LandsWithinItsLimits/1 DeployScenarios/ClosedLoopScenarioTest.LandsWithinItsLimits/2
  DeployScenarios/ClosedLoopScenarioTest.LandsWithinItsLimits/3 DeployScenarios/MismatchScenarioTest.*)
list(JOIN flights ":" flights)
lunar_add_test(NAME bench_core_test LABEL unit SOURCES services/bench/bench_core_test.cpp LIBS lunar_bench_core
  FLIGHT_TESTS "${flights}")
lunar_add_test(NAME bench_run_test LABEL unit SOURCES services/bench/bench_run_test.cpp LIBS lunar_bench_core)
lunar_add_test(NAME campaign_test LABEL unit SOURCES services/bench/campaign_test.cpp LIBS lunar_bench_core)
lunar_add_test(NAME slurm_test LABEL unit SOURCES services/bench/slurm_test.cpp LIBS lunar_bench_core)
lunar_add_test(NAME dds_test LABEL unit SOURCES dds/dds_test.cpp dds/lockstep_test.cpp LIBS lunar::dds)

# ---- hil-bus block: the CAN bus interface (lunar::can_bus) and the fault gateway ----
# Unit tests on the fake bus, plus SocketCanBus's open errors on this host (no CAN in its kernel).
lunar_add_test(NAME can_bus_test LABEL unit
  SOURCES hil/can_frame_test.cpp hil/fake_can_bus_test.cpp hil/socketcan_bus_host_test.cpp
  LIBS lunar::can_bus)
lunar_add_test(NAME can_gateway_test LABEL unit SOURCES hil/can_gateway_test.cpp LIBS lunar_can_gateway_core)
# SocketCanBus on real SocketCAN (vcan): runs INSIDE the test VM (deploy/vm), so it is built here but
# not registered with CTest as a unit test; the hil label runs it through the VM harness.
add_executable(socketcan_bus_vm_test hil/socketcan_bus_vm_test.cpp)
target_link_libraries(socketcan_bus_vm_test PRIVATE lunar::can_bus GTest::gtest_main lunar_warnings)
add_executable(can_gateway_vm_test hil/can_gateway_vm_test.cpp)
target_link_libraries(can_gateway_vm_test PRIVATE lunar::can_bus nlohmann_json::nlohmann_json GTest::gtest_main
                      lunar_warnings)
target_compile_definitions(can_gateway_vm_test PRIVATE LUNAR_CAN_GATEWAY="$<TARGET_FILE:lunar-can-gateway>")
add_dependencies(can_gateway_vm_test lunar-can-gateway)
# The gateway's command line on this host: bad options exit 2 with one line; no CAN here exits 3.
add_test(NAME integration.can_gateway_cli
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/hil/can_gateway_cli_test.sh $<TARGET_FILE:lunar-can-gateway>)
set_tests_properties(integration.can_gateway_cli PROPERTIES LABELS integration TIMEOUT 60 ENVIRONMENT "${LUNAR_TEST_ENV}")
# ---- end of the hil-bus block ----
# ==== hil: the CAN codec and E2E (branch hil-codec) ==============================================
lunar_add_test(NAME can_codec_test LABEL unit SOURCES hil/can_codec_test.cpp hil/can_e2e_test.cpp
  LIBS lunar::can_codec)
lunar_add_test(NAME can_no_alloc_test LABEL unit SOURCES hil/can_no_alloc_test.cpp LIBS lunar::can_codec)
add_subdirectory(hil/dbc)   # the DBC read by a third-party parser against the codec
add_subdirectory(fuzz)      # libFuzzer on the decoder and the E2E receiver
# ==== end hil codec ================================================================================

# Integration: the real processes through lunar-bench. Each has a time bound and stops by PID
# every process it started.
add_test(NAME integration.bench_lockstep_deterministic
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/integration/bench_lockstep_test.sh $<TARGET_FILE_DIR:lunar-bench>
          ${CMAKE_CURRENT_BINARY_DIR}/integration-lockstep)
set_tests_properties(integration.bench_lockstep_deterministic PROPERTIES LABELS integration RESOURCE_LOCK dds_shm TIMEOUT 600 ENVIRONMENT "${LUNAR_TEST_ENV}")
add_test(NAME integration.bench_failures
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/integration/bench_failure_test.sh $<TARGET_FILE_DIR:lunar-bench>
          ${CMAKE_CURRENT_BINARY_DIR}/integration-failures)
set_tests_properties(integration.bench_failures PROPERTIES LABELS integration RESOURCE_LOCK dds_shm TIMEOUT 300 ENVIRONMENT "${LUNAR_TEST_ENV}")
# The monitor's recording read by @mcap/core: indexed, cut anywhere, killed mid-run, a full disk.
add_test(NAME integration.recording
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/integration/recording_test.sh $<TARGET_FILE_DIR:lunar-bench>
          ${CMAKE_CURRENT_BINARY_DIR}/integration-recording)
set_tests_properties(integration.recording PROPERTIES LABELS integration RESOURCE_LOCK dds_shm TIMEOUT 600
                     ENVIRONMENT "${LUNAR_TEST_ENV}")
# The monitor's live stream read by Foxglove's client, against the same run's recording.
add_test(NAME integration.live
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/integration/live_test.sh $<TARGET_FILE_DIR:lunar-bench>
          ${CMAKE_CURRENT_BINARY_DIR}/integration-live)
set_tests_properties(integration.live PROPERTIES LABELS integration RESOURCE_LOCK dds_shm TIMEOUT 600
                     ENVIRONMENT "${LUNAR_TEST_ENV}")
# A real-time run whose monitor stalls 1.5 s: the recording loses nothing (reliable writers).
add_test(NAME integration.realtime_recording
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/integration/realtime_recording_test.sh $<TARGET_FILE_DIR:lunar-bench>
          ${CMAKE_CURRENT_BINARY_DIR}/integration-realtime-recording)
set_tests_properties(integration.realtime_recording PROPERTIES LABELS integration RESOURCE_LOCK dds_shm TIMEOUT 300
                     ENVIRONMENT "${LUNAR_TEST_ENV}")
# lunar-monitor info / export / replay on a recording, against @mcap/core and Foxglove's client.
add_test(NAME integration.mcap_tools
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/integration/mcap_tools_test.sh $<TARGET_FILE_DIR:lunar-bench>
          ${CMAKE_CURRENT_BINARY_DIR}/integration-mcap-tools)
set_tests_properties(integration.mcap_tools PROPERTIES LABELS integration RESOURCE_LOCK dds_shm TIMEOUT 600
                     ENVIRONMENT "${LUNAR_TEST_ENV}")
# The console in headless chromium (playwright-core) during a real-time run. Alone: beside another
# test the page's main thread (software WebGL) stalled for seconds and missed its waits.
add_test(NAME integration.console
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/integration/console_test.sh $<TARGET_FILE_DIR:lunar-bench>
          ${CMAKE_CURRENT_BINARY_DIR}/integration-console)
set_tests_properties(integration.console PROPERTIES LABELS integration RUN_SERIAL TRUE TIMEOUT 600
                     ENVIRONMENT "${LUNAR_TEST_ENV}")
# The console's axis numbers (ticks, ranges, labels), its pure module run by node's test runner.
find_program(NODE_EXECUTABLE node REQUIRED)
add_test(NAME console.ticks COMMAND ${NODE_EXECUTABLE} --test ${CMAKE_CURRENT_SOURCE_DIR}/monitor/console/ticks_test.mjs)
set_tests_properties(console.ticks PROPERTIES LABELS unit TIMEOUT 60)
add_test(NAME console.overlay COMMAND ${NODE_EXECUTABLE} --test ${CMAKE_CURRENT_SOURCE_DIR}/monitor/console/overlay_test.mjs)
set_tests_properties(console.overlay PROPERTIES LABELS unit TIMEOUT 60)
add_test(NAME integration.bench_realtime
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/integration/bench_realtime_test.sh $<TARGET_FILE_DIR:lunar-bench>
          ${CMAKE_CURRENT_BINARY_DIR}/integration-realtime)
# Paced to the wall clock: alone (a compiler or the qemu VM of a parallel test made it late).
set_tests_properties(integration.bench_realtime PROPERTIES LABELS integration RUN_SERIAL TRUE TIMEOUT 300
                     ENVIRONMENT "${LUNAR_TEST_ENV}")
add_test(NAME integration.network_isolation
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/integration/network_isolation_test.sh $<TARGET_FILE_DIR:lunar-bench>
          ${CMAKE_CURRENT_BINARY_DIR}/integration-network)
set_tests_properties(integration.network_isolation PROPERTIES LABELS integration TIMEOUT 300 RUN_SERIAL TRUE SKIP_RETURN_CODE 77
                      ENVIRONMENT "${LUNAR_TEST_ENV}")
if(LUNAR_FLIGHT_BIN_DIR)
  set(flight_bin ${LUNAR_FLIGHT_BIN_DIR})
  add_test(NAME integration.flight_build COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/integration/flight_build.sh
                                                 ${LUNAR_SOURCE_DIR} ${LUNAR_FLIGHT_BIN_DIR})
  set_tests_properties(integration.flight_build PROPERTIES LABELS integration FIXTURES_SETUP flight_bin TIMEOUT 1800
                       PROCESSORS 2)
else()
  set(flight_bin $<TARGET_FILE_DIR:lunar-bench>)
endif()
add_test(NAME integration.paper_open_loop
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/integration/paper_open_loop_test.sh ${flight_bin}
          ${CMAKE_CURRENT_BINARY_DIR}/integration-paper)
set_tests_properties(integration.paper_open_loop PROPERTIES LABELS integration RESOURCE_LOCK dds_shm TIMEOUT 600 ENVIRONMENT "${LUNAR_TEST_ENV}")
if(LUNAR_FLIGHT_BIN_DIR)
  set_tests_properties(integration.paper_open_loop PROPERTIES FIXTURES_REQUIRED flight_bin)
endif()
add_test(NAME integration.guidance_flight_only
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/integration/guidance_flight_only_test.sh $<TARGET_FILE_DIR:lunar-bench>
          ${CMAKE_CURRENT_BINARY_DIR}/integration-flight-only ${CMAKE_CXX_COMPILER}
          "$<TARGET_PROPERTY:lunar_guidance_core,INTERFACE_INCLUDE_DIRECTORIES>"
          "$<TARGET_PROPERTY:lunar_common,INTERFACE_INCLUDE_DIRECTORIES>"
          "$<TARGET_PROPERTY:lunar-guidance,INCLUDE_DIRECTORIES>")
set_tests_properties(integration.guidance_flight_only PROPERTIES LABELS integration TIMEOUT 120 ENVIRONMENT "${LUNAR_TEST_ENV}")
# The guidance core built as board firmware by the board preset, and flown (tests/board).
add_test(NAME board.build_and_fly COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/board/board_build_test.sh)
set_tests_properties(board.build_and_fly PROPERTIES LABELS integration TIMEOUT 900)
# lunar_add_flight_test(NAME n SCRIPT s TIMEOUT t [PROCESSORS p]): integration.<n>, the script
# s BIN WORK SOURCE_DIR on the flight build's services (the DDS lock held).
function(lunar_add_flight_test)
  cmake_parse_arguments(ARG "" "NAME;SCRIPT;TIMEOUT;PROCESSORS" "" ${ARGN})
  add_test(NAME integration.${ARG_NAME}
    COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/integration/${ARG_SCRIPT} ${flight_bin}
            ${CMAKE_CURRENT_BINARY_DIR}/integration-${ARG_NAME} ${LUNAR_SOURCE_DIR})
  set_tests_properties(integration.${ARG_NAME} PROPERTIES LABELS integration RESOURCE_LOCK dds_shm
                       TIMEOUT ${ARG_TIMEOUT} ENVIRONMENT "${LUNAR_TEST_ENV}")
  if(ARG_PROCESSORS)
    set_tests_properties(integration.${ARG_NAME} PROPERTIES PROCESSORS ${ARG_PROCESSORS})
  endif()
  if(LUNAR_FLIGHT_BIN_DIR)
    set_tests_properties(integration.${ARG_NAME} PROPERTIES FIXTURES_REQUIRED flight_bin)
  endif()
endfunction()
# lunar-bench campaign on the shipped smoke campaign (ten terminal-gate flights, two at once), its
# reports read by independent parsers, --resume, a crashed run, SIGINT, a bad file.
lunar_add_flight_test(NAME campaign SCRIPT campaign_test.sh TIMEOUT 900 PROCESSORS 2)
# A service stopped (SIGSTOP) in a lockstep flight: named as stalled, everything stopped, exit 3,
# the recording complete; each of the four services in turn.
lunar_add_flight_test(NAME stall SCRIPT stall_test.sh TIMEOUT 400)
# A service killed (SIGKILL, a kill_service fault) in a lockstep flight: seen within a second and
# named; the monitor restarted into a second recording segment and the descent landed; the
# sensor emulator restarted twice mid-burn (the plant's replay) and the descent landed with the
# uninterrupted run's end state; the monitor and the sensor emulator with the restart policy fail,
# the plant, the flight computer: the run failed naming it, exit 3. Both processors: a whole
# descent and its in-process reference fly beside the four killed runs.
lunar_add_flight_test(NAME restart SCRIPT restart_test.sh TIMEOUT 600 PROCESSORS 2)
# DDS Security (lunar-bench run --secure): an intruder without a certificate, or with another
# CA's, discovers no bench topic and cannot abort the descent (it can without --secure); the same
# digest as the plain run; a service without the permission to publish a topic cannot.
add_test(NAME integration.secure
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/integration/secure_test.sh ${flight_bin} $<TARGET_FILE_DIR:lunar-dds-probe>
          ${CMAKE_CURRENT_BINARY_DIR}/integration-secure ${LUNAR_SOURCE_DIR})
set_tests_properties(integration.secure PROPERTIES LABELS integration RESOURCE_LOCK dds_shm TIMEOUT 300
                     ENVIRONMENT "${LUNAR_TEST_ENV}")
if(LUNAR_FLIGHT_BIN_DIR)
  set_tests_properties(integration.secure PROPERTIES FIXTURES_REQUIRED flight_bin)
endif()
# A bench spread over two hosts (lunar-bench run --hosts): two network namespaces joined by a veth
# pair, the plant and the sensor emulator in one, the flight computer, the monitor and the bench in
# the other, plain and --secure: the loopback run's digest, the traffic on the veth only, the topic
# names encrypted.
lunar_add_flight_test(NAME hosts SCRIPT hosts_test.sh TIMEOUT 300)
set_tests_properties(integration.hosts PROPERTIES SKIP_RETURN_CODE 77)
# lunar-bench campaign --engine slurm on a one-node Slurm cluster it starts (munge, slurmctld,
# slurmd; stopped by pid): the local engine's results, --resume, a crash and a cancelled task, SIGINT.
lunar_add_flight_test(NAME slurm SCRIPT slurm_test.sh TIMEOUT 900 PROCESSORS 2)
# The closed-loop scenarios of the issue on the multi-process bench (the in-process runs are in
# bench_core_test): landed within their limits, touchdown identical to the in-process run. They hold
# the DDS lock: a flight beside bench_lockstep or bench_failures makes Fast DDS segment files
# (fastrtps_*_el) that no process maps or holds open while in use, which those tests' check of
# what a run left behind cannot tell from a leak (a fresh-clone run with them off the lock failed
# so).
foreach(scenario nominal nominal-stim300 crossrange-5deg retarget descent-orbit-100x15 descent-orbit-perilune mismatch-all)
  add_test(NAME integration.closed_loop.${scenario}
    COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/integration/closed_loop_scenario_test.sh ${flight_bin}
            ${CMAKE_CURRENT_BINARY_DIR}/integration-closed-loop-${scenario} ${scenario})
  set_tests_properties(integration.closed_loop.${scenario} PROPERTIES LABELS integration RESOURCE_LOCK dds_shm
                       TIMEOUT 1800 ENVIRONMENT "${LUNAR_TEST_ENV}")
  if(LUNAR_FLIGHT_BIN_DIR)
    set_tests_properties(integration.closed_loop.${scenario} PROPERTIES FIXTURES_REQUIRED flight_bin)
  endif()
endforeach()

# The harness's self test: vcan, CAN FD, cangw, a C++ program of ours on a raw CAN socket; then two
# more jobs in the same boot: one leaves a mess, the next must not see it.
add_executable(hil_can_raw_probe hil/can_raw_probe.cpp)
target_link_libraries(hil_can_raw_probe PRIVATE lunar_warnings)
lunar_add_vm_test(NAME hil.vm_selftest VM_TIMEOUT 180
                  JOBS ${CMAKE_CURRENT_SOURCE_DIR}/hil/vm_selftest.sh ${CMAKE_CURRENT_SOURCE_DIR}/hil/vm_mess.sh
                       ${CMAKE_CURRENT_SOURCE_DIR}/hil/vm_clean.sh
                  ENV LUNAR_HIL_CAN_PROBE=$<TARGET_FILE:hil_can_raw_probe>)
# The board protocol in one process: bridge core and board firmware with every frame encoded,
# protected and decoded, flying whole scenarios (quantisation bound, losses, corruption).
# Kept here: corrupted frames and a long IMU loss into safe mode.
lunar_add_test(NAME can_loop_test LABEL unit SOURCES hil/can_loop_test.cpp
  LIBS lunar_bench_core lunar_bridge_core lunar_board_firmware
  FLIGHT_TESTS "CanLoopTest.*LandsAsWithoutCanWithinTheQuantisationBound:CanLoopTest.ShortImuLossIsCountedExactlyAndRiddenThrough")
# The terminal descent over CAN in the VM (bridge + board emulator on vcan, fault gateway and cangw
# corruption between; then over CAN FD), against the same scenario flown on DDS only, here on the
# host, both with the flight binaries (above): under TCG a sanitizer build flies about 5x slower,
# and the hil label must stay within 5 minutes.
set(hil_ref ${CMAKE_CURRENT_BINARY_DIR}/hil/can-reference)
add_test(NAME hil.can_reference
  COMMAND ${flight_bin}/lunar-bench run ${CMAKE_CURRENT_SOURCE_DIR}/hil/scenarios/terminal.yaml --quiet --domain 11
          --out ${hil_ref} --json ${hil_ref}/summary-ref.json)
# (PROCESSORS 2: a fixture starts before the others; alone, so that the tests needing both processors
# start right after it, lunar_order_tests below.)
set_tests_properties(hil.can_reference PROPERTIES LABELS hil FIXTURES_SETUP hil_can_ref RESOURCE_LOCK dds_shm PROCESSORS 2
                     TIMEOUT 300 ENVIRONMENT "${LUNAR_TEST_ENV}")
# Release binaries fly the three jobs in about 2.5 minutes; a sanitizer build's own take about 5x.
if(LUNAR_FLIGHT_BIN_DIR)
  set(hil_flight_timeout 900)
else()
  set(hil_flight_timeout 2400)
endif()
lunar_add_vm_test(NAME hil.can_flight VM_TIMEOUT ${hil_flight_timeout}
                  JOBS ${CMAKE_CURRENT_SOURCE_DIR}/hil/can_flight_job.sh ${CMAKE_CURRENT_SOURCE_DIR}/hil/can_faults_job.sh
                       ${CMAKE_CURRENT_SOURCE_DIR}/hil/can_fd_flight_job.sh
                  ENV LUNAR_BIN_DIR=${flight_bin} LUNAR_HIL_REF=${hil_ref}/summary-ref.json)
set_tests_properties(hil.can_flight PROPERTIES FIXTURES_REQUIRED hil_can_ref)
if(LUNAR_FLIGHT_BIN_DIR)
  set_tests_properties(hil.can_reference PROPERTIES FIXTURES_REQUIRED flight_bin)
  set_tests_properties(hil.can_flight PROPERTIES FIXTURES_REQUIRED "flight_bin;hil_can_ref")
endif()

if(LUNAR_BUILD_BENCH)
  add_subdirectory(bench)
endif()
add_subdirectory(probe)
add_subdirectory(recorder)

# The order of a `ctest -j2` run (COST: the highest first). A test that needs both processors
# (PROCESSORS 2, RUN_SERIAL) starts only when both are free, so it goes first, or ctest leaves it
# for the end, where such tests run one after the other; then the tests that hold the DDS lock, so
# that the lock never waits for a free processor; the rest fill the other processor (gtest's tests
# in their order). The last fresh-clone run without it: 1,466 s of tests that a perfect packing of
# its order's constraints would have run in 1,250 s.
# (A test's properties are read and set in its own directory: tests/probe sets its COST itself.)
function(lunar_order_tests)
  get_property(names DIRECTORY PROPERTY TESTS)
  foreach(t IN LISTS names)
    get_test_property(${t} PROCESSORS procs)
    get_test_property(${t} RUN_SERIAL serial)
    get_test_property(${t} RESOURCE_LOCK locks)
    if(serial OR (procs AND procs GREATER 1))
      set_tests_properties(${t} PROPERTIES COST 3000)
    elseif(locks MATCHES "dds_shm")
      set_tests_properties(${t} PROPERTIES COST 2000)
    endif()
  endforeach()
endfunction()
lunar_order_tests()
