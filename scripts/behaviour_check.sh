#!/usr/bin/env bash
# Behaviour before/after a change (issue 12's check): runs the main job, the refinement and calibration benches and
# a one-fold two-epoch study on a tiny config with a given grasp binary, and compares two such captures' JSON with
# timing fields (ms, ms_*, latency_*, speedup*, seconds, *_s) and version keys (schema, format) left out.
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
  echo "captured $(ls "$OUT" | wc -l) files in $OUT"
elif [ "$cmd" = compare ]; then
  python3 - "$2" "$3" <<'PY'
import json, os, re, sys
a, b = sys.argv[1], sys.argv[2]
skip = re.compile(r"^(ms_|latency_|speedup)|(^ms$)|(^seconds$)|(_s$)|(^schema$)|(^format$)")
def clean(x):
    if isinstance(x, dict): return {k: clean(v) for k, v in x.items() if not skip.search(k)}
    if isinstance(x, list): return [clean(v) for v in x]
    return x
bad = 0
for f in sorted(os.listdir(a)):
    if not f.endswith(".json"): continue
    same = os.path.exists(os.path.join(b, f)) and clean(json.load(open(os.path.join(a, f)))) == clean(json.load(open(os.path.join(b, f))))
    print(("same     " if same else "DIFFERS  ") + f); bad += not same
sys.exit(1 if bad else 0)
PY
fi
