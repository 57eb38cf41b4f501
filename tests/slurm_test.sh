#!/usr/bin/env bash
# The README's Slurm commands on a real single-node Slurm (Debian's slurm-wlm and munge) that
# this test starts on localhost with a generated configuration and stops again by process id:
# - a two-task wedge array finishes with two caches of different scene hashes;
# - a task stopped by its time limit (the USR1 warning) is requeued, starts again without
#   Slurm's two-minute hold, and ends with frames byte-identical to an uninterrupted run;
# - a plain scancel of a running task ends it for good (cancelled, not requeued), with the
#   frames it wrote intact.
# With --gpu, the node offers its NVIDIA GPUs as gres "gpu", every task asks for --gres=gpu:1
# and runs on the backend `auto` picks (checked to be cuda), at the scene's own spacing; the
# requeue is the one by hand (scancel --batch --signal=USR1), as a GPU run is too short for a
# one-minute limit.
# Exit 77 (ctest: skipped) when Slurm cannot be started here, saying why.
# Usage: slurm_test.sh path/to/mmsim source_dir [--gpu]
set -u
mmsim=$(realpath "$1")
src=$(realpath "$2")
gpu=0; [ "${3:-}" = --gpu ] && gpu=1
skip() { echo "SKIPPED: $*"; exit 77; }
for tool in munged slurmctld slurmd sbatch scontrol squeue; do
  command -v $tool >/dev/null || skip "$tool is not installed (scripts/install_deps.sh installs slurm-wlm and munge)"
done
[ "$(id -u)" -eq 0 ] || skip "slurmd must run as root to start jobs"
gpus=(/dev/nvidia[0-9]*)
[ $gpu -eq 0 ] || { [ -e "${gpus[0]}" ] && nvidia-smi -L >/dev/null 2>&1; } || skip "--gpu: no NVIDIA GPU answers here"

work=$(mktemp -d /tmp/mmsim-slurm.XXXXXX)
chmod 755 "$work"   # munge's socket must be reachable
failures=0
stop_daemons() {
  for d in slurmd slurmctld munged; do
    [ -s "$work/$d.pid" ] && kill "$(cat "$work/$d.pid")" 2>/dev/null
  done
  sleep 1
  rm -rf "$work"
}
trap stop_daemons EXIT
fail() { echo "FAIL: $*"; failures=$((failures + 1)); }
ok() { echo "ok: $*"; }

# --- a Slurm of our own: munge with a fresh key, slurmctld and slurmd on free ports
dd if=/dev/urandom of="$work/munge.key" bs=1024 count=1 2>/dev/null
chmod 600 "$work/munge.key"
munged --force --socket="$work/munge.sock" --key-file="$work/munge.key" --log-file="$work/munged.log" \
  --pid-file="$work/munged.pid" --seed-file="$work/munged.seed" || skip "munged did not start: $(tail -1 "$work/munged.log")"
port=$((20000 + ($$ % 4000) * 2))
node=$(hostname -s)
mkdir -p "$work/state" "$work/spool"
cat >"$work/slurm.conf" <<EOF
ClusterName=mmsimtest
SlurmctldHost=$node(127.0.0.1)
SlurmUser=root
SlurmdUser=root
SlurmctldPort=$port
SlurmdPort=$((port + 1))
AuthType=auth/munge
AuthInfo=socket=$work/munge.sock
CredType=cred/munge
StateSaveLocation=$work/state
SlurmdSpoolDir=$work/spool
SlurmctldPidFile=$work/slurmctld.pid
SlurmdPidFile=$work/slurmd.pid
SlurmctldLogFile=$work/slurmctld.log
SlurmdLogFile=$work/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
SelectType=select/cons_tres
SelectTypeParameters=CR_Core
AccountingStorageType=accounting_storage/none
JobCompType=jobcomp/none
JobAcctGatherType=jobacct_gather/none
MpiDefault=none
ReturnToService=2
KillWait=10
NodeName=$node NodeAddr=127.0.0.1 CPUs=$(nproc) State=UNKNOWN$([ $gpu -eq 1 ] && echo " Gres=gpu:${#gpus[@]}")
PartitionName=local Nodes=ALL Default=YES MaxTime=INFINITE State=UP
EOF
# No cgroup is used (linuxproc, task/none), but slurmd loads a cgroup plugin at start; autodetect
# picks cgroup/v2 inside containers, whose init fails on a read-only or delegated hierarchy, and
# v1's init needs no hierarchy (cgroup.conf, like gres.conf, is read from slurm.conf's folder).
echo "CgroupPlugin=cgroup/v1" >"$work/cgroup.conf"
if [ $gpu -eq 1 ]; then
  echo "GresTypes=gpu" >>"$work/slurm.conf"
  for f in "${gpus[@]}"; do echo "Name=gpu File=$f"; done >"$work/gres.conf"
