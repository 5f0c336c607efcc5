#!/usr/bin/env bash
# Builds the CI configuration (ASan + UBSan, warnings as errors) and the release services of the
# long flights (closed-loop scenarios, the hil VM), and runs the whole CTest suite: unit,
# integration and hil tests. Exits non-zero on any failure.
set -euo pipefail
cd "$(dirname "$0")/.."
./deploy/setup.sh
# Every C++ file clang-formatted (a violation fails here, before anything is built).
./deploy/format.sh --check
# The hil tests' VM image (kernel + initramfs, cached outside the repository): built here, so a
# first download is not inside a test's time bound.
./deploy/vm/run-vm-test.sh --build-only > /dev/null
start=$(date +%s)
cmake --preset ci > /dev/null
cmake --build --preset ci
# clang-tidy on the pure cores and the parsers of outside input (its compile commands: build-ci).
./deploy/lint.sh build-ci
# The release build of the services the long flights fly (the closed-loop scenarios, the hil VM:
# LUNAR_FLIGHT_BIN_DIR of the ci preset; the integration.flight_build test checks it is current).
cmake --preset flight > /dev/null
cmake --build --preset flight
built=$(date +%s)
ctest --preset ci -j2 "$@"
echo "deploy/test.sh: build $((built - start)) s, tests $(( $(date +%s) - built )) s"
