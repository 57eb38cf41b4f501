#!/usr/bin/env bash
# Stability on stiff and extreme settings: runs small scenes at the ends of each parameter's range
# (Young's modulus from a gel to steel, Poisson's ratio to 0.499, friction angle and cohesion of
# sand, a density ratio of 10 between liquids in contact, a 20 m/s impact, fast spin, spacings
# from twice to a quarter of the base's), each under a time limit, and judges each run:
#   - exit 0: its energy (kinetic + gravitational + elastic, run.json) never rises more than 5 %
#     of the energy it started with above the floor (the walls are static: they do no work), and
#     no particle centre over the floor ever lies below its face (spray that left over the
#     floor's edge falls past it);
#   - exit 70: stopped with a named cause (run.json's message);
#   - anything else, a NaN written to a frame, or the time limit: a failure.
# One JSON line per case goes to docs/accuracy/sweep_<backend>.jsonl; scripts/accuracy_report.py
# puts the table into ACCURACY.md.
#   scripts/stability_sweep.sh [cpu|cuda] [MMSIM]      (default: cpu, build/mmsim)
# Environment: SWEEP_CASES (names, default all), SWEEP_LIMIT_S (600 per case), SWEEP_THREADS,
# COMMIT (recorded with each case; default: git's HEAD), SWEEP_RUNS=DIR (keep each case's run
# folder there), SWEEP_JUDGE_ONLY=1 (judge the folders an earlier run kept in SWEEP_RUNS, with
# no new runs: for a GPU node whose python3 has no h5py; the backend argument must match).
set -uo pipefail
cd "$(dirname "$0")/.."
backend=${1:-cpu}
mmsim=${2:-build/mmsim}
limit=${SWEEP_LIMIT_S:-600}
[ "${SWEEP_JUDGE_ONLY:-0}" = 1 ] || [ -x "$mmsim" ] || { echo "stability_sweep: no mmsim at $mmsim (scripts/build.sh)" >&2; exit 66; }
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
runs=${SWEEP_RUNS:-$work}
mkdir -p "$runs"
out=docs/accuracy/sweep_$backend.jsonl
commit=${COMMIT:-$(git rev-parse --short HEAD 2>/dev/null || echo unknown)}
mkdir -p docs/accuracy

# The base: an elastic cube of 10 cm at 1 cm spacing, its bottom a spacing above a rough floor,
# thrown down at 2 m/s; 0.05 s, enough for the impact and the rebound to begin.
cat > "$work/cube.json" <<'EOF'
{"name": "sweep",
 "simulation": {"particle_spacing": 0.01, "fps": 100, "frames": 5},
 "materials": {"body": {"kind": "elastic", "density": 1000, "youngs_modulus": 1e5, "poisson_ratio": 0.3}},
 "sources": [{"shape": "box", "min": [-0.05, 0.01, -0.05], "max": [0.05, 0.11, 0.05], "material": "body",
              "velocity": [0, -2, 0]}],
 "boundaries": [{"shape": "box", "mode": "solid", "min": [-0.15, -0.03, -0.15], "max": [0.15, 0, 0.15],
                 "friction": 0.3}]}
EOF
# A sand column of radius 5 cm and height 5 cm on the rough floor, 0.2 s of its collapse.
cat > "$work/sand.json" <<'EOF'
{"name": "sweep",
 "simulation": {"particle_spacing": 0.01, "fps": 50, "frames": 10},
 "materials": {"sand": {"kind": "granular", "density": 1600, "youngs_modulus": 5e5, "poisson_ratio": 0.3,
                        "friction_angle": 30, "artificial_viscosity": 0.2}},
 "sources": [{"shape": "cylinder", "center": [0, 0, 0], "radius": 0.05, "height": 0.05, "material": "sand"}],
 "boundaries": [{"shape": "box", "mode": "solid", "min": [-0.2, -0.03, -0.2], "max": [0.2, 0, 0.2],
                 "friction": 0.7}]}
EOF
# Heavy liquid over light, density ratio 10, in a closed tank: 0.2 s of the overturn.
cat > "$work/liquids.json" <<'EOF'
{"name": "sweep",
 "simulation": {"particle_spacing": 0.01, "fps": 50, "frames": 10},
 "materials": {"light": {"kind": "fluid", "density": 100, "artificial_viscosity": 0.1},
               "heavy": {"kind": "fluid", "density": 1000, "artificial_viscosity": 0.1}},
 "sources": [{"shape": "box", "min": [0, 0, 0], "max": [0.1, 0.05, 0.05], "material": "light"},
             {"shape": "box", "min": [0, 0.05, 0], "max": [0.1, 0.1, 0.05], "material": "heavy"}],
 "boundaries": [{"shape": "box", "mode": "container", "min": [0, 0, 0], "max": [0.1, 0.15, 0.05]}]}
EOF

