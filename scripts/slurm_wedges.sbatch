#!/usr/bin/env bash
# Slurm array job: one wedge of a scene per array task.
#   sbatch --array=0-3 scripts/slurm_wedges.sbatch configs/sand_column_a0.9.json /shared/out [mmsim run options]
# Task K runs wedge K of the scene's "wedges" list into OUT/<name>_wedge<K>, with --resume, so a
# requeued task continues bitwise where it stopped. Options after OUT go to `mmsim run` as they
# are (--set, --frames, --backend, --threads ...).
#
# Resources are the submitter's choice, on the sbatch line: `--cpus-per-task=N` (mmsim then runs
# N threads, from SLURM_CPUS_PER_TASK, unless --threads is passed) and, on a GPU node,
# `--gres=gpu:1`. The backend is `auto` (the GPU when one answers, else the CPU) unless
# MMSIM_BACKEND or --backend says otherwise.
# Environment: MMSIM, the mmsim to run (default: `mmsim` on PATH, else build/mmsim in the
# submission directory); MMSIM_BACKEND (auto | cpu | cuda).
#
# Signals:
# - SIGUSR1 means "checkpoint and requeue". Slurm sends it two minutes before the time limit
#   (--signal below); send it by hand with `scancel --batch --signal=USR1 JOB`. mmsim writes a
#   checkpoint, exits 75, and the task is requeued and starts again at once when a node is free.
# - SIGTERM (a plain `scancel`, or the time limit itself) ends the task for good: mmsim writes a
#   checkpoint and exits 75, and nothing is requeued. Frames written so far stay intact.
#SBATCH --job-name=mmsim-wedge
#SBATCH --signal=B:USR1@120
#SBATCH --requeue
#SBATCH --open-mode=append
#SBATCH --output=mmsim-wedge-%A_%a.log
set -uo pipefail
[ $# -ge 2 ] || { echo "usage: sbatch --array=0-N slurm_wedges.sbatch SCENE OUT_ROOT [mmsim run options]" >&2; exit 64; }
scene=$1
out_root=$2
shift 2
task=${SLURM_ARRAY_TASK_ID:?"slurm_wedges: not an array task (sbatch --array=0-N ...)"}
submit_dir=${SLURM_SUBMIT_DIR:-$PWD}
if [ -n "${MMSIM:-}" ]; then mmsim=$MMSIM
elif command -v mmsim >/dev/null 2>&1; then mmsim=mmsim
else mmsim=$submit_dir/build/mmsim
fi
options=(--wedge "$task" -o "$out_root/{name}_wedge{wedge}" --resume --progress lines)
[[ " $* " == *" --backend "* ]] || options+=(--backend "${MMSIM_BACKEND:-auto}")
[[ " $* " == *" --threads "* ]] || [ -z "${SLURM_CPUS_PER_TASK:-}" ] || options+=(--threads "$SLURM_CPUS_PER_TASK")
# HDF5's file locks do not work on many network file systems (NFS, Lustre without flock).
export HDF5_USE_FILE_LOCKING=FALSE

requeue=0
"$mmsim" run "$scene" "${options[@]}" "$@" &
pid=$!
# The warning signal reaches this shell alone (B:); mmsim gets one SIGTERM from here. A plain
# scancel signals mmsim itself, and this shell then only waits for it.
trap 'requeue=1; kill -TERM $pid' USR1
trap ':' TERM
while kill -0 $pid 2>/dev/null; do wait $pid; done   # a trapped signal ends a wait early
wait $pid; rc=$?

job=${SLURM_JOB_ID:-}
if [ $rc -eq 75 ] && [ $requeue -eq 1 ] && [ -n "$job" ]; then
  echo "slurm_wedges: task $task checkpointed (exit 75) and requeued as job $job; it resumes from its checkpoint" >&2
  # Slurm holds a requeued job back by its credential lifetime (two minutes by default); once
  # it is pending again, this detached helper lets it start at once.
  setsid -f sh -c "for i in \$(seq 300); do sleep 1; [ \"\$(squeue -h -j $job -o %T 2>/dev/null)\" = PENDING ] && exec scontrol update JobId=$job StartTime=now; done" \
    </dev/null >/dev/null 2>&1
  scontrol requeue "$job"
elif [ $rc -eq 75 ]; then
  echo "slurm_wedges: task $task stopped by SIGTERM (exit 75), checkpoint written, not requeued; resubmit it to continue" >&2
fi
exit $rc
