#!/usr/bin/env bash
# A real single-node Slurm cluster on localhost, as root: Debian's slurm-wlm and munge, a
# generated munge key, slurmctld and slurmd with the machine's CPUs and memory.
# Writes the daemons' pids to $SLURM_STATE/pids; .ci/slurm-down.sh stops them.
set -euo pipefail
state=${SLURM_STATE:-/tmp/evtol-slurm}
if ! command -v slurmctld >/dev/null || ! command -v munged >/dev/null; then
  apt-get update -qq
  DEBIAN_FRONTEND=noninteractive apt-get install -y -qq slurm-wlm munge >/dev/null
fi
# Daemons an earlier call left are stopped first.
bash "$(dirname "$0")/slurm-down.sh"
rm -rf "$state"
mkdir -p "$state"/{ctld,d,log} /etc/slurm /etc/munge /run/munge /var/lib/munge /var/log/munge
: > "$state/pids"

# munge: a fresh key, the daemon as root (--force: root is the only user here).
dd if=/dev/urandom of=/etc/munge/munge.key bs=1024 count=1 status=none
chmod 400 /etc/munge/munge.key
chown root:root /etc/munge/munge.key /run/munge /var/lib/munge /var/log/munge
munged --force --pid-file="$state/munged.pid" --socket=/run/munge/munge.socket.2
sleep 0.5
cat "$state/munged.pid" >> "$state/pids"
munge -n | unmunge >/dev/null

host=$(hostname -s)
cpus=$(nproc)
mem=$(( $(awk '/MemTotal/ {print $2}' /proc/meminfo) / 1024 - 1024 ))
cat > /etc/slurm/slurm.conf <<CONF
ClusterName=evtol-ci
SlurmctldHost=$host
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
SelectType=select/cons_tres
SelectTypeParameters=CR_CPU
MpiDefault=none
ReturnToService=2
StateSaveLocation=$state/ctld
SlurmdSpoolDir=$state/d
SlurmctldPidFile=$state/slurmctld.pid
SlurmdPidFile=$state/slurmd.pid
SlurmctldLogFile=$state/log/slurmctld.log
SlurmdLogFile=$state/log/slurmd.log
AccountingStorageType=accounting_storage/none
JobCompType=jobcomp/none
NodeName=$host CPUs=$cpus RealMemory=$mem State=UNKNOWN
PartitionName=ci Nodes=$host Default=YES MaxTime=INFINITE State=UP
CONF

slurmctld
slurmd
for _ in $(seq 1 60); do
  if [ -s "$state/slurmctld.pid" ] && [ -s "$state/slurmd.pid" ] && sinfo -h -o %T 2>/dev/null | grep -q idle; then
    break
  fi
  sleep 0.5
done
cat "$state/slurmctld.pid" "$state/slurmd.pid" >> "$state/pids"
sinfo
sinfo -h -o %T | grep -q idle || { echo "slurm did not come up"; tail -20 "$state"/log/*.log; exit 1; }
