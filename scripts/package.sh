#!/usr/bin/env bash
# Builds the Debian package and prints its path (docs/deploy.md):
#   scripts/package.sh              configures build-package/ (Release, tnr only) if needed, builds, packs
#   scripts/package.sh BUILD_DIR    packs an existing build tree (e.g. build/, after scripts/test.sh)
# Installs what is missing first (scripts/setup.sh: dpkg-dev for dpkg-shlibdeps, file, lintian).
set -euo pipefail
cd "$(dirname "$0")/.."
source scripts/setup.sh

build=${1:-build-package}
if [[ ! -f $build/CMakeCache.txt ]]; then
  # The package holds tnr alone: no tests or benchmarks to compile for it.
  cmake -S . -B "$build" -DCMAKE_BUILD_TYPE=Release -DTNR_BUILD_TESTS=OFF -DTNR_BUILD_BENCHMARKS=OFF \
    "${TNR_CMAKE_CACHE[@]}" >/dev/null
fi
# The package target builds everything first. Its log goes to stderr; CPack names the package
# it made ("CPack: - package: PATH generated."), and that path alone goes to stdout.
log=$(cmake --build "$build" -j"$(nproc)" --target package | tee /dev/stderr)
deb=$(sed -n 's/^CPack: - package: \(.*\.deb\) generated\.$/\1/p' <<<"$log" | tail -1)
[[ -n $deb ]] || { echo "tnr package: CPack named no .deb" >&2; exit 1; }
echo "$deb"
