#!/usr/bin/env bash
# The Slurm sample of docs/CAMPAIGNS.md, run for real on a single-node Slurm.
#
#   tests/slurm/run.sh            # needs root, Debian's slurm-wlm and munge
#
# 1. extracts from docs/CAMPAIGNS.md, as printed: the campaign file (the
#    page's first yaml block), `campaign.sbatch` and `submit.sh` (the bash
#    blocks that name themselves on their first lines), so the doc cannot
#    drift from what is tested;
# 2. in a private network namespace (loopback only: no Slurm or munge traffic
#    leaves the machine) starts munged (as user munge, on a socket of its
#    own), slurmctld and slurmd with a slurm.conf written here, all state in
#    a temporary folder;
# 3. runs `bash submit.sh` in a fresh folder, waits for every array task,
#    checks each one COMPLETED with exit code 0:0, then compares every file
#    of `ds/` (bags, metadata, labels, index.csv) byte for byte with a serial
#    `rotor-rig campaign` of the same file;
# 4. stops the daemons by PID, whatever happened.
#
# ROTOR_RIG_CLI=/path/to/rotor-rig tests another build (default: the
# release build in target/, built if missing).
set -euo pipefail
HERE="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
REPO="$(cd "$HERE/../.." && pwd)"
DOC="$REPO/docs/CAMPAIGNS.md"

if [[ "${1:-}" != --inside ]]; then
  for tool in slurmctld slurmd munged sbatch squeue scontrol unshare runuser; do
    command -v "$tool" >/dev/null || {
      echo "slurm test: '$tool' not found; install Debian's slurm-wlm and munge (as .ci/run does)" >&2
      exit 1
    }
  done
  [[ $(id -u) == 0 ]] || { echo "slurm test: needs root (the daemons run as root and munge)" >&2; exit 1; }
  CLI="${ROTOR_RIG_CLI:-$REPO/target/release/rotor-rig}"
  if [[ -z "${ROTOR_RIG_CLI:-}" ]]; then
    (cd "$REPO" && cargo build --release -q -p rotor-rig)
  fi
  exec unshare -n -- "$0" --inside "$CLI"
fi
CLI="$2"
ip link set lo up
# Slurm asks getaddrinfo with AI_ADDRCONFIG, which finds nothing where only
# loopback has an address: a veth pair inside this namespace, with a
# documentation address (192.0.2.0/24, never routed), satisfies it; all
# traffic stays on 127.0.0.1.
ip link add rig-veth0 type veth peer name rig-veth1
ip addr add 192.0.2.1/32 dev rig-veth0
ip link set rig-veth0 up

