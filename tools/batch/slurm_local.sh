#!/usr/bin/env bash
# A single-node Slurm on this machine, for trying `--runner slurm` (docs/scale_out.md).
# Run as root with the Debian packages slurm-wlm and munge (tools/setup.sh installs them):
#   bash tools/batch/slurm_local.sh start [DIR]   writes DIR/slurm.conf (default /tmp/gvo_slurm), starts
#                                          munged, slurmctld and slurmd; then
#   export SLURM_CONF=DIR/slurm.conf         and use sbatch / gvo ... --runner slurm
#   bash tools/batch/slurm_local.sh stop [DIR]    stops the daemons it started (munged only if it started it)
# GVO_SLURM_PORT=P (default 6817) puts slurmctld on port P and slurmd on P+1, so that a test can
# start its own beside another Slurm.
set -euo pipefail
mode=${1:-}
dir=${2:-/tmp/gvo_slurm}
case "$mode" in
start)
  mkdir -p "$dir/state" "$dir/spool" "$dir/log"
  host=$(hostname)
  port=${GVO_SLURM_PORT:-6817}
  cat > "$dir/slurm.conf" <<CONF
ClusterName=gvo
SlurmctldHost=$host
SlurmctldPort=$port
SlurmdPort=$((port + 1))
AuthType=auth/munge
ProctrackType=proctrack/pgid
TaskPlugin=task/none
SelectType=select/cons_tres
SelectTypeParameters=CR_Core
SlurmUser=root
SlurmctldPidFile=$dir/slurmctld.pid
SlurmdPidFile=$dir/slurmd.pid
StateSaveLocation=$dir/state
SlurmdSpoolDir=$dir/spool
SlurmctldLogFile=$dir/log/slurmctld.log
SlurmdLogFile=$dir/log/slurmd.log
ReturnToService=2
MpiDefault=none
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
NodeName=$host CPUs=$(nproc) State=UNKNOWN
PartitionName=debug Nodes=ALL Default=YES MaxTime=INFINITE State=UP
CONF
  mkdir -p /run/munge && chown munge:munge /run/munge
  # a munged that answers (a name in the process table may be a zombie's)
  if ! munge -n 2>/dev/null | unmunge > /dev/null 2>&1; then
    munged --force
    cp /run/munge/munged.pid "$dir/munged.started"
  fi
  slurmctld -f "$dir/slurm.conf"
  slurmd -f "$dir/slurm.conf"
  for _ in $(seq 20); do
    SLURM_CONF="$dir/slurm.conf" sinfo -h -o %T 2>/dev/null | grep -q idle && break
    sleep 0.5
  done
  SLURM_CONF="$dir/slurm.conf" sinfo
  echo "export SLURM_CONF=$dir/slurm.conf"
  ;;
stop)
  pids=()
  for p in slurmd slurmctld munged; do
    f="$dir/$p.pid"
    [ "$p" = munged ] && f="$dir/munged.started"
    if [ -f "$f" ]; then
      pid=$(cat "$f")
      kill "$pid" 2>/dev/null && pids+=("$pid")
      rm -f "$f"
    fi
  done
  # until they are gone (a zombie counts as gone): the next start may reuse the ports
  alive() { [ -d "/proc/$1" ] && ! grep -q '^State:.*Z' "/proc/$1/status" 2>/dev/null; }
  for pid in "${pids[@]}"; do
    for _ in $(seq 50); do alive "$pid" || break; sleep 0.1; done
    alive "$pid" && kill -9 "$pid" 2>/dev/null
  done
  true
  ;;
*)
  echo "usage: bash tools/batch/slurm_local.sh start|stop [DIR]" >&2
  exit 2
  ;;
esac
