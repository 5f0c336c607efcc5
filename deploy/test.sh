#!/usr/bin/env bash
# Builds the CI configuration (ASan + UBSan, warnings as errors) and runs the whole CTest suite:
# unit and integration tests. Exits non-zero on any failure.
set -euo pipefail
cd "$(dirname "$0")/.."
./deploy/setup.sh
start=$(date +%s)
cmake --preset ci > /dev/null
cmake --build --preset ci
built=$(date +%s)
ctest --preset ci -j2 "$@"
echo "deploy/test.sh: build $((built - start)) s, tests $(( $(date +%s) - built )) s"
