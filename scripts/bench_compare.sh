#!/usr/bin/env bash
# Speed regression check: runs scripts/bench.sh with two mmsim builds on the same machine,
# alternating (A, B, A, B, ...) so that both see the same clocks and thermals, and prints
# ms/step per case for each round and the ratio B / A of the per-case best.
#   scripts/bench_compare.sh MMSIM_A MMSIM_B [backend] [rounds]
#   BENCH_CASES, BENCH_STEPS and BENCH_CONFIGS as for scripts/bench.sh (both builds read the same scenes)
set -euo pipefail
cd "$(dirname "$0")/.."
a=$1
b=$2
backend=${3:-auto}
rounds=${4:-2}
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT
for r in $(seq 1 "$rounds"); do
  scripts/bench.sh "$a" "$backend" >"$out/a$r.json"
  scripts/bench.sh "$b" "$backend" >"$out/b$r.json"
done
# One line per case: the ms/step of every round of A, of B, and best(B) / best(A).
cat "$out"/a*.json | grep -o '"case":"[^"]*"' | sort -u | sed 's/"case":"\(.*\)"/\1/' | while read -r c; do
  msA=$(grep -h "\"case\":\"$c\"" "$out"/a*.json | grep -o '"ms_per_step":[0-9.e+-]*' | cut -d: -f2 | paste -sd' ')
  msB=$(grep -h "\"case\":\"$c\"" "$out"/b*.json | grep -o '"ms_per_step":[0-9.e+-]*' | cut -d: -f2 | paste -sd' ')
  awk -v c="$c" -v a="$msA" -v b="$msB" 'BEGIN {
    na = split(a, x, " "); nb = split(b, y, " "); ba = x[1]; bb = y[1];
    for (i = 2; i <= na; ++i) if (x[i] < ba) ba = x[i];
    for (i = 2; i <= nb; ++i) if (y[i] < bb) bb = y[i];
    printf "%-18s A %-24s B %-24s B/A %.3f\n", c, a, b, bb / ba }'
done
grep -ho '"device":"[^"]*"' "$out"/a1.json | sort -u
