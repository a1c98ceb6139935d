#!/usr/bin/env bash
# A sweep on a real SLURM: installs Debian's slurm-wlm and munge if absent, starts munged,
# slurmctld and slurmd as a single-node cluster on this host (state, spool and logs in a
# temporary directory, ports of its own), submits what `swarm slurm` writes for 8 shards of
# the Fig 4.7 sweep, waits for the job array and the merge job, and compares the merged
# output byte for byte with a single `swarm run`. It stops only the daemons it started, by
# their pids. Usage: tests/slurm/run.sh [path/to/swarm]   (default: target/debug/swarm)
set -euo pipefail
cd "$(dirname "$0")/../.."
root=$(pwd)
swarm=$(realpath -m "${1:-${CARGO_TARGET_DIR:-target}/debug/swarm}")
replicates=${SLURM_TEST_REPLICATES:-100}
shards=8
[ -x "$swarm" ] || { echo "slurm test: no swarm binary at $swarm (run cargo build first)"; exit 1; }

if ! command -v slurmctld >/dev/null || ! command -v munged >/dev/null; then
  echo "slurm test: installing slurm-wlm and munge"
  apt-get update -qq
  DEBIAN_FRONTEND=noninteractive apt-get install -y -qq slurm-wlm munge >/dev/null
fi

work=$(mktemp -d /tmp/swarm-slurm.XXXXXX)
chmod 755 "$work"
pids=()
stop_daemons() {
  local pid
  for pid in "${pids[@]}"; do kill "$pid" 2>/dev/null || true; done
  for pid in "${pids[@]}"; do
    for _ in $(seq 50); do kill -0 "$pid" 2>/dev/null || break; sleep 0.1; done
  done
}
show_logs() {
  for log in "$work"/*.log "$work"/munge/*.log "$work"/sweep/logs/*.log; do
    [ -f "$log" ] && { echo "== $log"; tail -n 40 "$log"; }
  done
}
trap 'status=$?; [ $status -ne 0 ] && show_logs; stop_daemons; exit $status' EXIT

# munged, as the munge user, with its socket directory and log directory owned by munge.
install -d -o munge -g munge -m 0755 /run/munge "$work/munge"
install -d -o munge -g munge -m 0700 /var/log/munge /var/lib/munge /etc/munge
if [ ! -s /etc/munge/munge.key ]; then
  runuser -u munge -- /usr/sbin/mungekey --create --keyfile=/etc/munge/munge.key 2>/dev/null \
    || { dd if=/dev/urandom bs=1 count=1024 of=/etc/munge/munge.key 2>/dev/null; chown munge:munge /etc/munge/munge.key; chmod 0400 /etc/munge/munge.key; }
fi
socket="$work/munge/munge.socket"
runuser -u munge -- /usr/sbin/munged --socket="$socket" --pid-file="$work/munge/munged.pid" \
  --log-file="$work/munge/munged.log" --seed-file="$work/munge/munged.seed"
for _ in $(seq 50); do [ -s "$work/munge/munged.pid" ] && break; sleep 0.1; done
pids+=("$(cat "$work/munge/munged.pid")")

# Ports of this run's own, so another cluster on the machine is left alone.
port=$((20000 + RANDOM % 20000))
host=$(hostname -s)
mkdir -p "$work/state" "$work/spool"
cat >"$work/slurm.conf" <<EOF
ClusterName=swarmtest
SlurmctldHost=$host
SlurmctldPort=$port
SlurmdPort=$((port + 1))
AuthType=auth/munge
AuthInfo=socket=$socket
CredType=cred/munge
SlurmUser=root
SlurmdUser=root
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
SelectType=select/cons_tres
SelectTypeParameters=CR_Core
SchedulerType=sched/backfill
MpiDefault=none
ReturnToService=2
StateSaveLocation=$work/state
SlurmdSpoolDir=$work/spool
SlurmctldPidFile=$work/slurmctld.pid
SlurmdPidFile=$work/slurmd.pid
SlurmctldLogFile=$work/slurmctld.log
SlurmdLogFile=$work/slurmd.log
AccountingStorageType=accounting_storage/none
JobCompType=jobcomp/none
NodeName=$host CPUs=$(nproc) State=UNKNOWN
PartitionName=debug Nodes=$host Default=YES MaxTime=INFINITE State=UP
EOF
export SLURM_CONF="$work/slurm.conf"
/usr/sbin/slurmctld -D -c -f "$SLURM_CONF" >"$work/slurmctld.out.log" 2>&1 &
pids+=($!)
/usr/sbin/slurmd -D -f "$SLURM_CONF" >"$work/slurmd.out.log" 2>&1 &
pids+=($!)
for _ in $(seq 100); do sinfo -h -o %T 2>/dev/null | grep -qE '^idle' && break; sleep 0.2; done
sinfo -h -o '%P %T %D' | grep -q idle || { echo "slurm test: the node never became idle"; exit 1; }
echo "slurm test: cluster up on $host (ports $port, $((port + 1)))"

# The sweep, as a user would submit it from a login node.
cd "$work"
scenario="$root/scenarios/ch4/fig4_7.swarm"
"$swarm" slurm "$scenario" --replicates "$replicates" --shards "$shards" --out sweep --cpus-per-task 1 --time 0:05:00
submitted=$(bash sweep/submit.sh)
echo "$submitted"
array=$(echo "$submitted" | sed -n 's/.*job array \([0-9]*\).*/\1/p')
merge=$(echo "$submitted" | sed -n 's/.*merge as job \([0-9]*\).*/\1/p')
[ -n "$array" ] && [ -n "$merge" ] || { echo "slurm test: could not read the job ids"; exit 1; }

# Meanwhile, the single run to compare with.
"$swarm" run "$scenario" --replicates "$replicates" --out single >single.txt

deadline=$((SECONDS + 170))
while [ -n "$(squeue -h -j "$array,$merge" 2>/dev/null)" ]; do
  [ $SECONDS -lt $deadline ] || { echo "slurm test: jobs still queued after 170 s"; squeue; exit 1; }
  if squeue -h -j "$merge" -o %r 2>/dev/null | grep -q DependencyNeverSatisfied; then
    echo "slurm test: an array task failed, so the merge can never start"; exit 1
  fi
  sleep 1
done
for i in $(seq "$shards"); do
  grep -q "shard $i/$shards ran" "sweep/logs/shard-$i.log" || { echo "slurm test: shard $i did not run"; exit 1; }
done
[ -f sweep/results/manifest.json ] || { echo "slurm test: the merge job wrote no results"; exit 1; }

# Byte for byte: every file but invocation.json (the command line and threads of each).
for f in single/*.csv single/manifest.json; do cmp "$f" "sweep/results/$(basename "$f")"; done
[ "$(ls single)" = "$(ls sweep/results)" ] || { echo "slurm test: different files"; exit 1; }
diff <(sed '$d' single.txt) <(sed '$d' sweep/logs/merge.log) >/dev/null \
  || { echo "slurm test: the merge's summary differs from the single run's"; exit 1; }
echo "slurm test: $shards shards of $(basename "$scenario") (--replicates $replicates) on SLURM merged to the single run's output, byte for byte"
rm -rf "$work"
