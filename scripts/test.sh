#!/usr/bin/env bash
# Installs what is missing, builds, and runs the test suite, one ctest entry per test case on
# all cores. The GPU parity tests (ctest label gpu) run only where a CUDA device answers;
# everywhere else they are left out. Ends with the ten slowest tests.
# Usage: scripts/test.sh [--full]   --full: the validation cases at full length
#                                   (MMSIM_FULL_VALIDATION=1, tests/validation_support.h)
set -euo pipefail
cd "$(dirname "$0")/.."
for arg in "$@"; do
  case $arg in
    --full) export MMSIM_FULL_VALIDATION=1 ;;
    *) echo "usage: scripts/test.sh [--full]" >&2; exit 2 ;;
  esac
done
scripts/install_deps.sh
scripts/build.sh
build=${BUILD_DIR:-build}
labels=(-LE gpu)
if command -v nvidia-smi >/dev/null 2>&1 && nvidia-smi -L >/dev/null 2>&1; then labels=(); fi
# Each test process runs its own TBB pool over all cores; with one test per core the pools
# share the cores, and the last long test still gets all of them.
status=0
start=$(date +%s)
ctest --test-dir "$build" --output-on-failure -j "${MMSIM_TEST_JOBS:-$(nproc)}" "${labels[@]}" || status=$?
echo "tests: $(( $(date +%s) - start )) s wall"
echo "slowest tests (s):"
awk '/^[0-9]+\/[0-9]+ Testing: / { sub(/^[0-9]+\/[0-9]+ Testing: /, ""); name = $0 }
     /^Test time =/ { printf "%8.1f  %s\n", $4, name }' "$build/Testing/Temporary/LastTest.log" |
  sort -rn | sed -n 1,10p   # sed reads to the end: head would leave sort to die of SIGPIPE
exit "$status"
