#!/usr/bin/env bash
# hil.release_build (the hil tests' fixture when LUNAR_HIL_BIN_DIR is set, as in the ci preset):
# brings the `hil` preset's release build of the services up to date, so the VM flights never fly
# binaries older than the sources. A no-op (a second) when deploy/test.sh built it just before.
# usage: release_build.sh SOURCE_DIR BIN_DIR
set -euo pipefail
src=$1 bin=$2
cd "$src"
if [ ! -f build-hil/build.ninja ]; then
  cmake --preset hil > /dev/null
fi
cmake --build --preset hil
for exe in lunar-bench lunar-plant lunar-imu lunar-monitor lunar-can-bridge lunar-board-emu lunar-can-gateway; do
  if [ ! -x "$bin/$exe" ]; then
    echo "release_build: FAIL: $bin/$exe was not built (is LUNAR_HIL_BIN_DIR the hil preset's bin folder?)"
    exit 1
  fi
done
echo "release_build: the hil flights' binaries in $bin are current"
