#!/bin/bash
# Install + configure + start a single-node Slurm cluster on loopback (Debian 12, root, no systemd).
set -euo pipefail
export DEBIAN_FRONTEND=noninteractive
if ! command -v slurmctld >/dev/null || ! command -v slurmd >/dev/null || ! command -v sbatch >/dev/null || ! command -v munged >/dev/null; then
  apt-get update -qq
  apt-get install -y -qq --no-install-recommends slurmctld slurmd slurm-client munge >/dev/null
fi
S=/tmp/slurm
mkdir -p /etc/slurm
cat > /etc/slurm/slurm.conf <<CONF
ClusterName=ci
SlurmctldHost=localhost(127.0.0.1)
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
CredType=cred/munge
SlurmctldPort=6817
SlurmdPort=6818
StateSaveLocation=$S/state
SlurmdSpoolDir=$S/spool
SlurmctldPidFile=$S/slurmctld.pid
SlurmdPidFile=$S/slurmd.pid
SlurmctldLogFile=$S/slurmctld.log
SlurmdLogFile=$S/slurmd.log
SlurmctldDebug=info
SlurmdDebug=info
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
JobCompType=jobcomp/none
SelectType=select/cons_tres
SelectTypeParameters=CR_Core
SchedulerType=sched/backfill
SchedulerParameters=batch_sched_delay=0,sched_min_interval=0
ReturnToService=2
MpiDefault=none
SwitchType=switch/none
MailProg=/bin/true
CommunicationParameters=NoInAddrAny
MaxArraySize=10001
MaxJobCount=50000
NodeName=localhost NodeAddr=127.0.0.1 CPUs=$(nproc) State=UNKNOWN
PartitionName=debug Nodes=localhost Default=YES MaxTime=INFINITE State=UP
CONF
bash "$(dirname "$0")/slurm-down.sh"   # idempotent: stop a previous instance first
rm -rf $S/state $S/spool   # fresh cluster every time: no stale node/job state
mkdir -p $S/state $S/spool
rm -f $S/slurmctld.log $S/slurmd.log
# munge: key (postinst normally made one), socket dir, daemon as user munge
if [ ! -s /etc/munge/munge.key ]; then
  mungekey --create --keyfile=/etc/munge/munge.key
  chown munge:munge /etc/munge/munge.key; chmod 600 /etc/munge/munge.key
fi
install -d -o munge -g munge -m 0755 /run/munge
if ! munge -n >/dev/null 2>&1; then
  runuser -u munge -- /usr/sbin/munged
fi
for i in $(seq 1 50); do munge -n | unmunge >/dev/null 2>&1 && break; sleep 0.1; done
munge -n | unmunge >/dev/null
slurmctld              # daemonizes; pid in $S/slurmctld.pid, log $S/slurmctld.log
slurmd -N localhost    # daemonizes; -N: node name in slurm.conf, not the hostname
for i in $(seq 1 300); do
  st=$(sinfo -h -n localhost -o '%T' 2>/dev/null || true)
  [ "$st" = idle ] && exit 0
  sleep 0.1
done
echo "node not idle (state '$st')" >&2; sinfo >&2 || true
tail -n 30 $S/slurmctld.log $S/slurmd.log >&2 || true
exit 1