W="$(mktemp -d /tmp/rotor-rig-slurm.XXXXXX)"
chmod 755 "$W"   # munged (user munge) must reach its folder
pids=()
cleanup() {
  local status=$?
  for pid in "${pids[@]}"; do kill "$pid" 2>/dev/null || true; done
  for pid in "${pids[@]}"; do
    for _ in $(seq 50); do kill -0 "$pid" 2>/dev/null || break; sleep 0.1; done
    kill -9 "$pid" 2>/dev/null || true
  done
  if [[ $status != 0 ]]; then
    echo "slurm test: FAILED; logs:" >&2
    tail -n 20 "$W"/*.log "$W"/munge/*.log "$W"/run/logs/* >&2 2>/dev/null || true
  fi
  rm -rf "$W"
  exit "$status"
}
trap cleanup EXIT

# --- 1. the doc's blocks -------------------------------------------------
# block LANG MARKER: the first ```LANG block whose text contains the line MARKER
# (empty MARKER: the first ```LANG block).
block() {
  awk -v lang="$1" -v marker="$2" '
    $0 == "```" lang { inside = 1; text = ""; found = (marker == ""); next }
    inside && $0 == "```" { if (found) { printf "%s", text; exit } inside = 0; next }
    inside { text = text $0 "\n"; if ($0 == marker) found = 1 }
  ' "$DOC"
}
mkdir -p "$W/run" "$W/serial"
block yaml "" >"$W/run/campaign.yaml"
block bash "# campaign.sbatch: one campaign job per array task" >"$W/run/campaign.sbatch"
block bash "# submit.sh" >"$W/run/submit.sh"
for f in campaign.yaml campaign.sbatch submit.sh; do
  [[ -s "$W/run/$f" ]] || { echo "slurm test: $f not found in $DOC" >&2; exit 1; }
done
cp "$W/run/campaign.yaml" "$W/serial/"

# --- 2. munge and Slurm --------------------------------------------------
# munged wants its key private and its socket's folder open to all.
mkdir -p "$W/munge" "$W/munge-socket" "$W/state" "$W/spool"
cp /etc/munge/munge.key "$W/munge/munge.key" 2>/dev/null ||
  dd if=/dev/urandom of="$W/munge/munge.key" bs=1024 count=1 status=none
chown -R munge:munge "$W/munge" "$W/munge-socket"
chmod 700 "$W/munge"
chmod 755 "$W/munge-socket"
chmod 400 "$W/munge/munge.key"
runuser -u munge -- munged --socket="$W/munge-socket/munge.socket" \
  --key-file="$W/munge/munge.key" --pid-file="$W/munge/munged.pid" \
  --log-file="$W/munge/munged.log" --seed-file="$W/munge/munged.seed"
for _ in $(seq 50); do [[ -s "$W/munge/munged.pid" ]] && break; sleep 0.1; done
pids+=("$(cat "$W/munge/munged.pid")")

# The node is called localhost, whatever the machine's name: inside the
# namespace only loopback resolves.
node_line="$(slurmd -C | head -n 1 | sed 's/^NodeName=[^ ]*/NodeName=localhost/') NodeAddr=127.0.0.1 State=UNKNOWN"
cat >"$W/slurm.conf" <<CONF
ClusterName=rotorrigtest
SlurmctldHost=localhost(127.0.0.1)
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
CredType=cred/munge
AuthInfo=socket=$W/munge-socket/munge.socket
MailProg=/bin/true
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
SelectType=select/cons_tres
SelectTypeParameters=CR_Core_Memory
SchedulerType=sched/backfill
ReturnToService=2
MinJobAge=600
StateSaveLocation=$W/state
SlurmdSpoolDir=$W/spool
SlurmctldPidFile=$W/slurmctld.pid
SlurmdPidFile=$W/slurmd.pid
SlurmctldLogFile=$W/slurmctld.log
SlurmdLogFile=$W/slurmd.log
$node_line
PartitionName=test Nodes=ALL Default=YES MaxTime=INFINITE State=UP
CONF
export SLURM_CONF="$W/slurm.conf"
slurmctld -f "$SLURM_CONF"
for _ in $(seq 50); do [[ -s "$W/slurmctld.pid" ]] && break; sleep 0.1; done
pids+=("$(cat "$W/slurmctld.pid")")
slurmd -f "$SLURM_CONF" -N localhost
for _ in $(seq 50); do [[ -s "$W/slurmd.pid" ]] && break; sleep 0.1; done
pids+=("$(cat "$W/slurmd.pid")")
for _ in $(seq 100); do
  state="$(sinfo -h -o %T 2>/dev/null || true)"
  [[ "$state" == idle* ]] && break
  sleep 0.2
done
[[ "$state" == idle* ]] || { echo "slurm test: the node never became idle (state '$state')" >&2; exit 1; }

# --- 3. the sample, as printed --------------------------------------------
export PATH="$(dirname "$CLI"):$PATH"
cd "$W/run"
out="$(bash submit.sh)"
echo "slurm test: $out"
array_id="$(sed -n 's/^Submitted batch job \([0-9]*\)$/\1/p' <<<"$out")"
[[ -n "$array_id" ]] || { echo "slurm test: sbatch printed no job id" >&2; exit 1; }
expected="$(rotor-rig campaign campaign.yaml --out ds --list | tail -n +2 | wc -l)"

for _ in $(seq 600); do
  [[ -z "$(squeue -h -j "$array_id" 2>/dev/null)" ]] && break
  sleep 0.2
done
[[ -z "$(squeue -h -j "$array_id")" ]] || { echo "slurm test: tasks still queued after 120 s" >&2; exit 1; }

# Every array task: COMPLETED with exit code 0:0 (MinJobAge keeps them listed).
tasks="$(scontrol show job -o "$array_id" | grep -o 'JobState=[A-Z_]* .*ExitCode=[0-9:]*' |
  sed 's/^JobState=\([A-Z_]*\) .*ExitCode=\([0-9:]*\)$/\1 \2/')"
completed="$(grep -c '^COMPLETED 0:0$' <<<"$tasks" || true)"
echo "slurm test: $completed of $expected array tasks COMPLETED 0:0"
[[ "$completed" == "$expected" ]] || { echo "$tasks" >&2; exit 1; }
[[ "$(ls logs | wc -l)" == "$expected" ]] || { echo "slurm test: expected $expected task logs in logs/" >&2; exit 1; }

# --- 4. the same bytes as a serial run -------------------------------------
(cd "$W/serial" && rotor-rig campaign campaign.yaml --out ds >/dev/null)
diff -r "$W/serial/ds" "$W/run/ds" >&2 || { echo "slurm test: the array's dataset differs from a serial run" >&2; exit 1; }
files="$(find "$W/run/ds" -type f | wc -l)"
echo "slurm test: passed: $expected array tasks, $files files byte-identical to a serial run"
