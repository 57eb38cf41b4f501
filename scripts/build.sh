#!/usr/bin/env bash
# Configures and builds mmsim into BUILD_DIR (default build/). CUDA is compiled when nvcc is
# found (sm_90 unless CMAKE_CUDA_ARCHITECTURES is set); MMSIM_CUDA=OFF forces a CPU-only build.
set -euo pipefail
cd "$(dirname "$0")/.."
build=${BUILD_DIR:-build}
args=(-DCMAKE_BUILD_TYPE=Release -DMMSIM_CUDA="${MMSIM_CUDA:-AUTO}")
[ -n "${CMAKE_CUDA_ARCHITECTURES:-}" ] && args+=(-DCMAKE_CUDA_ARCHITECTURES="$CMAKE_CUDA_ARCHITECTURES")
cmake -S . -B "$build" "${args[@]}" >/dev/null
cmake --build "$build" -j "$(nproc)"
