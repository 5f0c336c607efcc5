#!/usr/bin/env bash
# Installs what the bench needs to build, run and test, from Debian 12's packages, and only
# what is missing (apt-get update runs first when something is).
set -euo pipefail
PACKAGES=(
  g++ cmake ninja-build pkg-config
  libfastrtps-dev libfastcdr-dev fastddsgen
  libeigen3-dev libspdlog-dev libfmt-dev libyaml-cpp-dev libcli11-dev nlohmann-json3-dev libboost-dev
  libgtest-dev libgmock-dev
  libzstd-dev zlib1g-dev        # the recording's chunk compression and CRC-32
  python3 tcpdump iproute2 procps gnuplot-nox
  # deploy/vm (the hil tests' VM): qemu, the guest's busybox, can-utils, the initramfs tools
  qemu-system-x86 busybox-static can-utils cpio kmod xz-utils
  nodejs npm                    # the DBC agreement test's third-party parser (npm ci at test time)
  chromium                      # the console's browser test (playwright-core drives it)
  python3-canmatrix             # its second parser, which reads the CAN FD DBC too
  python3-junitparser python3-yaml # the campaign test's independent JUnit reader, and its scenarios
  slurm-wlm munge               # lunar-bench campaign --engine slurm, and its one-node test cluster
  openssl                       # deploy/security/make-security.sh (lunar-bench run --secure)
  clang-14 libclang-rt-14-dev   # the libFuzzer builds (CAN decoder, MCAP reader)
  clang-format-14 clang-tidy-14 # deploy/format.sh --check and deploy/lint.sh, run by deploy/test.sh
)
# The monitor's UDP receive buffer (deploy/profiles/lunar.xml) is 4 MiB; the kernel bounds it.
if [ -r /proc/sys/net/core/rmem_max ] && [ "$(cat /proc/sys/net/core/rmem_max)" -lt 4194304 ]; then
  echo "deploy/setup.sh: net.core.rmem_max $(cat /proc/sys/net/core/rmem_max) -> 4194304 (the monitor's UDP buffer)"
  S=""
  [ "$(id -u)" = 0 ] || S=sudo
  $S sysctl -q -w net.core.rmem_max=4194304 ||
    echo "deploy/setup.sh: could not raise net.core.rmem_max: the monitor's UDP buffer stays smaller (more repairs, nothing lost)"
fi
missing=()
for p in "${PACKAGES[@]}"; do
  # A nodejs that ships its own npm (NodeSource's conflicts with Debian's npm) counts for npm.
  if [ "$p" = npm ] && command -v npm > /dev/null; then
    continue
  fi
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done
if [ ${#missing[@]} -gt 0 ]; then
  echo "deploy/setup.sh: installing ${missing[*]}"
  SUDO=""
  [ "$(id -u)" = 0 ] || SUDO=sudo
  $SUDO apt-get update
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y --no-install-recommends "${missing[@]}"
fi
