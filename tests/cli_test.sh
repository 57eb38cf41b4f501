#!/usr/bin/env bash
# Command-line behaviour: exit codes a farm acts on, one-line messages naming the key or file,
# check writes nothing, run writes frames 0..frames, --frames writes only its range, the XDMF
# index names every frame on disk, a write that fails (file-size limit) is exit 74 and leaves
# every finished file whole, `mmsim info` reads what run wrote, `mmsim bench --passes` names its passes.
# Usage: cli_test.sh path/to/mmsim source_dir
set -u
mmsim=$1
src=$2
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
failures=0

expect() {  # expect CODE DESCRIPTION -- command...
  local want=$1 what=$2
  shift 3
  "$@" >"$work/stdout" 2>"$work/stderr"
  local got=$?
  if [ "$got" -ne "$want" ]; then
    echo "FAIL: $what: exit $got, expected $want"; sed 's/^/   | /' "$work/stderr" | tail -5
    failures=$((failures + 1))
  else
    echo "ok: $what (exit $got)"
  fi
}
expect_stderr() {  # expect_stderr PATTERN DESCRIPTION
  if ! grep -q -- "$1" "$work/stderr"; then
    echo "FAIL: $2: stderr lacks '$1'"; sed 's/^/   | /' "$work/stderr" | tail -5
    failures=$((failures + 1))
  fi
}

small() {  # a tiny, fast scene
  cat >"$work/small.json" <<JSON
{
  "name": "small",
  "simulation": {"particle_spacing": 0.02, "fps": 50, "frames": 3},
  "materials": {"water": {"kind": "fluid", "density": 1000}},
  "sources": [{"shape": "box", "min": [0, 0, 0], "max": [0.1, 0.1, 0.1], "material": "water"}],
  "boundaries": [{"shape": "box", "min": [0, 0, 0], "max": [0.2, 0.2, 0.1], "open": ["+y"]}]
}
JSON
}
small

expect 64 "no subcommand" -- "$mmsim"
expect 64 "unknown option" -- "$mmsim" run "$work/small.json" --bogus
expect 66 "missing scene file" -- "$mmsim" check "$work/nope.json"
expect_stderr "nope.json" "missing file is named"

printf '{ "name": "x", ' >"$work/broken.json"
expect 65 "JSON syntax error" -- "$mmsim" check "$work/broken.json"
expect_stderr "broken.json: not valid JSON" "syntax error names the file"

expect 65 "unknown key" -- "$mmsim" check "$work/small.json" --set simulation.fsp=3
expect_stderr 'simulation.fsp: unknown key; did you mean "fps"' "unknown key names path and nearest key"

expect 65 "out of range" -- "$mmsim" check "$work/small.json" --set simulation.particle_spacing=-1
expect_stderr "simulation.particle_spacing: = -1 is out of range: must be > 0" "range is named"

expect 64 "bad --set" -- "$mmsim" check "$work/small.json" --set nonsense
expect 64 "bad --frames" -- "$mmsim" run "$work/small.json" -o "$work/o1" --frames 5-2
expect 64 "--frames beyond the scene" -- "$mmsim" run "$work/small.json" -o "$work/o1" --frames 0-9

expect 0 "check" -- "$mmsim" check "$work/small.json"
if ! grep -q '"particles": 125' "$work/stdout"; then echo "FAIL: check reports 125 particles"; failures=$((failures + 1)); fi
[ -e out/small ] && { echo "FAIL: check wrote output"; failures=$((failures + 1)); }
grep -q '"steps_per_frame"' "$work/stdout" || { echo "FAIL: check prints no cost estimate"; failures=$((failures + 1)); }
# A speed of sound of 80 km/s (a typo for 80 m/s): 1.5e5 steps a frame, said before the first step.
expect 0 "check of a scene with 1.5e5 steps a frame" -- "$mmsim" check "$work/small.json" --set materials.water.speed_of_sound=80000
grep -q '"warning": "one frame needs' "$work/stdout" || { echo "FAIL: check does not warn of 1.5e5 steps a frame"; failures=$((failures + 1)); }
timeout -s INT 3 "$mmsim" run "$work/small.json" -o "$work/slow" --set materials.water.speed_of_sound=80000 >/dev/null 2>"$work/stderr"
expect_stderr "one frame needs" "run warns of 1.5e5 steps a frame at the start"

