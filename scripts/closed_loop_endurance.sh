#!/usr/bin/env bash
# The real-time evidence of docs/closed_loop.md: the loop world driven round and round by
# `tnr repeat --drive --laps N` against `tnr sim --serve` on the same machine (~110 s a lap).
#   scripts/closed_loop_endurance.sh [OUT_DIR] [LAPS]      (default /tmp/tnr-endurance, 6 laps)
# Reuses OUT_DIR's taught and pruned map when there is one. Prints the drive's JSON figures.
# RT="chrt -f 10" runs the drive under SCHED_FIFO, as the service unit does (docs/deploy.md);
# SIM_RT="chrt -f 20" the simulated robot above it (the robot's MCU is hardware of its own: a
# drive at FIFO 10 starved a normal-priority simulator beside a compile into a base fault).
set -euo pipefail
cd "$(dirname "$0")/.."
export TNR_CONFIG_DIR="${TNR_CONFIG_DIR:-$PWD/config}"  # the checkout's, even where the package put /etc/tnr
out=${1:-/tmp/tnr-endurance}
laps=${2:-6}
tnr=${TNR:-build/tools/tnr}
world=${WORLD:-loop}
mkdir -p "$out"
[[ -f $out/pruned.tnrmap ]] || {
  $tnr sim --world "$world" --pass teach --out "$out/teach" >/dev/null
  $tnr teach --lidar "$out/teach/lidar.pcap" --base "$out/teach/base.candump" --out "$out/dense.tnrmap" >/dev/null
  $tnr prune "$out/dense.tnrmap" -o "$out/pruned.tnrmap" --threads "${PRUNE_THREADS:-2}" >/dev/null
}
r=$out/drive
rm -rf "$r" && mkdir -p "$r"
# Served until the drive ends (sim's --seconds stops at 3600: the soak drives longer).
${SIM_RT:-} $tnr sim --world "$world" --serve --out "$r/served" 2>"$r/serve.err" &
robot=$!
trap 'kill -TERM $robot 2>/dev/null || true' EXIT
for _ in $(seq 100); do [[ -f $r/served/meta.json ]] && break; sleep 0.1; done
lidar=$(sed -n 's/.*"lidar_uri": *"\([^"]*\)".*/\1/p' "$r/served/meta.json")
base=$(sed -n 's/.*"base_uri": *"\([^"]*\)".*/\1/p' "$r/served/meta.json")
rc=0
${RT:-} $tnr repeat --map "$out/pruned.tnrmap" --lidar "$lidar" --base "$base" --drive --laps "$laps" \
  --out "$r/traj.csv" --json >"$r/drive.json" 2>"$r/drive.err" || rc=$?
kill -TERM $robot; wait $robot || true
grep -E '"(completed|laps|laps_completed|distance_m|seconds|scans|localised_fraction|scan_to_pose_ms_[a-z0-9]+|scan_queue_ms_p99|odometry_wait_ms_p99|localise_ms_p50|localise_ms_p99|obstacle_ms_p99|pose_to_demand_ms_p99|control_jitter_ms_[a-z0-9]+|command_hz|allocations_[a-z_]+)"' "$r/drive.json"
grep -c '"reason"' "$r/drive.json" | sed 's/^/stops: /' || true
exit $rc
