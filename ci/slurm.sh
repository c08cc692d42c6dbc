#!/usr/bin/env bash
# A one-node Slurm cluster for the tests, without systemd: this machine is controller and
# node. Needs Debian's slurmctld slurmd slurm-client munge, and root.
#     bash ci/slurm.sh start   # prints `export SLURM_CONF=...`; waits until the node is idle
#     bash ci/slurm.sh stop    # stops exactly the daemons `start` started, by PID
# State, spool, logs and PIDs live in $BILAYER_SLURM_DIR (default /tmp/bilayer-slurm).
set -euo pipefail
dir="${BILAYER_SLURM_DIR:-/tmp/bilayer-slurm}"
conf="$dir/slurm.conf"

stop() {
  for name in slurmd slurmctld munged; do
    pidfile="$dir/$name.pid"
    [ -f "$pidfile" ] || continue
    pid="$(cat "$pidfile")"
    if [ -n "$pid" ] && kill -0 "$pid" 2>/dev/null; then
      kill "$pid" 2>/dev/null || true
      for _ in $(seq 1 50); do kill -0 "$pid" 2>/dev/null || break; sleep 0.1; done
      kill -9 "$pid" 2>/dev/null || true
    fi
    rm -f "$pidfile"
  done
}

start() {
  for bin in slurmctld slurmd sinfo sbatch munged; do
    command -v "$bin" >/dev/null 2>&1 || PATH="$PATH:/usr/sbin"
    command -v "$bin" >/dev/null 2>&1 || {
      echo "ci/slurm.sh: $bin not found: apt-get install slurmctld slurmd slurm-client munge" >&2
      exit 1
    }
  done
  stop
  mkdir -p "$dir"/{state,spool,log,munge}
  host="$(hostname -s)"
  cpus="$(nproc)"
  mem_total="$(free -m | awk '/^Mem:/ {print $2}')"
  real_mem=$(( mem_total > 2048 ? mem_total - 1024 : mem_total / 2 ))

  # munge: a key owned by the munge user, the daemon run as that user.
  if [ ! -s /etc/munge/munge.key ]; then
    mkdir -p /etc/munge
    if command -v mungekey >/dev/null 2>&1; then
      mungekey --create --keyfile=/etc/munge/munge.key
    else
      dd if=/dev/urandom of=/etc/munge/munge.key bs=1 count=1024 status=none
    fi
  fi
  chown munge:munge /etc/munge/munge.key /etc/munge
  chmod 0400 /etc/munge/munge.key
  chmod 0700 /etc/munge
  chown munge:munge "$dir/munge"
  mkdir -p /run/munge /var/lib/munge /var/log/munge
  chown munge:munge /run/munge /var/lib/munge /var/log/munge
  runuser -u munge -- /usr/sbin/munged --foreground \
    --socket=/run/munge/munge.socket.2 --pid-file="$dir/munge/munged.pid" \
    --log-file="$dir/munge/munged.log" --seed-file="$dir/munge/munged.seed" \
    >"$dir/log/munged.out" 2>&1 &
  echo $! >"$dir/munged.pid"
  for _ in $(seq 1 50); do [ -S /run/munge/munge.socket.2 ] && break; sleep 0.1; done

  cat >"$conf" <<EOF
ClusterName=bilayer
SlurmctldHost=$host
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
SelectType=select/cons_tres
SelectTypeParameters=CR_Core
SchedulerType=sched/backfill
ReturnToService=2
StateSaveLocation=$dir/state
SlurmdSpoolDir=$dir/spool
SlurmctldPidFile=$dir/slurmctld.daemon.pid
SlurmdPidFile=$dir/slurmd.daemon.pid
SlurmctldLogFile=$dir/log/slurmctld.log
SlurmdLogFile=$dir/log/slurmd.log
SlurmctldPort=6817
SlurmdPort=6818
MpiDefault=none
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
MaxArraySize=10001
InactiveLimit=0
KillWait=5
MinJobAge=30
NodeName=$host CPUs=$cpus RealMemory=$real_mem State=UNKNOWN
PartitionName=debug Nodes=$host Default=YES MaxTime=INFINITE State=UP
EOF
  export SLURM_CONF="$conf"
  slurmctld -D -i -f "$conf" >"$dir/log/slurmctld.out" 2>&1 &
  echo $! >"$dir/slurmctld.pid"
  sleep 1
  slurmd -D -f "$conf" >"$dir/log/slurmd.out" 2>&1 &
  echo $! >"$dir/slurmd.pid"
  for _ in $(seq 1 120); do
    if sinfo -h -N -o '%T' 2>/dev/null | grep -qx 'idle'; then
      echo "export SLURM_CONF=$conf"
      return 0
    fi
    sleep 0.5
  done
  echo "ci/slurm.sh: the node did not become idle; logs in $dir/log:" >&2
  tail -n 20 "$dir"/log/*.log "$dir"/log/*.out >&2 || true
  stop
  exit 1
}

case "${1:-}" in
  start) start ;;
  stop) stop ;;
  *) echo "usage: bash ci/slurm.sh start|stop" >&2; exit 2 ;;
esac
