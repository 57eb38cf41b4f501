#!/usr/bin/env bash
# Installs what is missing, builds, and runs the default scene (configs/dam_break.json); its
# caches go to out/dam_break/ (one HDF5 file per frame).
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/install_deps.sh
scripts/build.sh
build=${BUILD_DIR:-build}
"$build"/mmsim run configs/dam_break.json -o out/dam_break "$@"
echo "caches written to $(pwd)/out/dam_break"
