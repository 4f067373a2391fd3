#!/bin/sh
# One line of a commap-experiment job file per Slurm array task: task i runs line i.
#   build/commap-experiment plan --grid seed -o exp/jobs.txt
#   sbatch --array=1-$(wc -l < exp/jobs.txt) tools/slurm/commap-array.sbatch exp/jobs.txt
# Add %K to --array (e.g. --array=1-115%20) to run at most K at once. A task whose mission
# already wrote summary.json exits 0 at once, so resubmitting the whole array resumes it.
# The job file holds absolute paths (of build/commap-sim and the output folders): it must be
# on a file system every node sees, and commap-sim built for the nodes.
#SBATCH --job-name=commap-experiment
#SBATCH --cpus-per-task=1
#SBATCH --mem=2G
#SBATCH --time=02:00:00
set -eu
jobs=${1:?usage: sbatch --array=1-N commap-array.sbatch JOBS.txt}
task=${SLURM_ARRAY_TASK_ID:?not an array task: submit with sbatch --array=1-N}
line=$(sed -n "${task}p" "$jobs")
[ -n "$line" ] || { echo "commap-array: $jobs has no line $task" >&2; exit 1; }
# The mission's output folder is the argument after --out (plan always writes one).
out=$(printf '%s\n' "$line" | sed -n "s/.* --out '\{0,1\}\([^' ]*\)'\{0,1\}.*/\1/p")
if [ -n "$out" ] && [ -f "$out/summary.json" ]; then
  echo "commap-array: task $task: $out/summary.json exists, skipped"
  exit 0
fi
echo "commap-array: task $task on $(hostname): $line"
eval "$line"
