#!/usr/bin/env bash
# Builds and runs the Google Benchmark programs, and the npm peer decoder on the same capture
# when node/npm are available. Figures go in docs/BENCHMARKS.md with the machine and date.
set -euo pipefail
cd "$(dirname "$0")/.."
source scripts/setup.sh
cmake -S . -B build -DCMAKE_BUILD_TYPE=Release >/dev/null
cmake --build build -j"$(nproc)" --target bench_hdl32e_decode bench_base_odometry bench_sim_world bench_sim >/dev/null
capture=tests/data/kitware-veloview-monterey/monterey-first-100-packets.pcap
echo "== tnr (one core)"
taskset -c 0 build/tests/bench/bench_hdl32e_decode --benchmark_repetitions=5 --benchmark_report_aggregates_only=true
echo "== tnr base decode + odometry (one core)"
taskset -c 0 build/tests/bench/bench_base_odometry --benchmark_repetitions=3 --benchmark_report_aggregates_only=true
echo "== tnr simulator: ray casts, and the whole route simulation (one core)"
taskset -c 0 build/tests/bench/bench_sim_world
taskset -c 0 build/tests/bench/bench_sim
if command -v node >/dev/null && command -v npm >/dev/null; then
  echo "== peer: @foxglove/velodyne-cloud (one core)"
  mkdir -p build/peer
  [[ -d build/peer/node_modules/@foxglove/velodyne-cloud ]] ||
    (cd build/peer && npm install --silent --no-audit --no-fund @foxglove/velodyne-cloud@1.0.1 >/dev/null)
  taskset -c 0 node tests/bench/foxglove_peer.mjs "$PWD/build/peer/node_modules" "$capture" 5
else
  echo "(node/npm not found: the peer measurement is skipped)"
fi
