#!/usr/bin/env bash
# A one-node Slurm cluster on this machine, for trying the cluster executor locally and for
# its tests (scripts/test.sh starts and stops it): Debian's slurm-wlm and munge, one node
# with every CPU, one partition `debug`, no cgroups and no accounting database.
# GADRL_SLURM_CPUS=32 declares 32 CPUs whatever the machine has (slurmd's config_overrides),
# to measure how fast a whole batch starts; the tasks then share the real cores.
#
#   sudo ./scripts/slurm-local.sh start    # installs the packages if missing, starts
#                                          # munged, slurmctld and slurmd; prints sinfo
#   sudo ./scripts/slurm-local.sh stop
#
# Checked on Debian 12 (slurm 22.05) inside a container: job arrays run
# (`sbatch --array=0-3%2`); `sacct` needs accounting storage, so job states come from
# `squeue` and `scontrol show job` (kept for MinJobAge seconds after a job ends).
set -euo pipefail
action="${1:-start}"
conf=/etc/slurm/slurm.conf
case "$action" in
  start)
    if ! command -v slurmd >/dev/null || ! command -v munged >/dev/null; then
      apt-get update -q
      DEBIAN_FRONTEND=noninteractive apt-get install -y -q --no-install-recommends slurm-wlm munge
    fi
    if pgrep -x slurmctld >/dev/null && pgrep -x slurmd >/dev/null; then
      echo "slurm is already running; stop it first to start afresh" >&2
      sinfo
      exit 0
    fi
    if [ -e "$conf" ] && ! grep -q '^ClusterName=gadrl-local$' "$conf"; then
      echo "$conf exists and is not this script's: refusing to replace a real cluster's config" >&2
      exit 1
    fi
    host="$(hostname)"
    cpus="${GADRL_SLURM_CPUS:-$(nproc)}"
    overrides=""
    if [ "$cpus" != "$(nproc)" ]; then
      overrides="SlurmdParameters=config_overrides"
    fi
    # A throwaway cluster: its controller state starts empty every time.
    rm -rf /var/spool/gadrl-slurmctld
    mkdir -p /etc/slurm /var/spool/gadrl-slurmctld /var/spool/gadrl-slurmd /var/log/slurm /run/munge /etc/munge
    if [ ! -s /etc/munge/munge.key ]; then
      dd if=/dev/urandom of=/etc/munge/munge.key bs=1 count=1024 2>/dev/null
    fi
    chown -R munge:munge /etc/munge /run/munge
    chmod 400 /etc/munge/munge.key
    cat > "$conf" <<CONF
ClusterName=gadrl-local
SlurmctldHost=$host
SlurmUser=root
AuthType=auth/munge
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
SchedulerType=sched/backfill
SelectType=select/cons_tres
SelectTypeParameters=CR_Core
StateSaveLocation=/var/spool/gadrl-slurmctld
SlurmdSpoolDir=/var/spool/gadrl-slurmd
SlurmctldLogFile=/var/log/slurm/slurmctld.log
SlurmdLogFile=/var/log/slurm/slurmd.log
ReturnToService=2
MinJobAge=600
JobAcctGatherType=jobacct_gather/none
$overrides
NodeName=$host CPUs=$cpus State=UNKNOWN
PartitionName=debug Nodes=$host Default=YES MaxTime=INFINITE State=UP
CONF
    pgrep -x munged >/dev/null || munged --force
    pgrep -x slurmctld >/dev/null || slurmctld || { tail -3 /var/log/slurm/slurmctld.log >&2; exit 1; }
    pgrep -x slurmd >/dev/null || slurmd || { tail -3 /var/log/slurm/slurmd.log >&2; exit 1; }
    for _ in $(seq 1 20); do
      if sinfo -h -o %t 2>/dev/null | grep -q idle; then
        sinfo
        exit 0
      fi
      sleep 0.5
    done
    echo "slurm did not come up; see /var/log/slurm/" >&2
    exit 1
    ;;
  stop)
    pkill -x slurmd || true
    pkill -x slurmctld || true
    pkill -x munged || true
    running() {
      for d in slurmd slurmctld slurmscriptd munged; do
        pgrep -x "$d" >/dev/null && echo "$d"
      done
      return 0
    }
    for _ in $(seq 1 20); do
      [ -z "$(running)" ] && exit 0
      sleep 0.25
    done
    echo "still running after 5 s: $(running | tr '\n' ' ')" >&2
    exit 1
    ;;
  *)
    echo "usage: $0 start|stop" >&2
    exit 2
    ;;
esac
