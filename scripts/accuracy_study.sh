#!/usr/bin/env bash
# Error against run time: runs the validation cases of the study (the [.study] test cases, each
# on a ladder of spacings, each half the last, and where the CFL sets the step two CFL factors)
# on one backend, and keeps one JSON line per run in docs/accuracy/study_<backend>.jsonl as the
# run ends (a case's earlier lines there are replaced); then scripts/accuracy_report.py rewrites
# ACCURACY.md and docs/images/accuracy_<case>.png from every series kept.
#   scripts/accuracy_study.sh [cpu|cuda] [TESTS_BINARY]     (default: cpu, build/tests/mmsim_tests)
# Environment: STUDY_CASES (default: all eight below), LEVELS (the ladder's length for every
# case; by default 4 on a GPU, 3 for the columns, and on the CPU what this 2-core class of
# machine runs in a few minutes a case), COMMIT (recorded with each run; default: git's HEAD), REPORT=0 (no report).
set -euo pipefail
cd "$(dirname "$0")/.."
backend=${1:-cpu}
tests=${2:-build/tests/mmsim_tests}
[ -x "$tests" ] || { echo "accuracy_study: no test binary at $tests (scripts/build.sh)" >&2; exit 66; }
commit=${COMMIT:-$(git rev-parse --short HEAD 2>/dev/null || echo unknown)}
out=docs/accuracy/study_$backend.jsonl
mkdir -p docs/accuracy
touch "$out"
declare -A name=([conduction]="study: conduction*" [stefan]="study: Stefan*" [hydrostatic]="study: hydrostatic*"
                 [dam_break]="study: dam break*" [cantilever]="study: cantilever*" [column]="study: granular column*"
                 [rotating_cube]="study: rotating cube*" [cahn_hilliard]="study: Cahn-Hilliard*")
declare -A cpu_levels=([conduction]=4 [stefan]=4 [hydrostatic]=2 [dam_break]=2 [cantilever]=2 [column]=1
                       [rotating_cube]=2 [cahn_hilliard]=3)
declare -A gpu_levels=([column]=3)
# Keeps each run as it ends, so that a study stopped part way (a job's time limit) loses no
# finished run: a case's earlier runs on this backend go at its first new one (column_a0.9 and
# column_a2.0 each at its own), and each new run is stamped with the date and commit.
merge=$(cat <<'PY'
import datetime, json, os, sys
path, commit = sys.argv[1:]
stamp = {"date": datetime.date.today().isoformat(), "commit": commit}
lines = [l for l in open(path) if l.strip()]
renewed = set()
for line in sys.stdin:
    if not line.strip():
        continue
    run = {**json.loads(line), **stamp}
    if run["case"] not in renewed:
        renewed.add(run["case"])
        lines = [l for l in lines if json.loads(l)["case"] != run["case"]]
    lines.append(json.dumps(run, sort_keys=True) + "\n")
    with open(path + ".tmp", "w") as f:
        f.writelines(lines)
    os.replace(path + ".tmp", path)
    print(line, end="", flush=True)
if not renewed:
    print("accuracy_study: the case printed no runs", file=sys.stderr)
    sys.exit(70)
PY
)
for case in ${STUDY_CASES:-conduction stefan cahn_hilliard hydrostatic dam_break cantilever rotating_cube column}; do
  [ -n "${name[$case]:-}" ] || { echo "accuracy_study: no case '$case' (${!name[*]})" >&2; exit 64; }
  levels=${LEVELS:-$([ "$backend" = cuda ] && echo "${gpu_levels[$case]:-4}" || echo "${cpu_levels[$case]}")}
  echo "== $case: $levels spacings on $backend"
  MMSIM_TEST_BACKEND=$backend MMSIM_STUDY_LEVELS=$levels "$tests" "${name[$case]}" |
    sed -un 's/^study: //p' | /usr/bin/python3 -c "$merge" "$out" "$commit"
done
[ "${REPORT:-1}" = 0 ] || /usr/bin/python3 scripts/accuracy_report.py
