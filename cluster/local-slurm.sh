# Sourced by cluster/test-local-slurm and cluster/compare-local-slurm: a one-node Slurm
# on this machine (munged, slurmctld, slurmd on private ports and sockets under a
# temporary folder; proctrack/linuxproc, task/none: no cgroups), stopped by the process
# ids it started when the sourcing script exits. Needs root. Defines: work (the folder),
# SLURM_CONF (exported), deadline, say, die, wait_for, queue_empty, rows_in.
say() { echo "== $(basename "$0"): $*"; }
die() { echo "$(basename "$0"): FAILED: $*" >&2; exit 1; }
[ "$(id -u)" = 0 ] || die "needs root (it starts slurmd and munged)"
[ -x "$bin" ] || die "no skyguide binary at $bin (cargo build --release)"

if ! command -v slurmctld >/dev/null || ! command -v slurmd >/dev/null || ! command -v munged >/dev/null; then
  say "installing slurm-wlm and munge"
  (apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq slurm-wlm munge) >/dev/null \
    || die "could not install slurm-wlm and munge"
fi
deadline=$(( $(date +%s) + ${SKYGUIDE_SLURM_TIMEOUT:-280} ))
started=$(date +%s)

work="$(mktemp -d /tmp/skyguide-slurm.XXXXXX)"
pids=()
cleanup() {
  local rc=$?
  for p in "${pids[@]}"; do kill "$p" 2>/dev/null || true; done
  for _ in $(seq 50); do
    local alive=0
    for p in "${pids[@]}"; do kill -0 "$p" 2>/dev/null && alive=1; done
    [ "$alive" = 0 ] && break
    sleep 0.2
  done
  for p in "${pids[@]}"; do kill -9 "$p" 2>/dev/null || true; done
  if [ "$rc" != 0 ]; then
    for f in "$work"/*.log; do [ -f "$f" ] && { echo "--- $f"; tail -20 "$f"; }; done >&2
  fi
  rm -rf "$work"
  exit "$rc"
}
trap cleanup EXIT
trap 'exit 130' INT TERM

# Wait until "$@" succeeds, or fail after the deadline.
wait_for() {
  local what="$1"; shift
  until "$@" >/dev/null 2>&1; do
    [ "$(date +%s)" -lt "$deadline" ] || die "timed out waiting for $what"
    sleep 0.2
  done
}

host="$(hostname -s)"
say "munged"
dd if=/dev/urandom of="$work/munge.key" bs=1024 count=1 status=none
chmod 0400 "$work/munge.key"
munged --foreground --force --key-file="$work/munge.key" --socket="$work/munge.socket" \
  --pid-file="$work/munged.pid" --log-file="$work/munged.log" --seed-file="$work/munged.seed" 2>"$work/munged.out.log" &
pids+=($!)
wait_for "the munge socket" test -S "$work/munge.socket"

mkdir -p "$work/state" "$work/spool"
cat >"$work/slurm.conf" <<CONF
ClusterName=skyguide-test
SlurmctldHost=$host(127.0.0.1)
SlurmctldPort=16817
SlurmdPort=16818
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
AuthInfo=socket=$work/munge.socket
CredType=cred/munge
StateSaveLocation=$work/state
SlurmdSpoolDir=$work/spool
SlurmctldPidFile=$work/slurmctld.pid
SlurmdPidFile=$work/slurmd.pid
SlurmctldLogFile=$work/slurmctld.log
SlurmdLogFile=$work/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
SchedulerType=sched/backfill
SelectType=select/cons_tres
SelectTypeParameters=CR_CPU
MpiDefault=none
ReturnToService=2
NodeName=$host NodeAddr=127.0.0.1 CPUs=$(nproc) State=UNKNOWN
PartitionName=test Nodes=$host Default=YES MaxTime=INFINITE State=UP
CONF
export SLURM_CONF="$work/slurm.conf"
say "slurmctld and slurmd ($host, $(nproc) CPUs)"
slurmctld -D -i -f "$SLURM_CONF" >"$work/slurmctld.out.log" 2>&1 &
pids+=($!)
slurmd -D -N "$host" -f "$SLURM_CONF" >"$work/slurmd.out.log" 2>&1 &
pids+=($!)
node_idle() { sinfo -h -n "$host" -o %T | grep -qx idle; }
wait_for "the node to be idle" node_idle

queue_empty() { [ -z "$(squeue -h -j "$1" 2>/dev/null)" ]; }
rows_in() { [ -f "$1" ] && echo $(( $(wc -l <"$1") - 1 )) || echo 0; }
