#!/usr/bin/env bash
# One frame of a scene's camera path per task of a Slurm array job: task K renders --frame K.
#
#   sbatch --array=0-119 scripts/slurm-frames.sbatch [WHITTED ARGS] -o out-%04d.png
#
# Submit from a directory every node sees (the scene and -o are read and written relative to
# it). Slurm runs a copy of this file, so it cannot find the repository by itself: WHITTED=path
# (exported to the tasks, as sbatch does with the environment by default), else whitted on PATH,
# else target/release/whitted under the submit directory. docs/render-farm.md has more.
#
# Each task runs with --skip-existing: submitting the same array again redoes only the frames
# whose file is missing or records another render. `--array=0-119%8` runs at most 8 at once.
#SBATCH --job-name=whitted-frames
#SBATCH --cpus-per-task=1
#SBATCH --output=whitted-frames-%A_%a.out
set -euo pipefail

prog=slurm-frames

if [[ -z ${SLURM_ARRAY_TASK_ID:-} ]]; then
    echo "$prog: not an array task; submit it as: sbatch --array=A-B $0 [WHITTED ARGS] -o out-%04d.png" >&2
    exit 2
fi
if [[ $# -eq 0 ]]; then
    echo "$prog: no whitted arguments; give them after the script, with -o out-%04d.png" >&2
    exit 2
fi

if [[ -z ${WHITTED:-} ]]; then
    if command -v whitted >/dev/null; then
        WHITTED=whitted
    else
        WHITTED=${SLURM_SUBMIT_DIR:-.}/target/release/whitted
    fi
fi
command -v "$WHITTED" >/dev/null || {
    echo "$prog: no whitted binary at '$WHITTED' on $(hostname) (set WHITTED=path when submitting)" >&2
    exit 1
}

# A task's threads are the CPUs Slurm gave it, unless the arguments say otherwise.
threads=(--threads "${SLURM_CPUS_PER_TASK:-1}")
for arg in "$@"; do
    case $arg in
    --threads | --threads=*) threads=() ;;
    --frame | --frame=* | --frames | --frames=*)
        echo "$prog: $arg: each task renders the frame of its array index; give the frames as --array=A-B" >&2
        exit 2
        ;;
    esac
done

exec "$WHITTED" "$@" "${threads[@]}" --skip-existing --frame "$SLURM_ARRAY_TASK_ID"
