#!/usr/bin/env bash
# A single-node Slurm on this machine, for trying `--runner slurm` (docs/scale_out.md).
# Run as root with the Debian packages slurm-wlm and munge (tools/setup.sh installs them):
#   bash tools/batch/slurm_local.sh start [DIR]   writes DIR/slurm.conf (default /tmp/gvo_slurm), starts
#                                          munged, slurmctld and slurmd; then
#   export SLURM_CONF=DIR/slurm.conf         and use sbatch / gvo ... --runner slurm
#   bash tools/batch/slurm_local.sh stop [DIR]    stops the two Slurm daemons it started
set -euo pipefail
mode=${1:-}
dir=${2:-/tmp/gvo_slurm}
case "$mode" in
start)
  mkdir -p "$dir/state" "$dir/spool" "$dir/log"
  host=$(hostname)
  cat > "$dir/slurm.conf" <<CONF
ClusterName=gvo
SlurmctldHost=$host
AuthType=auth/munge
ProctrackType=proctrack/linuxproc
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
  pgrep -x munged > /dev/null || munged --force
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
  for p in slurmd slurmctld; do
    [ -f "$dir/$p.pid" ] && kill "$(cat "$dir/$p.pid")" 2>/dev/null || true
  done
  ;;
*)
  echo "usage: bash tools/batch/slurm_local.sh start|stop [DIR]" >&2
  exit 2
  ;;
esac
