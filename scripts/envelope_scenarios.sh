#!/usr/bin/env bash
# Seed 001's scenarios (Section V; docs/envelope.md) on the rows scripts/envelope_data.sh made:
#   I    one route's passes split: every other offset (in order) trains, the rest test
#   II   train on route A's passes, test on route B's      III  B -> A
#   X    (not in the seed) train on the hallway and the terrace, test on the forest
# for each descriptor; prints one markdown row per scenario and descriptor, with the F1 a
# predictor that always says "success" would get on the same test rows (the base rate).
#   scripts/envelope_scenarios.sh [DATA_DIR] [A] [B]   (default /tmp/tnr-envelope forest-1 forest-2)
set -euo pipefail
cd "$(dirname "$0")/.."
export TNR_CONFIG_DIR="${TNR_CONFIG_DIR:-$PWD/config}"
data=${1:-/tmp/tnr-envelope} A=${2:-forest-1} B=${3:-forest-2}
tnr=${TNR:-build/tools/tnr}
rows=${MAX_ROWS:-600}
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
files() {  # a route's data files, by offset
  for f in "$data/$1"/data_*.csv; do o=${f##*/data_}; echo "${o%.csv} $f"; done | sort -g | cut -d' ' -f2-
}
split_half() {  # $1 route, $2 0|1: every other pass by offset
  files "$1" | awk -v p="$2" 'NR % 2 == p'
}
base_f1() {  # F1 of "always success" on the test files
  awk -F, 'FNR > 1 { n++; s += $6 } END { p = n ? s / n : 0; printf "%.3f", (p > 0 ? 2 * p / (1 + p) : 0) }' "$@"
}
run() {  # name descriptor "train files" "test files"
  local name=$1 d=$2 train=$3 test=$4
  # shellcheck disable=SC2086
  "$tnr" envelope train --data $train -o "$work/m.json" --descriptor "$d" --max-rows "$rows" --json > "$work/t.json"
  # shellcheck disable=SC2086
  "$tnr" envelope eval --model "$work/m.json" --data $test --json > "$work/e.json"
  python3 - "$name" "$d" "$work/t.json" "$work/e.json" "$(base_f1 $test)" <<'PY'
import json, sys
name, d, t, e, base = sys.argv[1:6]
t, e = json.load(open(t)), json.load(open(e))
print(f"| {name} | {d} | {t['n']} | {e['n']} | {e['f1']:.3f} | {e['precision']:.3f} | {e['recall']:.3f} | {e['rmse']:.4f} | {base} | {t['theta']['l_d']:.3g} | {t['seconds']:.1f} |")
PY
}
echo "| scenario | descriptor | train rows | test rows | F1 | precision | recall | RMSE of y | F1 of always-success | l_d (m) | train s |"
echo "|---|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|"
for d in class_histogram ring_sector geometry; do
  run "I ($A)" "$d" "$(split_half "$A" 1)" "$(split_half "$A" 0)"
  run "II ($A -> $B)" "$d" "$(files "$A")" "$(files "$B")"
  run "III ($B -> $A)" "$d" "$(files "$B")" "$(files "$A")"
  if [[ -d $data/hallway-1 && -d $data/terrace-1 ]]; then
    run "X (hallway + terrace -> $A)" "$d" "$(files hallway-1) $(files terrace-1)" "$(files "$A")"
  fi
done
