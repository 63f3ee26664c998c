#!/usr/bin/env bash
# Installs the Debian 12 packages tnr builds with, if any is missing. Sourced by the other
# scripts; safe to run again. Needs root (or sudo) only when something must be installed.
set -euo pipefail

TNR_PACKAGES=(
  build-essential cmake pkg-config git
  libeigen3-dev libboost-dev libpcap-dev libyaml-cpp-dev libcli11-dev nlohmann-json3-dev
  libgtest-dev libgmock-dev libbenchmark-dev
  libnanoflann-dev libtbb-dev libsqlite3-dev libpng-dev zlib1g-dev
  tcpdump   # an independent reader for the pcap-writer test (Wireshark's format)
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
