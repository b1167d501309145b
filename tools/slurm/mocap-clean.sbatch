#!/bin/bash
# tools/slurm/mocap-clean.sbatch — mocap-clean over a corpus as a Slurm job array: array task K of
# N cleans shard K/N (file i of the sorted list when i mod N = K, see mocap-clean(1) --shard), and
# task 0 submits one more job that runs after every task has ended (afterany) and merges the N
# shard summaries into OUTDIR/mocap-clean-summary.csv (exit 1 when a file failed or a shard is
# missing).
#
#   sbatch --array=0-7 tools/slurm/mocap-clean.sbatch OUTDIR DIR_OR_FILE... [mocap-clean options]
#   sbatch --array=0-7 tools/slurm/mocap-clean.sbatch OUTDIR --manifest FILES.txt --config c.json
#
# Each task cleans $SLURM_CPUS_PER_TASK files at a time (--cpus-per-task, default 1). A task run
# again skips outputs that are up to date, so resubmitting after a failure redoes only what is
# missing. Environment: MOCAP_CLEAN (the program; default mocap-clean on PATH), MOCAP_CLEAN_MERGE=0
# (no merge job: run `sbatch --dependency=afterany:JOBID mocap-clean.sbatch --merge OUTDIR`).
#SBATCH --job-name=mocap-clean
#SBATCH --cpus-per-task=1
#SBATCH --output=mocap-clean-%A_%a.out
set -euo pipefail
clean=${MOCAP_CLEAN:-mocap-clean}

if [ "${1:-}" = "--merge" ]; then
	[ $# -eq 2 ] || { echo "usage: mocap-clean.sbatch --merge OUTDIR" >&2; exit 2; }
	exec "$clean" --merge-summaries "$2" -o "$2/mocap-clean-summary.csv"
fi
if [ $# -lt 2 ]; then
	echo "usage: sbatch --array=0-(N-1) mocap-clean.sbatch OUTDIR DIR_OR_FILE... [options]" >&2
	exit 2
fi
if [ -z "${SLURM_ARRAY_TASK_ID:-}" ] || [ -z "${SLURM_ARRAY_TASK_COUNT:-}" ]; then
	echo "mocap-clean.sbatch: submit it as a job array: sbatch --array=0-(N-1) ..." >&2
	exit 2
fi
out=$1
shift
n=$SLURM_ARRAY_TASK_COUNT
k=$((SLURM_ARRAY_TASK_ID - ${SLURM_ARRAY_TASK_MIN:-0}))
mkdir -p "$out"
if [ "$k" -eq 0 ] && [ "${MOCAP_CLEAN_MERGE:-1}" != 0 ]; then
	# $0 is slurmd's copy of this script, readable while this task runs
	sbatch --parsable --job-name=mocap-clean-merge --dependency="afterany:$SLURM_ARRAY_JOB_ID" \
		--cpus-per-task=1 --output="$out/mocap-clean-merge-%j.out" "$0" --merge "$out"
fi
exec "$clean" --shard "$k/$n" --jobs "${SLURM_CPUS_PER_TASK:-1}" -q -o "$out" "$@"
