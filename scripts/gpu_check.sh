#!/usr/bin/env bash
# On a machine with a GPU and no dev packages: unpacks a bundle (scripts/make_bundle.sh) and the
# test binary built beside it, runs the GPU parity and unit tests (the neighbour-grid tests run
# on the CUDA backend too when a GPU answers), the command-line tests against the bundled mmsim,
# and the benchmark on both backends. Logs go to LOG_DIR (default ./gpu-check-logs).
#   scripts/gpu_check.sh BUNDLE.tar.gz MMSIM_TESTS_BINARY
set -uo pipefail
cd "$(dirname "$0")/.."
bundle=$1
tests_bin=$2
logs=${LOG_DIR:-gpu-check-logs}
mkdir -p "$logs"
stage=$(mktemp -d)
tar -C "$stage" -xzf "$bundle"
export LD_LIBRARY_PATH="$stage/mmsim-bundle/lib${LD_LIBRARY_PATH:+:$LD_LIBRARY_PATH}"
export MMSIM_SOURCE_DIR=$PWD
mmsim="$stage/mmsim-bundle/mmsim"
status=0
nvidia-smi -L | tee "$logs/gpu.txt"
"$tests_bin" "[gpu]" -s >"$logs/parity.log" 2>&1 || status=1
grep -E "device:|after|FAILED|passed|failed" "$logs/parity.log"
"$tests_bin" "[unit],[io]" >"$logs/unit.log" 2>&1 || status=1
tail -2 "$logs/unit.log"
tests/cli_test.sh "$mmsim" . >"$logs/cli.log" 2>&1 || status=1
tail -1 "$logs/cli.log"
BENCH_STEPS=${BENCH_STEPS:-200} scripts/bench.sh "$mmsim" cuda 2>"$logs/bench_cuda.err" | tee "$logs/bench_cuda.json" || status=1
BENCH_CASES="100k jelly" BENCH_STEPS=20 scripts/bench.sh "$mmsim" cpu 2>"$logs/bench_cpu.err" | tee "$logs/bench_cpu.json" || status=1
exit $status
