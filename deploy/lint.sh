#!/usr/bin/env bash
# clang-tidy-14 (the repository's curated .clang-tidy) over the flight software and what reads
# outside input: the guidance core, the paper's solutions (common/descent), the Moon model, the
# CAN codec and E2E, the bridge's core; the live protocol, the MCAP reader and the IDL decoder.
# Every warning is an error. Needs a build's compile_commands.json. --all adds the bench's,
# the plant's and the IMU emulator's cores (clean too; about 40 % more time, so not in CI).
# usage: deploy/lint.sh [--all] [BUILD_DIR]   (default build-ci; deploy/test.sh runs it after the build)
set -euo pipefail
cd "$(dirname "$0")/.."
all=0
if [ "${1:-}" = --all ]; then
  all=1
  shift
fi
build=${1:-build-ci}
command -v clang-tidy-14 > /dev/null || { echo "lint: clang-tidy-14 not found (deploy/setup.sh installs it)"; exit 1; }
[ -s "$build/compile_commands.json" ] || { echo "lint: no $build/compile_commands.json (configure first)"; exit 1; }
patterns=('common/core/src/moon.cpp' 'common/descent/src/*.cpp' 'services/guidance/core/*.cpp'
  'hil/bridge/core/*.cpp' 'hil/can/src/codec.cpp' 'hil/can/src/e2e.cpp' 'hil/can/src/signals.cpp'
  'services/monitor/core/*.cpp' 'services/monitor/live/foxglove.cpp' 'common/src/mcap_reader.cpp'
  'services/bench/core/campaign.cpp' 'services/bench/core/slurm.cpp' 'services/bench/core/hosts.cpp')
[ "$all" = 1 ] && patterns+=('services/bench/core/*.cpp' 'services/plant/core/*.cpp' 'services/imu/core/*.cpp')
mapfile -t files < <(git ls-files "${patterns[@]}")
# Each file of the list must be one the build compiles (else clang-tidy guesses its flags).
for f in "${files[@]}"; do
  grep -q "\"file\": \"[^\"]*/$f\"" "$build/compile_commands.json" ||
    { echo "lint: $f is not in $build/compile_commands.json"; exit 1; }
done
out=$(mktemp)
trap 'rm -f "$out"' EXIT
start=$(date +%s)
rc=0
printf '%s\n' "${files[@]}" | xargs -P "$(nproc)" -n 1 clang-tidy-14 -p "$build" --quiet --warnings-as-errors='*' \
  > "$out" 2>&1 || rc=$?
if [ "$rc" != 0 ]; then
  grep -E "(warning|error):" "$out" | sort -u
  echo "lint: clang-tidy found the above in ${#files[@]} files ($(( $(date +%s) - start )) s)"
  exit 1
fi
echo "lint: ${#files[@]} files clang-tidy clean ($(( $(date +%s) - start )) s)"
