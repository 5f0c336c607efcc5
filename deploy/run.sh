#!/usr/bin/env bash
# The main job: builds the bench (Release) and flies the nominal scenario on the full
# multi-process bench in lockstep. Extra arguments pass through to `lunar-bench run`.
set -euo pipefail
cd "$(dirname "$0")/.."
./deploy/setup.sh
cmake --preset release > /dev/null
cmake --build --preset release
exec ./build/bin/lunar-bench run deploy/scenarios/nominal.yaml "$@"
