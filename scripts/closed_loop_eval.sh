#!/usr/bin/env bash
# The closed-loop evidence of docs/closed_loop.md, per world: taught by `tnr sim --pass teach` +
# `tnr teach`, pruned, then driven by `tnr repeat --drive` against `tnr sim --serve` (same world
# and seed) at each offset; the served robot's ground truth against the taught pass's true path.
#   scripts/closed_loop_eval.sh [OUT_DIR] [WORLD ...]     (default: every world, offsets 0 and 0.5)
# Prints one table row per world and offset. Real time: minutes per world.
set -euo pipefail
cd "$(dirname "$0")/.."
export TNR_CONFIG_DIR="${TNR_CONFIG_DIR:-$PWD/config}"  # the checkout's, even where the package put /etc/tnr
out=${1:-/tmp/tnr-closed-loop}
shift || true
worlds=("$@")
((${#worlds[@]})) || worlds=(hallway terrace forest underpass loop)
tnr=${TNR:-build/tools/tnr}
mkdir -p "$out"
echo "| world | offset | completed | stops | distance | true offset mean | |error| mean / max (after 2.5 m) | localised | scan->pose p99 | command Hz | allocations |"
echo "|---|---:|---|---:|---:|---:|---:|---:|---:|---:|---:|"
for w in "${worlds[@]}"; do
  d=$out/$w
  mkdir -p "$d"
  [[ -f $d/pruned.tnrmap ]] || {
    $tnr sim --world "$w" --pass teach --out "$d/teach" >/dev/null
    $tnr teach --lidar "$d/teach/lidar.pcap" --base "$d/teach/base.candump" --out "$d/dense.tnrmap" >/dev/null
    $tnr prune "$d/dense.tnrmap" -o "$d/pruned.tnrmap" --threads "${PRUNE_THREADS:-2}" >/dev/null
  }
  for offset in ${OFFSETS:-0 0.5}; do
    r=$d/drive_$offset
    rm -rf "$r" && mkdir -p "$r"
    $tnr sim --world "$w" --serve --seconds 900 --out "$r/served" 2>"$r/serve.err" &
    robot=$!
    for _ in $(seq 100); do [[ -f $r/served/meta.json ]] && break; sleep 0.1; done
    lidar=$(sed -n 's/.*"lidar_uri": *"\([^"]*\)".*/\1/p' "$r/served/meta.json")
    base=$(sed -n 's/.*"base_uri": *"\([^"]*\)".*/\1/p' "$r/served/meta.json")
    $tnr repeat --map "$d/pruned.tnrmap" --lidar "$lidar" --base "$base" --drive --offset "$offset" \
      --out "$r/traj.csv" --json >"$r/drive.json" 2>"$r/drive.err" || true
    kill -TERM $robot; wait $robot || true
    $tnr eval --traj "$r/traj.csv" --map "$d/pruned.tnrmap" --truth "$r/served/groundtruth.csv" \
      --teach-truth "$d/teach/groundtruth.csv" --rows "$r/rows.csv" --json >"$r/eval.json" || true
    length=$(awk -F, 'NR>1 && $8>m {m=$8} END {print m}' "$r/rows.csv")
    err=$(awk -F, -v o="$offset" -v L="$length" 'NR>1 && $7!="" && $8>2.5 && $8<L-0.3 {e=$7-o; if(e<0)e=-e; s+=e; n++; if(e>m)m=e}
               END {if(n) printf "%.1f / %.1f cm", 100*s/n, 100*m; else print "-"}' "$r/rows.csv")
    num() { sed -n "s/.*\"$1\": *\([-0-9.e+]*\).*/\1/p" "$2" | head -1; }
    completed=$(sed -n 's/.*"completed": *\([a-z]*\).*/\1/p' "$r/drive.json" | head -1)
    stops=$(grep -c '"reason"' "$r/drive.json" || true)
    printf "| %s | %s | %s | %s | %.1f m | %.3f m | %s | %.1f %% | %.1f ms | %.2f | %s |\n" "$w" "$offset" "$completed" "$stops" \
      "$(num distance_m "$r/drive.json")" "$(num true_cross_track_mean_m "$r/eval.json")" "$err" \
      "$(awk "BEGIN{print 100*$(num localised_fraction "$r/drive.json")}")" "$(num scan_to_pose_ms_p99 "$r/drive.json")" \
      "$(num command_hz "$r/drive.json")" "$(num allocations_after_start "$r/drive.json")"
  done
done
