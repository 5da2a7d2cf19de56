#!/bin/bash
# A single-node Slurm on localhost for the Slurm executor's tests: `local_slurm.sh start DIR`
# writes DIR/slurm.conf and a munge key, and starts munged, slurmctld and slurmd, all with their
# sockets, state and logs under DIR (nothing of the machine's own /etc is changed);
# `local_slurm.sh stop DIR` stops them. `start` installs slurm-wlm and munge where missing (as
# the README's commands do) and exits 77 with a reason on stderr where Slurm cannot start here.
# Clients then need SLURM_CONF=DIR/slurm.conf (printed by `start` as an env line).
set -u
cmd=${1:?usage: local_slurm.sh start|stop DIR}
dir=${2:?usage: local_slurm.sh start|stop DIR}
mkdir -p "$dir"
dir=$(cd "$dir" && pwd)

skip() { echo "local_slurm: cannot start Slurm here: $*" >&2; exit 77; }

stop_all() {
  for name in slurmd slurmctld munged; do
    local pid
    pid=$(cat "$dir/$name.pid" 2>/dev/null) || continue
    kill "$pid" 2>/dev/null
    for _ in $(seq 50); do kill -0 "$pid" 2>/dev/null || break; sleep 0.1; done
    kill -9 "$pid" 2>/dev/null
    rm -f "$dir/$name.pid"
  done
}

if [[ $cmd == stop ]]; then stop_all; exit 0; fi
[[ $cmd == start ]] || { echo "local_slurm: unknown command $cmd" >&2; exit 2; }

if ! command -v slurmctld >/dev/null || ! command -v munged >/dev/null; then
  if [[ $(id -u) == 0 ]] && command -v apt-get >/dev/null; then
    DEBIAN_FRONTEND=noninteractive apt-get install -y --no-install-recommends slurm-wlm munge \
      >"$dir/apt.log" 2>&1 || skip "apt-get install slurm-wlm munge failed (see $dir/apt.log)"
  else
    skip "slurm-wlm and munge are not installed and cannot be installed (not root or no apt-get)"
  fi
fi
[[ $(id -u) == 0 ]] || skip "slurmd must run as root to start jobs"
command -v sbatch >/dev/null || skip "sbatch not found after installing slurm-wlm"

stop_all
host=$(hostname -s)
cpus=$(nproc)
mem=$(( $(awk '/MemTotal/ {print $2}' /proc/meminfo) / 1024 / 2 ))
mkdir -p "$dir/state" "$dir/spool" "$dir/log"
# Ports from the directory's name, so that two harnesses on one machine do not collide, and below
# the kernel's ephemeral range (32768 up by default), where another test's connection may hold one.
base=$(( 20000 + $(cksum <<<"$dir" | cut -d' ' -f1) % 12000 ))

dd if=/dev/urandom of="$dir/munge.key" bs=1024 count=1 status=none
chmod 400 "$dir/munge.key"
munged --key-file="$dir/munge.key" --socket="$dir/munge.sock" --pid-file="$dir/munged.pid" \
  --log-file="$dir/log/munged.log" --seed-file="$dir/munge.seed" --force \
  >"$dir/log/munged.out" 2>&1 || skip "munged did not start: $(tail -1 "$dir/log/munged.out")"

cat >"$dir/slurm.conf" <<CONF
ClusterName=pdsfem-test
SlurmctldHost=$host(127.0.0.1)
SlurmctldPort=$base
SlurmdPort=$((base + 1))
AuthType=auth/munge
CredType=cred/munge
AuthInfo=socket=$dir/munge.sock
SlurmUser=root
SlurmdUser=root
StateSaveLocation=$dir/state
SlurmdSpoolDir=$dir/spool
SlurmctldPidFile=$dir/slurmctld.pid
SlurmdPidFile=$dir/slurmd.pid
SlurmctldLogFile=$dir/log/slurmctld.log
SlurmdLogFile=$dir/log/slurmd.log
ProctrackType=proctrack/pgid
TaskPlugin=task/none
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
SelectType=select/cons_tres
SelectTypeParameters=CR_CPU
SchedulerType=sched/backfill
ReturnToService=2
# Finished jobs stay visible to squeue/scontrol for an hour (there is no slurmdbd for sacct).
MinJobAge=3600
KillWait=10
InactiveLimit=0
MpiDefault=none
PreemptType=preempt/none
NodeName=$host NodeAddr=127.0.0.1 CPUs=$cpus RealMemory=$mem State=UNKNOWN
PartitionName=debug Nodes=$host Default=YES MaxTime=INFINITE State=UP
CONF

export SLURM_CONF=$dir/slurm.conf
slurmctld -f "$SLURM_CONF" >"$dir/log/slurmctld.out" 2>&1 || skip "slurmctld did not start: $(tail -1 "$dir/log/slurmctld.out")"
slurmd -f "$SLURM_CONF" >"$dir/log/slurmd.out" 2>&1 || skip "slurmd did not start: $(tail -1 "$dir/log/slurmd.out")"
# A minute, not 20 s: in a clean-clone run of the suite (two tests at a time on 2 cores) the whole
# test was once skipped after 30 s, its logs gone with its folder. A slow registration of slurmd
# and a port taken in the ephemeral range (above) are the two causes this covers.
for _ in $(seq 300); do
  if sinfo -h -o %T 2>/dev/null | grep -qx idle; then echo "SLURM_CONF=$SLURM_CONF"; exit 0; fi
  sleep 0.2
done
state=$(sinfo -h -o %T 2>&1 | head -1)
stop_all
skip "the node did not become idle in 60 s (state: $state; see $dir/log)"
