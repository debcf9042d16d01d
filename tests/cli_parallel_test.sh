#!/usr/bin/env bash
# grasp train over two processes on the loopback (a TCP rendezvous): a run killed after its first epoch and resumed
# ends with the same model as an uninterrupted one (the same detections on an image), and a killed process makes
# the other stop within 60 s with an error naming the rank it lost.
#   bash tests/cli_parallel_test.sh GRASP_BINARY
set -uo pipefail
G=$(realpath "$1")
T=$(mktemp -d)
pids=()
KEEP_T=${KEEP_T:-}
trap 'for p in "${pids[@]}"; do kill -9 "$p" 2> /dev/null; done; [ -n "$KEEP_T" ] && echo kept $T || rm -rf "$T"' EXIT
fail() { echo "cli_parallel_test: FAILED: $*"; for f in "$T"/*.log; do echo "--- $f"; tail -5 "$f"; done; exit 1; }
export OMP_NUM_THREADS=1 OMP_WAIT_POLICY=PASSIVE
"$G" synth --out "$T/data" --count 16 --seed 4 > /dev/null 2>&1 || fail "grasp synth"
cat > "$T/cfg.json" <<'JSON'
{"net": {"width": 0.0625, "anchors": 1, "angle_head": "cls", "rem": true, "rem_channels": 64},
 "augment": {"crop_px": 360, "input_px": 128}, "train": {"epochs": 4, "batch": 4, "views_per_sample": 2, "threads": 1}}
JSON
port() { python3 -c 'import socket; s=socket.socket(); s.bind(("127.0.0.1",0)); print(s.getsockname()[1])'; }
train() {  # OUT RANK PORT [extra...]
  local out=$1 rank=$2 p=$3; shift 3
  exec "$G" train --config "${CFG:-$T/cfg.json}" --dataset "$T/data" --val-fraction 0 --out "$out" --world-size 2 --rank "$rank" \
    --rendezvous "127.0.0.1:$p" "$@"
}
# Uninterrupted.
P=$(port)
train "$T/whole" 0 "$P" > "$T/whole0.log" 2>&1 & a=$!
train "$T/whole" 1 "$P" > "$T/whole1.log" 2>&1 & b=$!
pids+=("$a" "$b")
wait "$a" || fail "rank 0 of the uninterrupted run"
wait "$b" || fail "rank 1 of the uninterrupted run"
# Killed (both ranks) once the first epoch's checkpoint is written, then resumed.
P=$(port)
train "$T/cut" 0 "$P" > "$T/cut0.log" 2>&1 & a=$!
train "$T/cut" 1 "$P" > "$T/cut1.log" 2>&1 & b=$!
pids+=("$a" "$b")
for i in $(seq 600); do grep -q "epoch 1/4" "$T/cut0.log" && break; sleep 0.1; done
kill -9 "$a" "$b" 2> /dev/null; wait "$a" "$b" 2> /dev/null
grep -q "epoch 1/4" "$T/cut0.log" || fail "no first epoch before the kill"
grep -q "epoch 4/4" "$T/cut0.log" && fail "the run ended before it was killed: nothing resumed"
P=$(port)
train "$T/cut" 0 "$P" --resume > "$T/resume0.log" 2>&1 & a=$!
train "$T/cut" 1 "$P" --resume > "$T/resume1.log" 2>&1 & b=$!
pids+=("$a" "$b")
wait "$a" || fail "rank 0 of the resumed run"
wait "$b" || fail "rank 1 of the resumed run"
grep -q "epoch 4/4" "$T/resume0.log" || fail "the resumed run did not train its last epoch"
grep -q "epoch 1/4" "$T/resume0.log" && fail "the resumed run started again from the first epoch"
for run in whole cut; do
  "$G" detect --model "$T/$run/best.pt" --rgb "$T/data/pcd5000r.png" --depth "$T/data/pcd5000d.tiff" \
    --out "$T/$run.json" > /dev/null 2>&1 || fail "detect with $run's model"
done
python3 - "$T/whole.json" "$T/cut.json" <<'PY' || fail "the resumed run's model differs from the uninterrupted one's"
import json, sys
a, b = (json.load(open(p)) for p in sys.argv[1:3])
ra = a["images"][0]["grasps"]
rb = b["images"][0]["grasps"]
assert ra == rb, (ra[:2], rb[:2])
print("cli_parallel_test: resumed = uninterrupted (%d detections equal)" % len(ra))
PY
# A killed process: the other stops within 60 s, naming the rank it lost (a longer run, so that it is killed
# mid-training).
sed 's/"epochs": 4/"epochs": 40/' "$T/cfg.json" > "$T/long.json"
P=$(port)
CFG="$T/long.json" train "$T/lost" 0 "$P" > "$T/lost0.log" 2>&1 & a=$!
CFG="$T/long.json" train "$T/lost" 1 "$P" > "$T/lost1.log" 2>&1 & b=$!
pids+=("$a" "$b")
for i in $(seq 600); do grep -q "epoch 1/40" "$T/lost0.log" && break; sleep 0.1; done
grep -q "epoch 1/40" "$T/lost0.log" || fail "the long run did not train an epoch"
kill -9 "$b"
wait "$b" 2> /dev/null
t0=$SECONDS
wait "$a"; rc=$?
[ $rc -ne 0 ] || fail "rank 0 ended well after rank 1 was killed"
[ $((SECONDS - t0)) -le 60 ] || fail "rank 0 took $((SECONDS - t0)) s to stop"
grep -q "rank 0 of 2: lost contact with rank 1" "$T/lost0.log" || fail "rank 0's error does not name rank 1: $(tail -2 "$T/lost0.log")"
echo "cli_parallel_test: rank 0 stopped $((SECONDS - t0)) s after rank 1 was killed: $(grep -o 'rank 0 of 2: lost contact with rank 1' "$T/lost0.log")"
echo "cli_parallel_test: passed"
