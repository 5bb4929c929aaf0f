#!/usr/bin/env bash
# A one-node Slurm cluster on this machine (slurmctld and slurmd on localhost, authenticated
# by munge), for trying the job scripts beside this one without a real cluster. Needs Debian's
# slurm-wlm and munge, and root (slurmd runs jobs as their user).
#
#   eval "$(scripts/slurm/local-cluster.sh start DIR)"   # prints: export SLURM_CONF=DIR/slurm.conf
#   scripts/slurm/local-cluster.sh stop DIR
#
# DIR holds the generated slurm.conf, the daemons' state, spool, logs and pid files.
set -euo pipefail
if [ $# -ne 2 ] || { [ "$1" != start ] && [ "$1" != stop ]; }; then
    echo "usage: $0 start|stop DIR" >&2
    exit 2
fi
action="$1"
mkdir -p "$2"
dir="$(cd "$2" && pwd)"
conf="$dir/slurm.conf"
if [ "$action" = stop ]; then
    # munged stays: other users of munge on the machine may need it.
    for d in slurmd slurmctld; do
        if [ -f "$dir/$d.pid" ]; then
            pid="$(cat "$dir/$d.pid")"
            kill "$pid" 2>/dev/null || true
            for _ in $(seq 1 50); do kill -0 "$pid" 2>/dev/null || break; sleep 0.1; done
            rm -f "$dir/$d.pid"
        fi
    done
    exit 0
fi
for tool in munged slurmctld slurmd sinfo sbatch; do
    command -v "$tool" >/dev/null || {
        echo "$0: $tool not found: install Debian's slurm-wlm and munge" >&2
        exit 1
    }
done
# munge: a key, and its daemon (as root here, which munged only allows with --force).
if [ ! -s /etc/munge/munge.key ]; then
    mkdir -p /etc/munge
    dd if=/dev/urandom bs=1 count=1024 of=/etc/munge/munge.key status=none
    chmod 400 /etc/munge/munge.key
fi
mkdir -p /run/munge /var/log/munge /var/lib/munge
# The daemons' own output goes to stderr: stdout is the one line the caller evaluates.
if ! munge -n >/dev/null 2>&1; then
    munged --force >&2
fi
munge -n | unmunge >/dev/null
host="$(hostname -s)"
cpus="$(nproc)"
mem=$(($(awk '/MemTotal/ {print $2}' /proc/meminfo) / 1024 / 2))
mkdir -p "$dir/state" "$dir/spool"
cat >"$conf" <<EOF
ClusterName=lfo-local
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
StateSaveLocation=$dir/state
SlurmdSpoolDir=$dir/spool
SlurmctldPidFile=$dir/slurmctld.pid
SlurmdPidFile=$dir/slurmd.pid
SlurmctldLogFile=$dir/slurmctld.log
SlurmdLogFile=$dir/slurmd.log
SlurmctldPort=6817
SlurmdPort=6818
AccountingStorageType=accounting_storage/none
JobCompType=jobcomp/none
SchedulerType=sched/backfill
MinJobAge=30
NodeName=$host CPUs=$cpus RealMemory=$mem State=UNKNOWN
PartitionName=local Nodes=$host Default=YES MaxTime=INFINITE State=UP
EOF
export SLURM_CONF="$conf"
slurmctld -f "$conf" >&2
slurmd -f "$conf" >&2
# Wait until the node takes jobs.
for _ in $(seq 1 60); do
    state="$(sinfo -h -N -o %t 2>/dev/null | head -1 || true)"
    case "$state" in
        idle* | mix* | alloc*) printf 'export SLURM_CONF=%q\n' "$conf"; exit 0 ;;
    esac
    sleep 1
done
echo "$0: the node did not come up (state '${state:-none}'); see $dir/slurmctld.log and $dir/slurmd.log" >&2
exit 1