fi
export SLURM_CONF=$work/slurm.conf
slurmctld -c -f "$SLURM_CONF" || skip "slurmctld did not start: $(tail -2 "$work/slurmctld.log" 2>/dev/null)"
slurmd -f "$SLURM_CONF" -N "$node" || skip "slurmd did not start: $(tail -5 "$work/slurmd.log" 2>/dev/null)"
for _ in $(seq 30); do [ "$(sinfo -h -o %T 2>/dev/null)" = idle ] && break; sleep 1; done
[ "$(sinfo -h -o %T 2>/dev/null)" = idle ] || skip "the node did not come up: $(tail -2 "$work/slurmd.log")"
ok "slurm up on $node, port $port"

# --- the README's scene, coarse: wedge 1 (30 degrees) takes about a minute on one thread; on a
# GPU, 16 frames at the scene's spacing take about 15 s
export MMSIM=$mmsim
shopt -s nullglob
scene=$src/configs/sand_column_a0.9.json
resources=(--cpus-per-task=1)
if [ $gpu -eq 1 ]; then
  frames=16; coarse=(--set simulation.frames=$frames --set 'output.grids=[]'); resources+=(--gres=gpu:1)
else
  frames=4; coarse=(--set simulation.particle_spacing=0.008 --set simulation.frames=$frames --set 'output.grids=[]' --threads 1)
