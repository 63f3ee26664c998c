#!/usr/bin/env bash
# Rebuilds config/envelope_model.json, the model `tnr envelope predict` uses without --model
# (docs/envelope.md "The shipped model"): the training rows of scripts/envelope_data.sh on its
# default routes (five simulated worlds), then `tnr envelope train` on all of them with the
# descriptor the scenarios chose. About 40 minutes on a 2-core machine, most of it simulation.
#   scripts/envelope_model.sh [DATA_DIR] [OUT_MODEL]
set -euo pipefail
cd "$(dirname "$0")/.."
data=${1:-/tmp/tnr-envelope}
out=${2:-config/envelope_model.json}
tnr=${TNR:-build/tools/tnr}
export TNR_CONFIG_DIR="${TNR_CONFIG_DIR:-$PWD/config}"
scripts/envelope_data.sh "$data"
mapfile -t files < <(ls "$data"/*/data_*.csv)
"$tnr" envelope train --data "${files[@]}" -o "$out" --descriptor "${DESCRIPTOR:-ring_sector}" --max-rows "${MAX_ROWS:-1500}"
