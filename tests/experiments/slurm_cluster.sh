#!/usr/bin/env bash
# A single-node Slurm cluster in a folder of its own, for tests: munged, slurmctld and slurmd
# started as root without systemd, on ports of their own, everything under DIR.
#   source slurm_cluster.sh; slurm_start DIR; ...; slurm_stop DIR
# slurm_start fails with the reason (it never skips) when a daemon does not come up.

slurm_start() {
  local dir="$1" host cpus port
  host="$(hostname -s)"
  cpus="$(nproc)"
  mkdir -p "$dir"/{state,spool,log,munge}
  chmod 0700 "$dir/munge"
  for p in munged slurmctld slurmd sbatch sinfo; do
    command -v "$p" >/dev/null || { echo "slurm: $p is missing: apt-get install slurm-wlm munge (scripts/setup does it)"; return 1; }
  done
  [ "$(id -u)" -eq 0 ] || { echo "slurm: the test cluster's daemons must start as root (CI runs as root)"; return 1; }
  head -c 1024 /dev/urandom > "$dir/munge/munge.key"
  chmod 0400 "$dir/munge/munge.key"
  munged --force --key-file="$dir/munge/munge.key" --socket="$dir/munge/munge.socket" \
    --pid-file="$dir/munge/munged.pid" --log-file="$dir/log/munged.log" --seed-file="$dir/munge/munged.seed" \
    || { echo "slurm: munged did not start: $(tail -n 3 "$dir/log/munged.log" 2>/dev/null)"; return 1; }
  # Ports of our own, so that nothing else on the machine is touched.
  port=$((20000 + RANDOM % 20000))
  cat > "$dir/slurm.conf" <<CONF
ClusterName=trackbench-test
SlurmctldHost=$host
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
AuthInfo=socket=$dir/munge/munge.socket
CredType=cred/munge
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
SchedulerType=sched/builtin
SelectType=select/cons_tres
SelectTypeParameters=CR_Core
ReturnToService=2
MpiDefault=none
SlurmctldPort=$port
SlurmdPort=$((port + 1))
StateSaveLocation=$dir/state
SlurmdSpoolDir=$dir/spool
SlurmctldPidFile=$dir/slurmctld.pid
SlurmdPidFile=$dir/slurmd.pid
SlurmctldLogFile=$dir/log/slurmctld.log
SlurmdLogFile=$dir/log/slurmd.log
NodeName=$host CPUs=$cpus State=UNKNOWN
PartitionName=test Nodes=$host Default=YES MaxTime=INFINITE State=UP
CONF
  export SLURM_CONF="$dir/slurm.conf"
  slurmctld -i || { echo "slurm: slurmctld did not start: $(tail -n 3 "$dir/log/slurmctld.log")"; return 1; }
  slurmd || { echo "slurm: slurmd did not start: $(tail -n 3 "$dir/log/slurmd.log")"; return 1; }
  for _ in $(seq 100); do
    if sinfo -h -o %T 2>/dev/null | grep -q idle; then return 0; fi
    sleep 0.1
  done
  echo "slurm: the node did not become idle in 10 s: $(sinfo 2>&1 | tail -n 2); $(tail -n 3 "$dir/log/slurmd.log")"
  return 1
}

# Stops what slurm_start started, by its pid files (never by name: other daemons may be running).
slurm_stop() {
  local dir="$1" f pid
  for f in slurmd.pid slurmctld.pid munge/munged.pid; do
    [ -f "$dir/$f" ] || continue
    pid="$(cat "$dir/$f")"
    kill "$pid" 2>/dev/null || true
    for _ in $(seq 50); do kill -0 "$pid" 2>/dev/null || break; sleep 0.1; done
    kill -9 "$pid" 2>/dev/null || true
  done
}