fi
last=$(printf %04d $frames)
sbatch_wedges() {  # sbatch_wedges OUT [sbatch options] -- prints the array job's id
  local out=$1; shift
  (cd "$work" && sbatch --parsable "${resources[@]}" "$@" "$src/scripts/slurm_wedges.sbatch" "$scene" "$out" "${coarse[@]}")
}
json() { python3 -c "import json,sys; print(json.load(open(sys.argv[1]))[sys.argv[2]])" "$1" "$2" 2>/dev/null; }
field() { scontrol show job "$1" 2>/dev/null | grep -o "$2=[^ ]*" | head -1 | cut -d= -f2; }
# wait_done JOB SECONDS: until the job has ended for good. A requeue passes through states
# that look final for a moment, so an end state counts once it has held for 5 s; the states
# seen go into $states for the messages.
wait_done() {
  local s held=0
  states=""
  for _ in $(seq "$2"); do
    s=$(field "$1" JobState)
    [ "$s" = "${states##* }" ] || states="$states $s"
    case $s in
      COMPLETED|CANCELLED|FAILED|TIMEOUT|NODE_FAIL|OUT_OF_MEMORY|BOOT_FAIL|DEADLINE|PREEMPTED)
        held=$((held + 1)); [ $held -ge 5 ] && return 0 ;;
      *) held=0 ;;
    esac
    sleep 1
  done
  return 1
}
same_frames() {  # same_frames DIR REF_DIR: every frame in DIR equals the reference's
  local n=0 f
  for f in "$1"/*.[0-9][0-9][0-9][0-9].h5; do
    cmp -s "$f" "$2/$(basename "$f")" || { echo "   $(basename "$f") differs"; return 1; }
    n=$((n + 1))
  done
  echo "$n"
}

start=$(date +%s)

# --- two wedges as an array
array=$(sbatch_wedges "$work/array" --array=0-1)
if wait_done "${array}_0" 600 && wait_done "${array}_1" 600; then
  # Task 1 ran uninterrupted: the reference the interrupted runs below must match.
  reference_s=$(( $(date +%s) - start ))
  ln -s "$work/array/sand_column_a0.9_wedge1" "$work/reference"
  h0=$(json "$work/array/sand_column_a0.9_wedge0/run.json" scene_hash)
  h1=$(json "$work/array/sand_column_a0.9_wedge1/run.json" scene_hash)
  last0=$work/array/sand_column_a0.9_wedge0/sand_column_a0.9.$last.h5
  last1=$work/array/sand_column_a0.9_wedge1/sand_column_a0.9.$last.h5
  if [ "$(field "${array}_0" JobState)$(field "${array}_1" JobState)" = COMPLETEDCOMPLETED ] &&
     [ -f "$last0" ] && [ -f "$last1" ] && [ -n "$h0" ] && [ "$h0" != "$h1" ]; then
    ok "array of two wedges: both completed to frame $frames, scene hashes $h0 and $h1"
  else
    fail "array: states $(field "${array}_0" JobState) $(field "${array}_1" JobState), hashes '$h0' '$h1'"
  fi
  if [ $gpu -eq 1 ]; then
    b0=$(json "$work/array/sand_column_a0.9_wedge0/run.json" backend)
    b1=$(json "$work/array/sand_column_a0.9_wedge1/run.json" backend)
    [ "$b0$b1" = cudacuda ] && ok "array on --gres=gpu:1: both tasks ran on $(json "$work/array/sand_column_a0.9_wedge0/run.json" device)" ||
      fail "array on --gres=gpu:1: backends '$b0' '$b1'"
  fi
else
  fail "array did not finish in 600 s"; exit 1
fi

if [ $gpu -eq 0 ]; then
  # --- the time limit: one minute, the warning 50 s before it, so every attempt is stopped
  # after 10 to 40 s (slurmctld checks limits every 30 s) until the frames are done
  limited_start=$(date +%s)
  limited=$(sbatch_wedges "$work/limited" --array=1 --time=1 --signal=B:USR1@50)
  if wait_done "${limited}_1" 900; then
    restarts=$(field "${limited}_1" Restarts)
    log=$work/mmsim-wedge-${limited}_1.log
    if [ "$(field "${limited}_1" JobState)" = COMPLETED ] && [ "${restarts:-0}" -ge 1 ] && grep -q "requeued" "$log"; then
      ok "time limit: requeued $restarts times, completed (states seen:$states)"
    else
      fail "time limit: state $(field "${limited}_1" JobState), restarts '$restarts', states seen:$states"; tail -5 "$log"
      grep -iE "requeue|time limit|not responding" "$work/slurmctld.log" | tail -8
    fi
    n=$(same_frames "$work/limited/sand_column_a0.9_wedge1" "$work/reference") && [ "$n" -eq $((frames + 1)) ] &&
      ok "time limit: all $n frames byte-identical to the uninterrupted run" || fail "time limit: frames differ from the uninterrupted run ($n)"
    # Slurm holds a requeued job two minutes unless the script lets it go: each requeue may
    # cost a start (a few seconds), not minutes (half the reference again allows for other tests
    # sharing the cores).
    took=$(( $(date +%s) - limited_start ))
    [ "$took" -lt $((reference_s * 3 / 2 + 15 * ${restarts:-0} + 30)) ] &&
      ok "time limit: $took s in all against $reference_s s uninterrupted" || fail "time limit: $took s in all against $reference_s s uninterrupted"
  else
    fail "time-limited task did not finish in 900 s, states seen:$states"; tail -5 "$work/mmsim-wedge-${limited}_1.log"
  fi
else
  # --- the requeue by hand: USR1 to the batch shell once frame 4 is written
  byhand=$(sbatch_wedges "$work/byhand" --array=1)
  dir=$work/byhand/sand_column_a0.9_wedge1
  for _ in $(seq 1500); do [ -f "$dir/sand_column_a0.9.0004.h5" ] && break; sleep 0.2; done
  scancel --batch --signal=USR1 "${byhand}_1"
  if wait_done "${byhand}_1" 300; then
    restarts=$(field "${byhand}_1" Restarts)
    if [ "$(field "${byhand}_1" JobState)" = COMPLETED ] && [ "${restarts:-0}" -ge 1 ] &&
       grep -q "requeued" "$work/mmsim-wedge-${byhand}_1.log"; then
      ok "USR1 by hand: requeued $restarts times, completed (states seen:$states)"
    else
      fail "USR1 by hand: state $(field "${byhand}_1" JobState), restarts '$restarts', states seen:$states"
      tail -5 "$work/mmsim-wedge-${byhand}_1.log"
    fi
    n=$(same_frames "$dir" "$work/reference") && [ "$n" -eq $((frames + 1)) ] &&
      ok "USR1 by hand: all $n frames byte-identical to the uninterrupted run" || fail "USR1 by hand: frames differ from the uninterrupted run ($n)"
  else
    fail "task requeued by hand did not finish in 300 s, states seen:$states"; tail -5 "$work/mmsim-wedge-${byhand}_1.log"
  fi
fi

# --- scancel: cancelled for good, frames intact
cancelled=$(sbatch_wedges "$work/cancelled" --array=1)
dir=$work/cancelled/sand_column_a0.9_wedge1
for _ in $(seq 1500); do [ -f "$dir/sand_column_a0.9.0001.h5" ] && break; sleep 0.2; done
scancel "${cancelled}_1"
wait_done "${cancelled}_1" 60
sleep 3   # with wait_done's 5 s, past the moment a requeue would have brought it back
state=$(field "${cancelled}_1" JobState)
restarts=$(field "${cancelled}_1" Restarts)
if [ "$state" = CANCELLED ] && [ "${restarts:-0}" -eq 0 ]; then
  ok "scancel: cancelled, not requeued"
else
  fail "scancel: state $state, restarts '$restarts', states seen:$states"
fi
n=$(same_frames "$dir" "$work/reference") && [ "$n" -ge 2 ] && [ "$n" -le $frames ] &&
  ok "scancel: the $n frames written before it byte-identical to the uninterrupted run" || fail "scancel: frames ($n)"

echo "slurm test: $failures failures, $(( $(date +%s) - start )) s"
[ "$failures" -eq 0 ]
