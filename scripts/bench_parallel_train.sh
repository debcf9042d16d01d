#!/usr/bin/env bash
# Data-parallel training's speed on this machine (issue 24): one epoch of the shipped network (width 0.25, REM,
# 320 px inputs, batch 8) on synthetic scenes, trained by one process with two threads and by two processes of one
# thread each (grasp train --world-size 2, a loopback rendezvous), interleaved, N repeats; prints JSON with each
# run's epoch time (the run's log.csv) and wall time, and the median ratio two-processes / one-process.
# With --local-batch-norm the two processes run so (BatchNorm over each one's images).
#   bash scripts/bench_parallel_train.sh [--runs N] [--scenes S] [--local-batch-norm] [GRASP]
set -euo pipefail
cd "$(dirname "$0")/.."
runs=3 scenes=48
[ "${1:-}" = "--runs" ] && { runs=$2; shift 2; }
[ "${1:-}" = "--scenes" ] && { scenes=$2; shift 2; }
local_bn=()
[ "${1:-}" = "--local-batch-norm" ] && { local_bn=(--local-batch-norm); shift; }
G=$(realpath "${1:-build/apps/grasp}")
T=$(mktemp -d)
trap 'rm -rf "$T"' EXIT
export OMP_WAIT_POLICY=PASSIVE
"$G" synth --out "$T/data" --count "$scenes" --seed 9 > /dev/null 2>&1
for threads in 1 2; do
  cat > "$T/cfg$threads.json" <<JSON
{"net": {"width": 0.25, "anchors": 1, "angle_head": "cls", "rem": true, "rem_channels": 128},
 "augment": {"crop_px": 360, "input_px": 320},
 "train": {"epochs": 1, "batch": 8, "views_per_sample": 1, "warmup_epochs": 0, "threads": $threads}}
JSON
done
epoch_s() { python3 -c 'import csv,sys; r=list(csv.DictReader(open(sys.argv[1]))); print(r[-1]["seconds"])' "$1/log.csv"; }
one=() two=() one_wall=() two_wall=()
for ((r = 0; r < runs; ++r)); do
  t0=$EPOCHREALTIME
  OMP_NUM_THREADS=2 "$G" train --config "$T/cfg2.json" --dataset "$T/data" --val-fraction 0 --out "$T/one$r" \
    > "$T/one$r.log" 2>&1 || { cat "$T/one$r.log" >&2; exit 1; }
  one_wall+=("$(python3 -c "print(round($EPOCHREALTIME - $t0, 2))")")
  one+=("$(epoch_s "$T/one$r")")
  p=$(python3 -c 'import socket; s=socket.socket(); s.bind(("127.0.0.1",0)); print(s.getsockname()[1])')
  t0=$EPOCHREALTIME
  for rank in 0 1; do
    OMP_NUM_THREADS=1 "$G" train --config "$T/cfg1.json" --dataset "$T/data" --val-fraction 0 --out "$T/two$r" \
      --world-size 2 --rank $rank --rendezvous "127.0.0.1:$p" "${local_bn[@]}" > "$T/two$r.$rank.log" 2>&1 &
  done
  wait || { cat "$T"/two$r.*.log >&2; exit 1; }
  two_wall+=("$(python3 -c "print(round($EPOCHREALTIME - $t0, 2))")")
  two+=("$(epoch_s "$T/two$r")")
done
python3 - "$scenes" "${one[*]}" "${two[*]}" "${one_wall[*]}" "${two_wall[*]}" <<'PY'
import json, statistics, sys
n = int(sys.argv[1])
one, two, ow, tw = ([float(x) for x in a.split()] for a in sys.argv[2:6])
print(json.dumps({
    "images_per_epoch": n, "batch": 8, "network": "width 0.25, REM 128, 320 px",
    "one_process_two_threads_epoch_s": one, "two_processes_one_thread_epoch_s": two,
    "one_process_wall_s": ow, "two_processes_wall_s": tw,
    "ratio_epoch_median": round(statistics.median(t / o for t, o in zip(two, one)), 3),
    "ratio_wall_median": round(statistics.median(t / o for t, o in zip(tw, ow)), 3)}, indent=1))
PY
