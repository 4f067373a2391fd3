#!/bin/sh
# `make slurm-check`: proves the Slurm path of commap-experiment for real on this one machine.
# Starts munged with a scratch key and a one-node Slurm (slurmctld + slurmd as root on this
# host, a minimal slurm.conf in a scratch folder, ports of its own so a real cluster's daemons
# on the default ports are left alone), plans the small grid, submits it as an array with
# tools/slurm/commap-array.sbatch, waits for every task, runs the report, and stops the daemons
# it started (also on failure or Ctrl-C).
#   mk/slurm_check.sh BUILD_DIR OUT_DIR
# Needs root (the daemons) and the Debian packages slurm-wlm and munge (mk/deps.sh).
set -eu
build=${1:-build}
out=${2:-out/slurm-check}
exp="$build/commap-experiment"
[ -x "$exp" ] || { echo "slurm-check: $exp is not built" >&2; exit 1; }
[ "$(id -u)" = 0 ] || { echo "slurm-check: needs root (slurmd and slurmctld run as root here)" >&2; exit 1; }
for p in slurmctld slurmd munged sbatch squeue sacct scontrol; do
  command -v $p >/dev/null || { echo "slurm-check: $p not found (Debian packages slurm-wlm and munge)" >&2; exit 1; }
done

rm -rf "$out"
mkdir -p "$out"
out=$(cd "$out" && pwd)
scratch="$out/slurm"
mkdir -p "$scratch/munge" "$scratch/state" "$scratch/spool" "$scratch/log"
chmod 700 "$scratch/munge"
host=$(hostname -s)
cpus=$(nproc)
mem=$(awk '/MemTotal/ { printf "%d", $2 / 1024 / 2 }' /proc/meminfo)  # half of it: the rest is the machine's

stop() {
  for f in "$scratch/slurmd.pid" "$scratch/slurmctld.pid" "$scratch/munge/munged.pid"; do
    [ -f "$f" ] || continue
    pid=$(cat "$f")
    kill "$pid" 2>/dev/null || continue
    # Wait for it to go (slurmctld saves its state first), at most 20 s.
    i=0
    while kill -0 "$pid" 2>/dev/null && [ $i -lt 40 ]; do sleep 0.5; i=$((i + 1)); done
  done
  echo "slurm-check: daemons stopped"
}
trap 'stop' EXIT
trap 'exit 130' INT
trap 'exit 143' TERM

# munge: a fresh key, a socket of its own. --force: munged refuses root and a world-readable
# log folder otherwise; both are the point of a throwaway check.
dd if=/dev/urandom of="$scratch/munge/munge.key" bs=1024 count=1 2>/dev/null
chmod 400 "$scratch/munge/munge.key"
munged --force --key-file="$scratch/munge/munge.key" --socket="$scratch/munge/munge.socket" \
       --pid-file="$scratch/munge/munged.pid" --log-file="$scratch/log/munged.log" \
       --seed-file="$scratch/munge/munged.seed"
echo "slurm-check: munged started (socket $scratch/munge/munge.socket)"

cat > "$scratch/slurm.conf" <<EOF
# One-node Slurm for make slurm-check (written by mk/slurm_check.sh; thrown away after).
ClusterName=commap-check
SlurmctldHost=$host
SlurmctldPort=16817
SlurmdPort=16818
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
AuthInfo=socket=$scratch/munge/munge.socket
CredType=cred/munge
StateSaveLocation=$scratch/state
SlurmdSpoolDir=$scratch/spool
SlurmctldPidFile=$scratch/slurmctld.pid
SlurmdPidFile=$scratch/slurmd.pid
SlurmctldLogFile=$scratch/log/slurmctld.log
SlurmdLogFile=$scratch/log/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
SelectType=select/cons_tres
SelectTypeParameters=CR_Core
SchedulerType=sched/builtin
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
JobCompType=jobcomp/none
MpiDefault=none
ReturnToService=2
SlurmctldTimeout=30
SlurmdTimeout=30
InactiveLimit=0
MinJobAge=600
KillWait=10
Waittime=0
NodeName=$host CPUs=$cpus RealMemory=$mem State=UNKNOWN
PartitionName=check Nodes=$host Default=YES MaxTime=INFINITE State=UP
EOF
export SLURM_CONF="$scratch/slurm.conf"
slurmctld -i
slurmd
echo "slurm-check: slurmctld and slurmd started ($SLURM_CONF)"
# Wait for the node to register as idle.
i=0
until sinfo -h -N -o '%T' 2>/dev/null | grep -q idle; do
  i=$((i + 1))
  [ $i -gt 60 ] && { echo "slurm-check: the node did not come up; logs in $scratch/log" >&2; sinfo -N >&2 || true; exit 1; }
  sleep 1
done
sinfo

"$exp" plan --grid small -o "$out/jobs.txt"
n=$(wc -l < "$out/jobs.txt")
echo "slurm-check: submitting $n jobs as an array"
jobid=$(sbatch --parsable --array=1-"$n" --output="$out/slurm-%A_%a.log" tools/slurm/commap-array.sbatch "$out/jobs.txt")
echo "slurm-check: array job $jobid"
start=$(date +%s)
while squeue -h -j "$jobid" 2>/dev/null | grep -q .; do
  sleep 5
  left=$(squeue -h -j "$jobid" -r 2>/dev/null | wc -l)
  echo "slurm-check: $((n - left))/$n tasks done, $(( $(date +%s) - start )) s"
done
echo "slurm-check: the array finished after $(( $(date +%s) - start )) s"
scontrol show job "$jobid" 2>/dev/null | grep -E 'JobState|ExitCode' | sort | uniq -c || true
done_n=$(find "$out/runs" -name summary.json | wc -l)
echo "slurm-check: $done_n of $n missions wrote summary.json"
"$exp" report "$out" -o "$out/report"
[ "$done_n" = "$n" ] || { echo "slurm-check: FAILED: $((n - done_n)) missions did not finish (logs: $out/slurm-*.log)" >&2; exit 1; }
echo "slurm-check: passed: $n array tasks on a one-node Slurm, report in $out/report"