expect 0 "run" -- "$mmsim" run "$work/small.json" -o "$work/run" --backend cpu --progress lines
expect_stderr "frame 3/3 .* steps (set by cfl)" "each frame's log line names the bound that set its steps"
grep -q '"steps_set_by": {' "$work/run/run.json" || { echo "FAIL: run.json has no steps_set_by"; failures=$((failures + 1)); }
n=$(ls "$work/run" | grep -c '^small\.[0-9]\{4\}\.h5$')
[ "$n" -eq 4 ] || { echo "FAIL: run wrote $n frames, expected 4 (0..3)"; failures=$((failures + 1)); }
ls -a "$work/run" | grep -q tmp && { echo "FAIL: temporary files left"; failures=$((failures + 1)); }
# Each frame's energy: HDF5 attributes (J) and, per frame, in run.json.
h5dump -a energy_kinetic "$work/run/small.0003.h5" 2>/dev/null | grep -q 'H5T_IEEE_F64' ||
  { echo "FAIL: frame 3 has no energy_kinetic attribute"; failures=$((failures + 1)); }
[ "$(grep -o '"gravitational"' "$work/run/run.json" | wc -l)" -eq 4 ] ||
  { echo "FAIL: run.json lacks the energy of each of the 4 frames"; failures=$((failures + 1)); }

"$mmsim" run "$work/small.json" -o "$work/bnd" --set output.boundary=true --frames 0-0 --backend cpu 2>/dev/null
[ -f "$work/bnd/small.boundary.h5" ] || { echo "FAIL: output.boundary wrote no boundary file"; failures=$((failures + 1)); }

expect 0 "run --frames 2-3" -- "$mmsim" run "$work/small.json" -o "$work/range" --frames 2-3 --backend cpu
[ "$(ls "$work/range" | grep h5)" = "$(printf 'small.0002.h5\nsmall.0003.h5')" ] || {
  echo "FAIL: --frames 2-3 wrote: $(ls "$work/range" | tr '\n' ' ')"; failures=$((failures + 1)); }

xmf_frames() { grep -c '<Grid Name="frame ' "$1"; }
[ "$(xmf_frames "$work/run/small.xmf")" -eq 4 ] || { echo "FAIL: small.xmf does not name the 4 frames"; failures=$((failures + 1)); }
n=$(ls "$work/run" | grep -c '^small\.[0-9]\{4\}\.vdb$')
[ "$n" -eq 4 ] || { echo "FAIL: run wrote $n grid frames, expected 4"; failures=$((failures + 1)); }
# A second run of a range into the same folder keeps the index whole.
"$mmsim" run "$work/small.json" -o "$work/run" --frames 2-3 --backend cpu 2>/dev/null
[ "$(xmf_frames "$work/run/small.xmf")" -eq 4 ] || { echo "FAIL: a --frames rerun dropped frames from small.xmf"; failures=$((failures + 1)); }

expect 0 "info on a cache folder" -- "$mmsim" info "$work/run" --json
grep -q '"active_voxels"' "$work/stdout" || { echo "FAIL: info --json lists no grids"; failures=$((failures + 1)); }
expect 0 "info on a frame" -- "$mmsim" info "$work/run/small.0003.h5"
grep -q "125 particles" "$work/stdout" || { echo "FAIL: info does not count the particles"; failures=$((failures + 1)); }
expect 0 "bench with its passes" -- "$mmsim" bench "$work/small.json" --steps 2 --warmup 0 --passes --json --backend cpu
grep -q '"pass":"wcsph_forces"' "$work/stdout" || { echo "FAIL: bench --passes does not time the force pass"; failures=$((failures + 1)); }
expect 66 "info on a missing path" -- "$mmsim" info "$work/nothing.h5"

expect 65 "a field the scene does not have" -- "$mmsim" check "$work/small.json" --set 'output.particle_fields=["stress"]'
expect_stderr 'output.particle_fields\[0\]' "the unavailable field is named"
expect 65 "a grid the scene does not have" -- "$mmsim" check "$work/small.json" --set 'output.grids=["concentration"]'

# Disk full, as a file-size limit: the particle file of frame 0 fits, its grid file does not.
h5=$(stat -c %s "$work/run/small.0000.h5")
vdb=$(stat -c %s "$work/run/small.0000.vdb")
limit_kb=$(( (h5 + vdb) / 2 / 1024 ))
if [ "$vdb" -gt $(( h5 + 4096 )) ]; then
  expect 74 "write beyond a file-size limit" -- bash -c "ulimit -f $limit_kb; exec '$mmsim' run '$work/small.json' -o '$work/full' --backend cpu"
  expect_stderr "small.0000.vdb" "the failed file is named"
  "$mmsim" info "$work/full/small.0000.h5" >/dev/null 2>&1 || { echo "FAIL: the finished particle frame is unreadable"; failures=$((failures + 1)); }
  [ -e "$work/full/small.0000.vdb" ] && { echo "FAIL: a partial grid frame was left"; failures=$((failures + 1)); }
  ls -a "$work/full" | grep -q tmp && { echo "FAIL: temporary files left after the failed write"; failures=$((failures + 1)); }
  [ -e "$work/full/small.0001.h5" ] && { echo "FAIL: frames were written after the failure"; failures=$((failures + 1)); }
