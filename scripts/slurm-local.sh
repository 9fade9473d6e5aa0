#!/bin/bash
# scripts/slurm-local.sh start|stop|status: a one-node Slurm cluster on this machine, for
# `ttc batch --backend slurm` and its tests (ctest -L slurm).
#
# start: installs Debian's slurm-wlm and munge if missing; writes, in a folder of its own
# ($TTC_SLURM_DIR, default /var/tmp/ttc-slurm), a munge key, a slurm.conf for this host
# (its hostname, its cores from nproc) and the daemons' state, spool, log and pid files;
# starts munged (on its own socket), slurmctld and slurmd; waits until sinfo shows the
# node idle. Runs as root (Slurm 22.05 here: proctrack/linuxproc, task/none, no
# accounting daemon). Clients find the cluster through SLURM_CONF: this script prints
# the export line, and links /etc/slurm/slurm.conf to its file when there is none.
# stop: ends exactly the daemons it started (their pid files), removes its link.
set -euo pipefail

dir=${TTC_SLURM_DIR:-/var/tmp/ttc-slurm}
conf=$dir/slurm.conf
socket=$dir/munge/munge.socket

log() { echo "slurm-local: $*" >&2; }

install_if_missing() {
  if command -v slurmctld >/dev/null && command -v slurmd >/dev/null &&
     command -v sbatch >/dev/null && command -v munged >/dev/null; then
    return
  fi
  log "installing slurm-wlm and munge (Debian packages)"
  DEBIAN_FRONTEND=noninteractive apt-get install -y --no-install-recommends slurm-wlm munge
}

alive() {  # alive PIDFILE: the process it names runs
  [[ -f $1 ]] && kill -0 "$(cat "$1")" 2>/dev/null
}

write_conf() {
  local host cpus
  host=$(hostname -s)
  cpus=$(nproc)
  cat >"$conf" <<EOF
# Written by scripts/slurm-local.sh: a one-node cluster on $host.
ClusterName=ttc-local
SlurmctldHost=$host
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
CredType=cred/munge
AuthInfo=socket=$socket
SlurmctldPort=6817
SlurmdPort=6818
StateSaveLocation=$dir/ctld
SlurmdSpoolDir=$dir/spool
SlurmctldPidFile=$dir/slurmctld.pid
SlurmdPidFile=$dir/slurmd.pid
SlurmctldLogFile=$dir/slurmctld.log
SlurmdLogFile=$dir/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
JobCompType=jobcomp/none
SchedulerType=sched/backfill
SelectType=select/cons_tres
SelectTypeParameters=CR_Core
MpiDefault=none
ReturnToService=2
SlurmdTimeout=60
InactiveLimit=0
KillWait=10
MinJobAge=300
NodeName=$host CPUs=$cpus State=UNKNOWN
PartitionName=local Nodes=$host Default=YES MaxTime=INFINITE State=UP
EOF
}

start() {
  [[ $(id -u) == 0 ]] || { log "run as root (the daemons run as root here)"; exit 2; }
  install_if_missing
  mkdir -p "$dir/ctld" "$dir/spool" "$dir/munge"
  chmod 700 "$dir/munge"
  if alive "$dir/munged.pid" || alive "$dir/slurmctld.pid" || alive "$dir/slurmd.pid"; then
    log "already running (from $dir); stop it first"
    exit 1
  fi
  if [[ ! -f $dir/munge.key ]]; then
    dd if=/dev/urandom of="$dir/munge.key" bs=1024 count=1 status=none
    chmod 400 "$dir/munge.key"
  fi
  write_conf
  munged --force --key-file="$dir/munge.key" --socket="$socket" \
    --pid-file="$dir/munged.pid" --log-file="$dir/munged.log" --seed-file="$dir/munge.seed"
  export SLURM_CONF=$conf
  slurmctld -f "$conf"
  slurmd -f "$conf"
  if [[ ! -e /etc/slurm/slurm.conf ]]; then
    mkdir -p /etc/slurm
    ln -s "$conf" /etc/slurm/slurm.conf
  fi
  for _ in $(seq 60); do
    local state
    state=$(sinfo -h -N -o %t 2>/dev/null || true)
    if [[ $state == idle* ]]; then
      log "node $(hostname -s) idle ($(nproc) cores); export SLURM_CONF=$conf"
      return
    fi
    sleep 1
  done
  log "the node did not become idle in 60 s; see $dir/*.log"
  sinfo -N -l || true
  exit 1
}

stop() {
  local name pid
  for name in slurmd slurmctld munged; do
    if alive "$dir/$name.pid"; then
      pid=$(cat "$dir/$name.pid")
      kill "$pid"
      for _ in $(seq 30); do kill -0 "$pid" 2>/dev/null || break; sleep 0.5; done
      log "stopped $name ($pid)"
    fi
    rm -f "$dir/$name.pid"
  done
  if [[ -L /etc/slurm/slurm.conf && $(readlink /etc/slurm/slurm.conf) == "$conf" ]]; then
    rm /etc/slurm/slurm.conf
  fi
}

status() {
  local name
  for name in munged slurmctld slurmd; do
    if alive "$dir/$name.pid"; then echo "$name running ($(cat "$dir/$name.pid"))"
    else echo "$name not running"; fi
  done
}

case ${1:-} in
  start) start ;;
  stop) stop ;;
  status) status ;;
  *) echo "usage: $0 start|stop|status" >&2; exit 2 ;;
esac
