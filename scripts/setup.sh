#!/usr/bin/env bash
# Installs the Debian 12 packages tnr builds with, if any is missing. Sourced by the other
# scripts; safe to run again. Needs root (or sudo) only when something must be installed.
set -euo pipefail

TNR_PACKAGES=(
  build-essential cmake pkg-config git
  libeigen3-dev libboost-dev libpcap-dev libyaml-cpp-dev libcli11-dev nlohmann-json3-dev
  libgtest-dev libgmock-dev libbenchmark-dev
  libnanoflann-dev libtbb-dev libsqlite3-dev libpng-dev zlib1g-dev
  libceres-dev    # L-BFGS for the envelope GP's hyperparameters (seed 001, localisation/envelope/)
  libsystemd-dev  # sd_notify: READY and the watchdog under systemd (tools/runtime/service_notifier.hpp)
  tcpdump   # an independent reader for the pcap-writer test (Wireshark's format)
  ccache    # compiler cache: a later build on the same machine reuses what an earlier one compiled
  dpkg-dev file  # the Debian package (scripts/package.sh): CPack's dpkg-shlibdeps finds its Depends
  lintian   # the package test's lint (tests/package/)
  systemd   # systemd-analyze verify for the units' test (packaging/systemd/)
)
if [[ "${TNR_WITH_FUZZ:-0}" == 1 ]]; then
  TNR_PACKAGES+=(clang-14 libclang-rt-14-dev)
fi

missing=()
for p in "${TNR_PACKAGES[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if ((${#missing[@]})); then
  echo "tnr setup: installing ${missing[*]}"
  SUDO=""
  [[ $(id -u) -ne 0 ]] && SUDO="sudo"
  $SUDO apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
fi

# Every build goes through ccache when it is there. The cache lives in the user's home
# (~/.cache/ccache), so a fresh clone on the same machine finds it; paths under the checkout
# are hashed relative to it (CCACHE_BASEDIR) and the build folder is not hashed into debug
# builds (CCACHE_NOHASHDIR), so a clone in another folder hits the same entries. A cold cache
# only costs the compile it would have cost anyway; a wrong hit cannot happen (ccache hashes
# the preprocessed source, the compiler and its flags).
TNR_CMAKE_CACHE=()
if command -v ccache >/dev/null 2>&1; then
  TNR_CMAKE_CACHE=(-DCMAKE_CXX_COMPILER_LAUNCHER=ccache -DCMAKE_C_COMPILER_LAUNCHER=ccache)
  export CCACHE_BASEDIR="${CCACHE_BASEDIR:-$(pwd)}" CCACHE_NOHASHDIR=1
  export CCACHE_MAXSIZE="${CCACHE_MAXSIZE:-5G}"
fi
