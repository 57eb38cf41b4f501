#!/usr/bin/env bash
# Installs what is missing, builds, and runs the test suite. The GPU parity tests (ctest label
# gpu) run only where a CUDA device answers; everywhere else they are left out.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/install_deps.sh
scripts/build.sh
build=${BUILD_DIR:-build}
labels=(-LE gpu)
if command -v nvidia-smi >/dev/null 2>&1 && nvidia-smi -L >/dev/null 2>&1; then labels=(); fi
ctest --test-dir "$build" --output-on-failure "${labels[@]}"
