#!/usr/bin/env bash
# Builds the CI configuration (ASan + UBSan, warnings as errors) and the release services the hil
# tests fly in their VM, and runs the whole CTest suite: unit, integration and hil tests. Exits
# non-zero on any failure.
set -euo pipefail
cd "$(dirname "$0")/.."
./deploy/setup.sh
# The hil tests' VM image (kernel + initramfs, cached outside the repository): built here, so a
# first download is not inside a test's time bound.
./deploy/vm/run-vm-test.sh --build-only > /dev/null
start=$(date +%s)
cmake --preset ci > /dev/null
cmake --build --preset ci
# The release build of the services the hil tests fly in the VM (LUNAR_HIL_BIN_DIR of the ci preset;
# the hil.release_build test checks it is current).
cmake --preset hil > /dev/null
cmake --build --preset hil
built=$(date +%s)
ctest --preset ci -j2 "$@"
echo "deploy/test.sh: build $((built - start)) s, tests $(( $(date +%s) - built )) s"
