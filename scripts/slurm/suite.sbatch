#!/bin/bash
# One case of a `polygmap suite --emit DIR` suite per Slurm array task (scripts/slurm/README.md):
#
#   POLYGMAP=$PWD/build/polygmap sbatch --array=0-199 scripts/slurm/suite.sbatch DIR
#
# Task k runs case k from DIR: `polygmap $(cat cases/NNNN/climb.args)` (NNNN = k as %04d), the
# ordinary `polygmap climb ... --out cases/NNNN/run`, its output in cases/NNNN/log.txt.
#   POLYGMAP              the binary (default: polygmap on PATH); all nodes must reach it and DIR
#   POLYGMAP_CASE_OFFSET  added to the task id (a suite larger than the cluster's MaxArraySize is
#                         submitted in parts: --array=0-999 with offsets 0, 1000, ...)
# A task exits 0 when its case has a result, a robot that fails the climb included; non-zero
# (and Slurm's FAILED) when it has none.
#
# Resources of one case: one CPU (the climb is single-threaded); memory peaks at ~0.3 GB
# (kinematic) / ~0.4 GB (physics); on one core of a 2-core x86 machine a kinematic case takes
# 5-10 s, a physics case 30-60 s. The limits below leave room for slower nodes.
#SBATCH --job-name=polygmap-suite
#SBATCH --cpus-per-task=1
#SBATCH --mem=2G
#SBATCH --time=00:20:00
#SBATCH --output=polygmap-suite-%A_%4a.out
set -euo pipefail

suite=${1:?usage: sbatch --array=0-N suite.sbatch SUITE_DIR}
polygmap=${POLYGMAP:-polygmap}
# A relative path is the submitter's: the task starts in the submission folder, then enters DIR.
[[ "$polygmap" != */* || "$polygmap" == /* ]] || polygmap="${SLURM_SUBMIT_DIR:-$PWD}/$polygmap"
index=$((${SLURM_ARRAY_TASK_ID:?not an array task: submit with sbatch --array=...} + ${POLYGMAP_CASE_OFFSET:-0}))
printf -v id '%04d' "$index"
cd "$suite"
if [ ! -f "cases/$id/climb.args" ]; then
  echo "suite.sbatch: $suite/cases/$id/climb.args: no such case" >&2
  exit 2
fi
read -r -a args < "cases/$id/climb.args"
echo "suite.sbatch: case $id on $(hostname): $polygmap ${args[*]}"
rc=0
"$polygmap" "${args[@]}" > "cases/$id/log.txt" 2>&1 || rc=$?
if [ -f "cases/$id/run/run.json" ]; then
  exit 0
fi
echo "suite.sbatch: case $id has no result (exit code $rc); see $suite/cases/$id/log.txt" >&2
exit $((rc == 0 ? 1 : rc))
