#!/usr/bin/env bash
# A real single-node Slurm cluster (Debian's munge, slurmctld, slurmd, slurm-client) in a temporary folder,
# loopback only, for the length of this test: a tiny study (two folds, one epoch, ten synthetic images, one thread
# per fold) submitted by `grasp study --slurm DIR --submit` as a job array and its dependent merge; the merged
# report must equal the one `grasp study` writes in one process with the same seeds and threads (timing fields
# left out). The daemons are stopped at the end whatever happens. Without them installed the test is skipped
# (exit 77) saying why; with CI=true that is a failure.
#   bash tests/slurm_test.sh GRASP_BINARY
set -uo pipefail
G=$(realpath "$1")
for tool in munged slurmctld slurmd sbatch squeue scontrol; do
  if ! command -v "$tool" > /dev/null; then
    echo "slurm_test: $tool not installed (Debian: munge slurmctld slurmd slurm-client): skipped"
    [ "${CI:-}" = true ] && exit 1
    exit 77
  fi
done
T=$(mktemp -d /tmp/grasp_slurm.XXXXXX)
chmod 755 "$T"
export SLURM_CONF="$T/slurm.conf"
stop() {
  scontrol shutdown > /dev/null 2>&1
  for f in slurmctld slurmd; do [ -f "$T/$f.pid" ] && kill "$(cat "$T/$f.pid")" 2> /dev/null; done
  munged --stop --socket="$T/run/sock" > /dev/null 2>&1
  sleep 1
  for f in slurmctld slurmd munge/munged; do [ -f "$T/$f.pid" ] && kill -9 "$(cat "$T/$f.pid")" 2> /dev/null; done
  [ -n "${GRASP_SLURM_KEEP:-}" ] && echo "kept $T" || rm -rf "$T"
}
trap stop EXIT
fail() {
  echo "slurm_test: FAILED: $*"
  for f in "$T"/log/*.log "$T"/cluster/slurm/*.log; do [ -f "$f" ] && { echo "--- $f"; tail -20 "$f"; }; done
  exit 1
}

# munge: its own key, socket and files under $T (as root it needs --force).
mkdir -p "$T/munge" "$T/run" "$T/state" "$T/spool" "$T/log"
chmod 700 "$T/munge"
dd if=/dev/urandom of="$T/munge/munge.key" bs=1024 count=1 status=none && chmod 600 "$T/munge/munge.key"
munged --force --socket="$T/run/sock" --key-file="$T/munge/munge.key" --log-file="$T/log/munged.log" \
  --pid-file="$T/munge/munged.pid" --seed-file="$T/munge/seed" || fail "munged did not start"

# Two free loopback ports for the controller and the node.
read -r P1 P2 < <(python3 -c 'import socket
s=[socket.socket() for _ in range(2)]
[x.bind(("127.0.0.1",0)) for x in s]
print(*[x.getsockname()[1] for x in s])')
H=$(hostname -s)
CPUS=$(nproc)
MEM=$(($(awk '/MemTotal/ {print $2}' /proc/meminfo) / 1024 / 2))
cat > "$SLURM_CONF" <<CONF
ClusterName=grasptest
SlurmctldHost=$H(127.0.0.1)
SlurmctldPort=$P1
SlurmdPort=$P2
AuthType=auth/munge
AuthInfo=socket=$T/run/sock
CredType=cred/munge
SlurmUser=$(id -un)
SlurmdUser=root
StateSaveLocation=$T/state
SlurmdSpoolDir=$T/spool
SlurmctldPidFile=$T/slurmctld.pid
SlurmdPidFile=$T/slurmd.pid
SlurmctldLogFile=$T/log/slurmctld.log
SlurmdLogFile=$T/log/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
SelectType=select/cons_tres
SelectTypeParameters=CR_Core_Memory
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
MpiDefault=none
ReturnToService=2
NodeName=$H NodeAddr=127.0.0.1 CPUs=$CPUS RealMemory=$MEM State=UNKNOWN
PartitionName=test Nodes=$H Default=YES MaxTime=INFINITE State=UP
CONF
if [ "$(id -u)" != 0 ]; then
  echo "slurm_test: slurmd runs as root (it starts jobs as their users): not root here: skipped"
  [ "${CI:-}" = true ] && exit 1
  exit 77
fi
slurmctld -f "$SLURM_CONF" || fail "slurmctld did not start"
slurmd -f "$SLURM_CONF" || fail "slurmd did not start"
for i in $(seq 30); do
  sinfo -h -o %t 2> /dev/null | grep -q idle && break
  sleep 1
done
sinfo -h -o %t | grep -q idle || fail "the node did not come up ($(sinfo -h 2>&1))"

# The tiny study: ten synthetic scenes, one epoch, two folds.
"$G" synth --out "$T/tiny" --count 10 --seed 5 > /dev/null 2>&1 || fail "grasp synth"
cat > "$T/tiny.json" <<'JSON'
{"net": {"width": 0.0625, "anchors": 1, "angle_head": "cls", "rem": true, "rem_channels": 64},
 "augment": {"crop_px": 360, "input_px": 128}, "train": {"epochs": 1, "batch": 4, "views_per_sample": 1, "threads": 1}}
JSON
study=(study --config "$T/tiny.json" --dataset "$T/tiny" --kind image --k 2 --seed 3)
slurm=(--out "$T/cluster" --slurm --cpus-per-task 1 --mem-mb 1000 --time 10)
# Laid out only: the merge refuses to report while folds are missing, naming each (exit 1).
"$G" "${study[@]}" "${slurm[@]}" > "$T/layout.txt" 2>&1 || fail "grasp study --slurm: $(cat "$T/layout.txt")"
"$G" "${study[@]}" --out "$T/cluster" --merge > "$T/early.txt" 2>&1 && fail "the merge reported with no fold in"
grep -q "fold 0: not started" "$T/early.txt" && grep -q "fold 1: not started" "$T/early.txt" ||
  fail "the early merge does not name the missing folds: $(cat "$T/early.txt")"
[ -f "$T/cluster/report.json" ] && fail "the early merge wrote a report"
wait_jobs() {
  for i in $(seq 150); do
    [ -z "$(squeue -h -o %i 2> /dev/null)" ] && return 0
    sleep 1
  done
  fail "jobs still queued after 150 s: $(squeue -h)"
}
"$G" "${study[@]}" "${slurm[@]}" --submit > "$T/submit.txt" 2>&1 || fail "grasp study --slurm --submit: $(cat "$T/submit.txt")"
cat "$T/submit.txt"
wait_jobs
[ -f "$T/cluster/report.json" ] || fail "no merged report.json"
grep -q "report.md" "$T/cluster/slurm/merge.log" || fail "the merge's log says nothing of the report"
# A fold re-runs alone (its folder removed), and the merge joins it again into the same report.
cp "$T/cluster/report.json" "$T/first_report.json"
rm -rf "$T/cluster/fold_1" "$T/cluster/report.json"
(cd "$T/cluster" && sbatch --parsable --array=1 folds.sbatch > /dev/null) || fail "sbatch --array=1"
wait_jobs
"$G" "${study[@]}" --out "$T/cluster" --merge > "$T/merge2.txt" 2>&1 || fail "merge after the re-run: $(cat "$T/merge2.txt")"
cmp -s "$T/cluster/report.json" "$T/first_report.json" || fail "the report after re-running fold 1 differs"
# The same study in one process, one thread, for comparison.
"$G" "${study[@]}" --threads 1 --out "$T/single" > "$T/single.txt" 2>&1 || fail "single-process study: $(cat "$T/single.txt")"
for k in 0 1; do
  cmp -s "$T/cluster/fold_$k/test_predictions.json" "$T/single/fold_$k/test_predictions.json" ||
    fail "fold $k's test predictions differ between the cluster and one process"
done
python3 - "$T/cluster/report.json" "$T/single/report.json" <<'PY' || fail "merged report differs from the single-process one"
import json, sys
def strip(v):
    if isinstance(v, dict):
        return {k: strip(x) for k, x in v.items() if not (k in ("ms", "seconds") or k.endswith("_s") or k.startswith("ms_"))}
    if isinstance(v, list):
        return [strip(x) for x in v]
    return v
a, b = (strip(json.load(open(p))) for p in sys.argv[1:3])
if a != b:
    for k in sorted(set(a) | set(b)):
        if a.get(k) != b.get(k): print("differs:", k, str(a.get(k))[:200], "|", str(b.get(k))[:200])
    sys.exit(1)
print("slurm_test: merged report equals the single-process one (%d keys)" % len(a))
PY
echo "slurm_test: passed"