# name | scene | overrides (space-separated --set values). The cube takes its default operators
# (the quadratic fit); the _sph cases repeat on `sph` those where the operators decide the outcome.
cases=(
  "E_1e3|cube|materials.body.youngs_modulus=1e3"
  "E_1e5|cube|"
  "E_1e7|cube|materials.body.youngs_modulus=1e7"
  "E_1e9|cube|materials.body.youngs_modulus=1e9"
  "E_2e11_steel|cube|materials.body.youngs_modulus=2e11 materials.body.density=7850"
  "nu_0|cube|materials.body.poisson_ratio=0"
  "nu_0.45|cube|materials.body.poisson_ratio=0.45"
  "nu_0.499|cube|materials.body.poisson_ratio=0.499"
  "impact_20mps|cube|sources.0.velocity=[0,-20,0]"
  "impact_5mps|cube|sources.0.velocity=[0,-5,0]"
  "impact_10mps|cube|sources.0.velocity=[0,-10,0]"
  "spin_60radps|cube|sources.0.velocity=[0,0,0] sources.0.angular_velocity=[0,60,20]"
  "E_1e9_sph|cube|materials.body.youngs_modulus=1e9 materials.body.stress_operators=sph"
  "E_2e11_steel_sph|cube|materials.body.youngs_modulus=2e11 materials.body.density=7850 materials.body.stress_operators=sph"
  "impact_20mps_sph|cube|sources.0.velocity=[0,-20,0] materials.body.stress_operators=sph"
  "spin_60radps_sph|cube|sources.0.velocity=[0,0,0] sources.0.angular_velocity=[0,60,20] materials.body.stress_operators=sph"
  "spacing_2x|cube|simulation.particle_spacing=0.02"
  "spacing_half|cube|simulation.particle_spacing=0.005"
  "spacing_quarter|cube|simulation.particle_spacing=0.0025"
  "phi_15|sand|materials.sand.friction_angle=15"
  "phi_50|sand|materials.sand.friction_angle=50"
  "cohesion_1e4|sand|materials.sand.cohesion=1e4"
  "cohesion_1e6|sand|materials.sand.cohesion=1e6"
  "density_ratio_10|liquids|"
)
want=" ${SWEEP_CASES:-} "
for c in "${cases[@]}"; do
  IFS='|' read -r name scene sets <<<"$c"
  [ -z "${SWEEP_CASES:-}" ] || [[ "$want" == *" $name "* ]] || continue
  args=()
  for s in $sets; do args+=(--set "$s"); done
  dir=$runs/$name
  if [ "${SWEEP_JUDGE_ONLY:-0}" != 1 ]; then
    start=$(date +%s.%N)
    timeout "$limit" "$mmsim" run "$work/$scene.json" -o "$dir" --backend "$backend" "${args[@]}" \
      --set output.grids=[] ${SWEEP_THREADS:+--threads $SWEEP_THREADS} --progress none >"$runs/$name.log" 2>&1
    echo "$? $(awk -v a="$start" -v b="$(date +%s.%N)" 'BEGIN { print b - a }')" >"$runs/$name.exit"
  fi
  [ -f "$runs/$name.exit" ] || continue
  read -r rc wall <"$runs/$name.exit"
  if ! /usr/bin/python3 -c 'import h5py' 2>/dev/null; then
    echo "stability_sweep: $name: exit $rc in $wall s; no h5py to judge it here (SWEEP_JUDGE_ONLY)" >&2
    continue
  fi
  /usr/bin/python3 - "$name" "$scene" "$sets" "$rc" "$wall" "$dir" "$backend" "$out" "$commit" <<'PY'
import datetime, glob, json, math, sys
import h5py
name, scene, sets, rc, wall, folder, backend, out, commit = sys.argv[1:]
rc, wall = int(rc), float(wall)
row = {"case": name, "scene": scene, "set": sets, "backend": backend, "exit": rc, "wall_s": round(wall, 1),
       "date": datetime.date.today().isoformat(), "commit": commit}
try:
    run = json.load(open(f"{folder}/run.json"))
except (OSError, ValueError):
    run = {}
row.update(steps=run.get("steps", {}).get("total"), message=run.get("message", ""), device=run.get("device", ""))
energy = run.get("energy_J", [])
reach = {"cube": 0.15, "sand": 0.2}.get(scene, math.inf)  # the floor's half width in x and z
lowest, finite = math.inf, True
for path in sorted(glob.glob(f"{folder}/sweep.[0-9][0-9][0-9][0-9].h5")):
    with h5py.File(path, "r") as f:
        x = f["position"][:]
        finite = finite and bool((abs(x) < 1e30).all())
        over = (abs(x[:, 0]) < reach) & (abs(x[:, 2]) < reach)
        if over.any():
            lowest = min(lowest, float(x[over, 1].min()))
if energy:
    e0 = energy[0]["total"]
    row["energy_gain"] = max(e["total"] for e in energy) - e0
    row["energy_start_J"] = e0
row["lowest_m"] = None if lowest == math.inf else lowest
if rc == 0:
    gain_ok = energy and row["energy_gain"] <= 0.05 * abs(row["energy_start_J"])
    wall_ok = lowest >= 0.0
    row["verdict"] = "bounded" if gain_ok and wall_ok and finite else "FAILED: " + ", ".join(
        w for w, bad in (("energy gained", not gain_ok), ("a centre below the floor", not wall_ok),
                         ("non-finite positions", not finite)) if bad)
elif rc == 70:
    row["verdict"] = "stopped (70): " + row["message"] if row["message"] else "FAILED: exit 70 without a cause"
elif rc == 124:
    row["verdict"] = "FAILED: hang (time limit)"
else:
    row["verdict"] = f"FAILED: exit {rc}"
print(json.dumps(row))
try:
    kept = [l for l in open(out) if l.strip() and json.loads(l)["case"] != name]
except OSError:
    kept = []
open(out, "w").writelines(kept + [json.dumps(row, sort_keys=True) + "\n"])
PY
done
