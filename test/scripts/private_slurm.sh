#!/usr/bin/env bash
# A single-node Slurm cluster of the test's own, from Debian's slurmctld, slurmd and munge:
# its own munge key and socket, a generated slurm.conf on localhost with free ports, state and
# logs in one directory. Nothing of the machine's /etc/slurm or /etc/munge is used or changed.
#   source test/scripts/private_slurm.sh
#   start_private_slurm DIR [MAX_ARRAY_SIZE]   # exports SLURM_CONF; partition "adrtest"
#   stop_private_slurm          # also from an EXIT trap
# Runs as root (slurmd starts the jobs as their submitting user).

private_slurm_dir=""

# a TCP port nothing listens on, from a random start
private_slurm_free_port() {
  local port
  for ((attempt = 0; attempt < 200; ++attempt)); do
    port=$((20000 + RANDOM % 30000))
    ss -Hltn "sport = :$port" | grep -q . || { echo "$port"; return 0; }
  done
  return 1
}

start_private_slurm() {
  local dir="$1" max_array_size="${2:-1001}" ctld_port slurmd_port node_line
  private_slurm_dir="$dir"
  mkdir -p "$dir/state" "$dir/spool" "$dir/log"
  # munge: a key of our own (root-owned, 0600, as munged requires) and a private socket
  dd if=/dev/urandom of="$dir/munge.key" bs=1024 count=1 status=none
  chmod 600 "$dir/munge.key"
  munged --force --key-file="$dir/munge.key" --socket="$dir/munge.socket" \
    --pid-file="$dir/munged.pid" --seed-file="$dir/munged.seed" \
    --log-file="$dir/log/munged.log" || { echo "private_slurm: munged did not start" >&2; return 1; }
  ctld_port=$(private_slurm_free_port) && slurmd_port=$(private_slurm_free_port) ||
    { echo "private_slurm: no free port" >&2; return 1; }
  # the node as slurmd detects it (CPUs, sockets, memory), so it registers as idle
  node_line="$(slurmd -C | head -n 1 | sed 's/^NodeName=[^ ]*/NodeName=localhost NodeAddr=127.0.0.1/')"
  cat > "$dir/slurm.conf" << CONF
ClusterName=adrtest
SlurmctldHost=localhost(127.0.0.1)
SlurmctldPort=$ctld_port
SlurmdPort=$slurmd_port
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
AuthInfo=socket=$dir/munge.socket
CredType=cred/munge
StateSaveLocation=$dir/state
SlurmdSpoolDir=$dir/spool
SlurmctldPidFile=$dir/slurmctld.pid
SlurmdPidFile=$dir/slurmd.pid
SlurmctldLogFile=$dir/log/slurmctld.log
SlurmdLogFile=$dir/log/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
SelectType=select/cons_tres
SelectTypeParameters=CR_Core
SchedulerType=sched/backfill
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
MpiDefault=none
ReturnToService=2
MaxArraySize=$max_array_size
$node_line State=UNKNOWN
PartitionName=adrtest Nodes=localhost Default=YES MaxTime=INFINITE State=UP
CONF
  export SLURM_CONF="$dir/slurm.conf"
  slurmctld -i || { echo "private_slurm: slurmctld did not start" >&2; return 1; }
  slurmd -N localhost || { echo "private_slurm: slurmd did not start" >&2; return 1; }
  local waited
  for ((waited = 0; waited < 60; ++waited)); do
    [[ "$(sinfo -h -n localhost -o %t 2> /dev/null)" == idle ]] && return 0
    sleep 1
  done
  echo "private_slurm: the node did not become idle:" >&2
  sinfo >&2 || true
  tail -n 20 "$dir/log/slurmctld.log" "$dir/log/slurmd.log" >&2 || true
  return 1
}

stop_private_slurm() {
  local dir="$private_slurm_dir" pid_file pid
  [[ -n "$dir" ]] || return 0
  scancel --quiet --user root 2> /dev/null || true
  for pid_file in "$dir/slurmd.pid" "$dir/slurmctld.pid" "$dir/munged.pid"; do
    [[ -f "$pid_file" ]] || continue
    pid=$(cat "$pid_file")
    kill "$pid" 2> /dev/null || true
    for ((i = 0; i < 50; ++i)); do
      kill -0 "$pid" 2> /dev/null || break
      sleep 0.1
    done
    kill -9 "$pid" 2> /dev/null || true
  done
  private_slurm_dir=""
}
