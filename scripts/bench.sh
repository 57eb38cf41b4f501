#!/usr/bin/env bash
# Solver speed: ms/step and particle-steps/s, on the backend given (default auto), with the
# device's name; no files are written. Cases: the dam break at about 100k and 1M particles
# (spacing chosen for the count, the slab made deeper so the column stays a column), and the
# paper's scenes at their own particle counts (jelly, sand_column_a0.9, sand_column_a2.0,
# butter_bunny, egg).
#   scripts/bench.sh [path/to/mmsim] [backend]
#   BENCH_CASES="100k 1M jelly sand_column_a0.9 sand_column_a2.0 butter_bunny egg" BENCH_STEPS=200
#   BENCH_CONFIGS=DIR: the scenes from DIR instead of configs/ (an older tree's, for an older
#   build that refuses today's keys: scripts/bench_compare.sh against it)
#   BENCH_PASSES=1: each case also times its passes (mmsim bench --passes), in the JSON's "passes"
set -euo pipefail
cd "$(dirname "$0")/.."
mmsim=${1:-build/mmsim}
backend=${2:-auto}
steps=${BENCH_STEPS:-200}
configs=${BENCH_CONFIGS:-configs}
passes=(); [ "${BENCH_PASSES:-0}" = 1 ] && passes=(--passes)
# name  spacing  depth   (the column is a x 2a x depth with a = 0.1 m)
cases=("100k 0.002 0.04" "1M 0.001 0.05")
only=${BENCH_CASES:-100k 1M jelly sand_column_a0.9 sand_column_a2.0 butter_bunny egg}
for c in "${cases[@]}"; do
  read -r label dx depth <<<"$c"
  [[ " $only " == *" $label "* ]] || continue
  "$mmsim" bench "$configs/dam_break.json" --backend "$backend" --steps "$steps" --warmup 20 "${passes[@]}" \
    --set simulation.particle_spacing="$dx" \
    --set "sources.0.max=[0.1,0.2,$depth]" \
    --set "boundaries.0.max=[0.6,0.3,$depth]" \
    --set "boundaries.1.max=[0.615,0.0,$(awk "BEGIN{print $depth + 0.015}")]" \
    --set "boundaries.1.min=[-0.015,-0.015,-0.015]" --json | sed "s/^/{\"case\":\"$label\",\"data\":/; s/$/}/"
done
for scene in jelly sand_column_a0.9 sand_column_a2.0 butter_bunny egg; do
  [[ " $only " == *" $scene "* ]] || continue
  "$mmsim" bench "$configs/$scene.json" --backend "$backend" --steps "$steps" --warmup 20 "${passes[@]}" --json |
    sed "s/^/{\"case\":\"$scene\",\"data\":/; s/$/}/"
done