else
  echo "FAIL: the grid file is not larger than the particle file; the size-limit test cannot be set up"; failures=$((failures + 1))
fi
expect 74 "particle frame beyond a file-size limit" -- bash -c "ulimit -f $(( h5 / 2 / 1024 )); exec '$mmsim' run '$work/small.json' -o '$work/full_h5' --backend cpu"
expect_stderr "small.0000.h5: cannot write" "the failed particle file is named"
ls -A "$work/full_h5" | grep -q -E 'h5|vdb|tmp' && { echo "FAIL: a failed particle write left: $(ls -A "$work/full_h5")"; failures=$((failures + 1)); }

# Checkpoints and resume. A run is stopped three ways and resumed; its last frame must be
# byte for byte the uninterrupted run's: frames hold no time stamps (HDF5's object times are
# off), so equal data gives equal files.
S=(--backend cpu --set simulation.frames=20 --set simulation.particle_spacing=0.01 --set output.checkpoint_every=5 --set 'output.grids=[]')
expect 0 "the uninterrupted run that resumed runs are compared with" -- "$mmsim" run "$work/small.json" -o "$work/whole" "${S[@]}"
readable() {  # a frame through mmsim info, anything else through h5dump when it is there
  case $1 in
    */checkpoints/*) ! command -v h5dump >/dev/null || h5dump -H "$1" >/dev/null 2>&1 ;;
    *) "$mmsim" info "$1" >/dev/null 2>&1 ;;
  esac
}
same_as_whole() {  # same_as_whole DIR WHAT
  if ! cmp -s "$work/whole/small.0020.h5" "$1/small.0020.h5"; then
    echo "FAIL: $2: frame 20 differs from the uninterrupted run"; failures=$((failures + 1))
  else
    echo "ok: $2: frame 20 bitwise equal to the uninterrupted run"
  fi
}
expect 0 "run --frames 0-7" -- "$mmsim" run "$work/small.json" -o "$work/part" "${S[@]}" --frames 0-7
expect 0 "--resume after --frames" -- "$mmsim" run "$work/small.json" -o "$work/part" "${S[@]}" --resume
expect_stderr "resuming from .*small.0007.ckpt.h5" "resumes from the end-of-run checkpoint"
same_as_whole "$work/part" "resume after --frames 0-7"

"$mmsim" run "$work/small.json" -o "$work/term" "${S[@]}" 2>"$work/term.log" &
pid=$!; sleep 1; kill -TERM $pid; wait $pid; rc=$?
[ "$rc" -eq 75 ] || { echo "FAIL: SIGTERM gave exit $rc, expected 75"; failures=$((failures + 1)); }
grep -q '"exit_code": 75' "$work/term/run.json" || { echo "FAIL: run.json does not record exit 75"; failures=$((failures + 1)); }
grep -Eq '"wall_s": [1-9]|"wall_s": 0\.[0-9]*[1-9]' "$work/term/run.json" ||
  { echo "FAIL: run.json of the stopped run records no wall time"; failures=$((failures + 1)); }
expect 0 "--resume after SIGTERM" -- "$mmsim" run "$work/small.json" -o "$work/term" "${S[@]}" --resume
same_as_whole "$work/term" "resume after SIGTERM mid-frame"

# kill -9 at random moments: only whole frames and valid checkpoints are left, and a resume
# ends where the uninterrupted run does.
for delay in 0.3 0.9 1.6 2.4; do
  rm -rf "$work/k9"
  "$mmsim" run "$work/small.json" -o "$work/k9" "${S[@]}" 2>/dev/null &
  pid=$!; sleep $delay; kill -9 $pid 2>/dev/null; wait $pid 2>/dev/null
  for f in "$work/k9"/small.*.h5 "$work/k9"/checkpoints/*.h5; do
    [ -e "$f" ] || continue
    readable "$f" || { echo "FAIL: kill -9 after ${delay}s left a broken $f"; failures=$((failures + 1)); }
  done
  "$mmsim" run "$work/small.json" -o "$work/k9" "${S[@]}" --resume 2>/dev/null || {
    echo "FAIL: resume after kill -9 at ${delay}s"; failures=$((failures + 1)); }
  same_as_whole "$work/k9" "kill -9 after ${delay}s, then --resume"
done

# A corrupt newest checkpoint is refused and the one before it used.
rm -rf "$work/bad"
"$mmsim" run "$work/small.json" -o "$work/bad" "${S[@]}" --frames 0-12 2>/dev/null
newest=$(ls "$work/bad/checkpoints/"*.ckpt.h5 | tail -1)
printf 'garbage' | dd of="$newest" bs=1 seek=$(( $(stat -c %s "$newest") / 2 )) conv=notrunc status=none
expect 0 "--resume past a corrupt checkpoint" -- "$mmsim" run "$work/small.json" -o "$work/bad" "${S[@]}" --resume
expect_stderr "checksum mismatch" "the corrupt checkpoint is named and refused"
expect_stderr "resuming from .*small.0010.ckpt.h5" "the previous checkpoint is used"
same_as_whole "$work/bad" "resume from the previous checkpoint"

# A folder holding other settings' caches is refused without --force; a live run locks its folder.
expect 73 "a folder with other settings' caches" -- "$mmsim" run "$work/small.json" -o "$work/whole" "${S[@]}" --set simulation.fps=60
expect_stderr "pass --force" "the refusal says how to override"
expect 0 "--force" -- "$mmsim" run "$work/small.json" -o "$work/whole" "${S[@]}" --set simulation.fps=60 --frames 0-1 --force
"$mmsim" run "$work/small.json" -o "$work/locked" "${S[@]}" 2>/dev/null &
pid=$!; sleep 0.3
expect 73 "a second run into a folder in use" -- "$mmsim" run "$work/small.json" -o "$work/locked" "${S[@]}"
expect_stderr "another mmsim run" "the lock is named"
kill -9 $pid 2>/dev/null; wait $pid 2>/dev/null
expect 0 "--summary" -- "$mmsim" run "$work/small.json" -o "$work/sum" --frames 0-1 --summary "$work/summary.json"
grep -q '"scene_hash"' "$work/summary.json" || { echo "FAIL: --summary wrote no summary"; failures=$((failures + 1)); }
# The weak compressibility actually reached: above 0 (the block falls and lands) and far below
# the 0.5 at which a run stops.
sed -n 's/.*"max_compression": *\([-0-9.e+]*\).*/\1/p' "$work/summary.json" | awk 'END { exit !(NR == 1 && $1 > 0 && $1 < 0.1) }' ||
  { echo "FAIL: --summary: max_compression missing or outside (0, 0.1)"; failures=$((failures + 1)); }

# The corpus of broken scenes: documented exit code, one line naming the file and the key, and
# nothing written.
for bad in "$src"/tests/bad_scenes/*.json; do
  want=$(head -1 "$bad" | sed -n 's|^// expect \([0-9]*\): .*|\1|p')
  text=$(head -1 "$bad" | sed -n 's|^// expect [0-9]*: \(.*\)|\1|p')
  [ -z "$want" ] && { want=65; text="not valid JSON"; }
  name=$(basename "$bad")
  expect "$want" "broken scene $name" -- "$mmsim" run "$bad" -o "$work/bad_$name" --backend cpu
  expect_stderr "$name: .*$(printf '%s' "$text" | sed 's/[][]/\\&/g')" "the message for $name names the file and '$text'"
  [ "$(grep -c . "$work/stderr")" -eq 1 ] || { echo "FAIL: $name: the error is not one line"; failures=$((failures + 1)); }
  ls "$work/bad_$name" 2>/dev/null | grep -q -E 'h5|vdb' && { echo "FAIL: $name: frames written"; failures=$((failures + 1)); }
done

touch "$work/afile"
expect 73 "output folder cannot be created" -- "$mmsim" run "$work/small.json" -o "$work/afile/sub" --backend cpu

if ! "$mmsim" run "$work/small.json" -o "$work/x" --backend cuda >/dev/null 2>&1; then
  expect 69 "--backend cuda without a GPU" -- "$mmsim" run "$work/small.json" -o "$work/cuda" --backend cuda
fi

if command -v h5dump >/dev/null; then
  h5dump -a /position/units "$work/run/small.0003.h5" | grep -q '"m"' || {
    echo "FAIL: h5dump does not show position units"; failures=$((failures + 1)); }
fi

echo "$failures failure(s)"
[ "$failures" -eq 0 ]
