#!/usr/bin/env bash
# Envelope training data (seed 001, Section V-A; docs/envelope.md): for each route, one teach
# pass (taught, pruned), then repeat passes at the seed's seven lateral offsets and four wider
# ones, each starting on the taught path and reaching its offset 5 m along (5 m per metre past
# 1 m; `--offset-ramp`: a pass that starts more than 0.75 m off never acquires, by rule), localised by `tnr repeat` and turned into
# training rows by `tnr envelope data`. OFFSETS="..." replaces the list.
#   scripts/envelope_data.sh [OUT_DIR] [ROUTE ...]     ROUTE = WORLD:SEED (default forest:1 forest:2 hallway:1 terrace:1 underpass:1)
# Writes OUT_DIR/WORLD-SEED/data_OFFSET.csv. Reuses what a previous run left.
set -euo pipefail
cd "$(dirname "$0")/.."
export TNR_CONFIG_DIR="${TNR_CONFIG_DIR:-$PWD/config}"
out=${1:-/tmp/tnr-envelope}
shift || true
routes=("$@")
((${#routes[@]})) || routes=(forest:1 forest:2 hallway:1 terrace:1 underpass:1)
tnr=${TNR:-build/tools/tnr}
# The seed's seven offsets, then four wider ones: a LiDAR localises well past 1 m (the forest
# still succeeds on ~90 % of its scans there), so the edge of its envelope lies beyond the
# seed's grid. Not in the hallway: it is 2.2 m wide, and 1 m off is already at its wall.
seed_offsets="-1 -0.5 -0.25 0 0.25 0.5 1"
wide_offsets="-2 -1.5 1.5 2"
for route in "${routes[@]}"; do
  world=${route%%:*} seed=${route##*:}
  d=$out/$world-$seed
  mkdir -p "$d"
  if [[ ! -f $d/pruned.tnrmap ]]; then
    $tnr sim --world "$world" --seed "$seed" --pass teach --out "$d/teach" >/dev/null
    $tnr teach --lidar "$d/teach/lidar.pcap" --base "$d/teach/base.candump" --out "$d/dense.tnrmap" >/dev/null
    $tnr prune "$d/dense.tnrmap" -o "$d/pruned.tnrmap" --threads "${PRUNE_THREADS:-2}" >/dev/null 2>&1
  fi
  offsets=(${OFFSETS:-$seed_offsets $([[ $world == hallway ]] || echo "$wide_offsets")})
  for off in "${offsets[@]}"; do
    [[ -f $d/data_$off.csv ]] && continue
    r=$d/repeat_$off
    # Out to 1 m over 5 m; wider offsets over 5 m per metre (a heading at most 17 deg off the path).
    ramp=$(awk -v o="$off" 'BEGIN { a = o < 0 ? -o : o; print 5 * (a > 1 ? a : 1) }')
    $tnr sim --world "$world" --seed "$seed" --pass repeat --offset "$off" --offset-ramp "$ramp" --out "$r" >/dev/null
    $tnr repeat --map "$d/pruned.tnrmap" --lidar "$r/lidar.pcap" --base "$r/base.candump" --out "$r/traj.csv" >/dev/null 2>&1 || true
    $tnr envelope data --map "$d/pruned.tnrmap" --traj "$r/traj.csv" --truth "$r/groundtruth.csv" \
      --teach-truth "$d/teach/groundtruth.csv" -o "$d/data_$off.csv"
    rm -f "$r/lidar.pcap"  # 100-300 MB a pass; the rows are what is kept
  done
done
