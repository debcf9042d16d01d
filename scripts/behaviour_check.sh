#!/usr/bin/env bash
# Behaviour before/after a change (issues 12 and 23): runs the main job, the refinement and calibration benches, a
# one-fold two-epoch study on a tiny config, bench real on ../shared/data/rgbd_real, detect and refine --camera on a
# GraspNet and a GQ-CNN frame, a calibration import of a real recording and its solve, and a calibration session
# and an execution on the simulated arm, with a given grasp binary; then compares two such captures: the JSON with
# timing fields (ms, ms_*, latency_*, speedup*, seconds, *_s) and version keys (schema, format) left out, the
# printed text with times, peak memory and temporary folders blanked out.
#   bash scripts/behaviour_check.sh capture GRASP_BINARY OUT_DIR
#   bash scripts/behaviour_check.sh compare DIR_A DIR_B
set -euo pipefail
cmd=${1:?capture or compare}
if [ "$cmd" = capture ]; then
  G=$(realpath "$2"); OUT=$(realpath -m "$3"); mkdir -p "$OUT"; T=$(mktemp -d); trap 'rm -rf "$T"' EXIT
  export OMP_NUM_THREADS=2 OMP_WAIT_POLICY=PASSIVE
  (cd "$T" && "$G" demo --out demo > "$OUT/demo.txt" 2>&1)
  for f in predictions refined targets eval eval_refined; do cp "$T/demo/$f.json" "$OUT/demo_$f.json"; done
  "$G" bench refine --scenes 20 --out "$OUT/bench_refine.json" > /dev/null 2>&1
  "$G" bench calibrate --trials 5 --json > "$OUT/bench_calibrate.json" 2> /dev/null
  "$G" synth --out "$T/tiny" --count 10 --seed 5 > /dev/null 2>&1
  cat > "$T/tiny.json" <<'JSON'
{"net": {"width": 0.0625, "anchors": 1, "angle_head": "cls", "rem": true, "rem_channels": 64},
 "augment": {"crop_px": 360, "input_px": 128}, "train": {"epochs": 2, "batch": 4, "views_per_sample": 1, "threads": 2}}
JSON
  "$G" study --config "$T/tiny.json" --dataset "$T/tiny" --kind image --k 5 --fold 0 --out "$T/study" > /dev/null 2>&1
  cp "$T/study/fold_0/test_predictions.json" "$OUT/study_test_predictions.json"
  cp "$T/study/split.json" "$OUT/study_split.json"
  # The paths the second redesign step moves (issue 23, item 8): real frames through bench real and through
  # detect/refine --camera, a calibration import of a real recording, a calibration session and an execution on the
  # simulated arm. Skipped (said so) where ../shared/data is absent.
  D=${GRASP_SHARED_DATA:-$(dirname "$0")/../../shared/data}
  if [ -d "$D/rgbd_real" ]; then
    D=$(realpath "$D")
    "$G" bench real --dataset "$D/rgbd_real" --trials 2 --top-k 3 --out "$OUT/bench_real.json" > /dev/null 2>&1
    Gn="$D/rgbd_real/graspnet_baseline"
    Gq="$D/rgbd_real/gqcnn_primesense/single_object"
    for f in graspnet:"$Gn/color.png":"$Gn/depth.png":"$Gn/intrinsics.json" \
             gqcnn:"$Gq/color_0.png":"$Gq/depth_0.npy":"$D/rgbd_real/gqcnn_primesense/intrinsics.json"; do
      IFS=: read -r name rgb depth cam <<< "$f"
      "$G" detect --rgb "$rgb" --depth "$depth" --camera "$cam" --out "$OUT/camera_${name}_detect.json" \
        > "$OUT/camera_${name}_detect.txt" 2>&1
      "$G" refine --in "$OUT/camera_${name}_detect.json" --depth "$depth" --camera "$cam" \
        --out "$OUT/camera_${name}_refined.json" > "$OUT/camera_${name}_refine.txt" 2>&1
    done
    K="$D/handeye/koide_st_handeye_graph/calibration_data"
    "$G" calibrate import --format koide --dir "$K/calib_b" --camera "$K/camera_info.yaml" \
      --marker '{"kind": "chessboard", "cols": 9, "rows": 11, "square_m": 0.0202}' --out "$T/koide.json" > /dev/null 2>&1
    "$G" calibrate --recording "$T/koide.json" --out "$OUT/calibrate_koide.json" > /dev/null 2>&1
    cp "$T/koide.json" "$OUT/import_koide.json"
  else
    echo "behaviour_check: no shared data at $D: bench real, --camera and the import not captured" >&2
  fi
  "$G" sim-arm --link "$T/dobot.pty" --time-scale 20 > "$T/sim.log" 2>&1 &
  SIM=$!
  trap 'kill $SIM 2>/dev/null; wait 2>/dev/null; rm -rf "$T"' EXIT
  for _ in $(seq 200); do grep -q "simulated Dobot" "$T/sim.log" && break; sleep 0.05; done
  "$G" calibrate session --port "$T/dobot.pty" --capture sim --seed 4 --marker-z-m 0.02 --poses 8 --out "$T/session" \
    > /dev/null 2>&1
  cp "$T/session/solve.json" "$OUT/session_solve.json"
  cp "$T/session/recording.json" "$OUT/session_recording.json"
  "$G" execute --targets "$T/demo/targets.json" --port "$T/dobot.pty" > "$OUT/execute.txt" 2>&1
  kill $SIM 2>/dev/null; wait 2>/dev/null || true
  echo "captured $(ls "$OUT" | wc -l) files in $OUT"
elif [ "$cmd" = compare ]; then
  python3 - "$2" "$3" <<'PY'
import json, os, re, sys
a, b = os.path.realpath(sys.argv[1]), os.path.realpath(sys.argv[2])
skip = re.compile(r"^(ms_|latency_|speedup)|(^ms$)|(^seconds$)|(_s$)|(^schema$)|(^format$)")
def clean(x):
    if isinstance(x, dict): return {k: clean(v) for k, v in x.items() if not skip.search(k)}
    if isinstance(x, list): return [clean(v) for v in x]
    return x
bad = 0
for f in sorted(os.listdir(a)):
    pa, pb = os.path.join(a, f), os.path.join(b, f)
    if f.endswith(".json"):
        same = os.path.exists(pb) and clean(json.load(open(pa))) == clean(json.load(open(pb)))
    elif f.endswith(".txt"):
        # Printed text, with times, peak memory, temporary folders and the capture's own paths blanked out.
        def t(p):
            x = open(p).read().replace(a, "<dir>").replace(b, "<dir>")
            x = re.sub(r"/tmp/tmp\.\w+", "<tmp>", x)
            x = re.sub(r"peak resident memory \d+ MB", "peak resident memory <m>", x)
            return re.sub(r"[0-9.]+ ?(ms|s)\b", "<t>", x)
        same = os.path.exists(pb) and t(pa) == t(pb)
    else:
        continue
    print(("same     " if same else "DIFFERS  ") + f); bad += not same
sys.exit(1 if bad else 0)
PY
fi
