#!/usr/bin/env bash
# Installs what is missing, builds tnr, and runs the main job on its built-in default.
set -euo pipefail
cd "$(dirname "$0")/.."
source scripts/setup.sh
cmake -S . -B build -DCMAKE_BUILD_TYPE=Release >/dev/null
cmake --build build -j"$(nproc)" --target tnr >/dev/null
# This checkout's config/, also on a machine where the package installed /etc/tnr (which tnr
# would otherwise prefer: docs/deploy.md); a TNR_CONFIG_DIR already set is kept.
export TNR_CONFIG_DIR="${TNR_CONFIG_DIR:-$PWD/config}"
exec build/tools/tnr demo "$@"
