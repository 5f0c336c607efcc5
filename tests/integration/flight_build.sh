#!/usr/bin/env bash
# integration.flight_build (the fixture of the long flights when LUNAR_FLIGHT_BIN_DIR is set, as in
# the ci preset): brings the `flight` preset's release build of the services and of the in-process
# flights' test executables (FLIGHT_TESTS in tests/CMakeLists.txt) up to date, so the closed-loop
# scenarios, the hil VM flights and the flight.* tests never fly binaries older than the sources. A
# no-op (a second) when deploy/test.sh built it just before.
# usage: flight_build.sh SOURCE_DIR BIN_DIR
set -euo pipefail
src=$1 bin=$2
cd "$src"
if [ "$(realpath -m "$bin")" != "$(realpath -m build-flight/bin)" ]; then
  echo "flight_build: FAIL: LUNAR_FLIGHT_BIN_DIR is $bin; this builds only the flight preset's $src/build-flight/bin"
  exit 1
fi
# (Configured every time: a build-flight of an older preset, without the tests, lacks their targets.)
cmake --preset flight > /dev/null
tests="bench_core_test can_loop_test plant_core_test guidance_no_alloc_test"
stamp() { for t in $tests; do stat -c '%n %Y' "$bin/$t" 2> /dev/null || echo "$t none"; done; }
before=$(stamp)
cmake --build --preset flight
for exe in lunar-bench lunar-plant lunar-imu lunar-monitor lunar-guidance lunar-can-bridge lunar-board-emu lunar-can-gateway lunar-traj \
  $tests; do
  if [ ! -x "$bin/$exe" ]; then
    echo "flight_build: FAIL: $bin/$exe was not built (is LUNAR_FLIGHT_BIN_DIR the flight preset's bin folder?)"
    exit 1
  fi
done
# ctest listed the flight.* tests from these executables when it started: rebuilt now, that list
# may name tests they no longer have, or miss new ones.
if [ "$(stamp)" != "$before" ]; then
  echo "flight_build: FAIL: the flight.* tests' executables were out of date and are rebuilt now; run ctest again"
  exit 1
fi
echo "flight_build: the flights' binaries in $bin are current"
