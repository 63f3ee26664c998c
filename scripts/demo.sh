#!/usr/bin/env bash
# Installs what is missing, builds tnr, and runs the main job on its built-in default.
set -euo pipefail
cd "$(dirname "$0")/.."
source scripts/setup.sh
cmake -S . -B build -DCMAKE_BUILD_TYPE=Release >/dev/null
cmake --build build -j"$(nproc)" --target tnr >/dev/null
exec build/tools/tnr demo "$@"
