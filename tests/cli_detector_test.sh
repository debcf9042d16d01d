#!/usr/bin/env bash
# End-to-end tests of the detector's commands on a tiny configuration: grasp train (resume, run folder),
# grasp detect --model (whole frame, candidates, overlay, memory), grasp study (folds one by one, report),
# grasp study-report. Usage: cli_detector_test.sh PATH/TO/grasp [SOURCE_DIR]
set -euo pipefail
GRASP=$1
SRC=${2:-}
T=$(mktemp -d)
trap 'rm -rf "$T"' EXIT
pass=0; fail=0
ok() { echo "ok: $1"; pass=$((pass + 1)); }
bad() { echo "FAIL: $1"; fail=$((fail + 1)); }
export OMP_NUM_THREADS=2

"$GRASP" synth --out "$T/scenes" --count 6 --seed 3 > /dev/null
cat > "$T/tiny.json" <<'JSON'
{"net": {"width": 0.125, "rem": true, "rem_channels": 64},
 "augment": {"input_px": 96},
 "train": {"epochs": 2, "batch": 4, "views_per_sample": 1, "warmup_epochs": 0}}
JSON

# 1. Training writes its run folder; a second call without --resume is refused, with it there is nothing to redo.
"$GRASP" train --config "$T/tiny.json" --dataset "$T/scenes" --out "$T/run" > "$T/train.txt" 2>&1 \
  && for f in config.json last.pt best.pt log.csv val_accuracy.png val_ids.json; do [ -s "$T/run/$f" ] || exit 1; done \
  && [ "$(wc -l < "$T/run/log.csv")" -eq 3 ] && ok "grasp train writes its run folder" || { bad "grasp train"; cat "$T/train.txt"; }
"$GRASP" train --config "$T/tiny.json" --dataset "$T/scenes" --out "$T/run" > "$T/again.txt" 2>&1 \
  && bad "train over an existing run without --resume" \
  || { grep -q "resume" "$T/again.txt" && ok "existing run refused without --resume"; }
"$GRASP" train --config "$T/tiny.json" --dataset "$T/scenes" --out "$T/run" --resume > /dev/null 2>&1 \
  && ok "resume of a finished run" || bad "resume of a finished run"
# A damaged checkpoint (one byte changed in the middle, or cut short) is refused with exit 2, the file named.
cp -r "$T/run" "$T/damaged"
python3 - "$T/damaged/last.pt" <<'PY'
import sys
b = bytearray(open(sys.argv[1], "rb").read()); b[len(b) // 2] ^= 0x10; open(sys.argv[1], "wb").write(b)
PY
for kind in changed cut; do
  [ $kind = cut ] && head -c 5000 "$T/run/last.pt" > "$T/damaged/last.pt"
  set +e
  "$GRASP" train --config "$T/tiny.json" --dataset "$T/scenes" --out "$T/damaged" --resume > "$T/damaged.txt" 2>&1
  rc=$?
  set -e
  [ $rc -eq 2 ] && grep -q "$T/damaged/last.pt: " "$T/damaged.txt" && ok "a $kind checkpoint: exit 2, the file named" \
    || { bad "a $kind checkpoint (rc $rc)"; cat "$T/damaged.txt"; }
done

# 2. Detection with the model: every image gets at least one grasp, in the frame, marked candidate or not.
"$GRASP" detect --model "$T/run/best.pt" --dataset "$T/scenes" --out "$T/pred.json" --overlay-dir "$T/ov" > "$T/det.txt" 2>&1 \
  && python3 - "$T/pred.json" <<'PY' && [ -s "$T/ov/pcd5000_overlay.png" ] && ok "grasp detect --model" || { bad "grasp detect --model"; cat "$T/det.txt"; }
import json, sys
p = json.load(open(sys.argv[1]))
assert len(p["images"]) == 6
for im in p["images"]:
    assert im["grasps"], im["id"]
    for g in im["grasps"]:
        assert 0 <= g["x"] < 640 and 0 <= g["y"] < 480 and "candidate" in g, g
    assert len(im["grasps"]) <= 20  # --keep's default: the chain of every detecting verb (detect_frame.h)
PY
peak=$(sed -n 's/^peak resident memory \([0-9]*\) MB$/\1/p' "$T/det.txt")
if [ -n "${GRASP_SANITIZED:-}" ]; then
  # ASan's shadow memory and quarantine add hundreds of MB (695 MB measured): the bar is the Release build's.
  [ -n "$peak" ] && ok "grasp detect peak memory $peak MB printed (the 500 MB bar is not checked under the sanitizers)" \
    || bad "grasp detect memory '$peak'"
else
  [ -n "$peak" ] && [ "$peak" -le 500 ] && ok "grasp detect peak memory $peak MB <= 500" || bad "grasp detect memory '$peak'"
fi
printf 'junk' > "$T/junk.pt"
"$GRASP" detect --model "$T/junk.pt" --dataset "$T/scenes" --out "$T/none.json" > "$T/junk.txt" 2>&1 \
  && bad "corrupted model accepted" \
  || { grep -q "junk.pt" "$T/junk.txt" && [ ! -e "$T/none.json" ] && ok "corrupted model: clear error, nothing written"; }

# 3. A two-fold study run fold by fold: the report appears once both folds are in.
"$GRASP" study --config "$T/tiny.json" --dataset "$T/scenes" --k 2 --val-fraction 0.25 --fold 1 --out "$T/study" > "$T/s1.txt" 2>&1 \
  && grep -q "report waits" "$T/s1.txt" && [ ! -e "$T/study/report.md" ] && ok "study: one fold, report waits" \
  || { bad "study fold 1"; cat "$T/s1.txt"; }
"$GRASP" study --config "$T/tiny.json" --dataset "$T/scenes" --k 2 --val-fraction 0.25 --out "$T/study" > "$T/s2.txt" 2>&1 \
  && grep -q "fold 1: done already" "$T/s2.txt" && [ -s "$T/study/report.md" ] && [ -s "$T/study/val_accuracy.png" ] \
  && python3 - "$T/study/report.json" <<'PY' && ok "study: report over both folds" || { bad "study report"; cat "$T/s2.txt"; }
import json, sys
r = json.load(open(sys.argv[1]))
assert r.get("format", r.get("schema")) == "grasp-eval/1" and len(r["folds"]) == 2 and sum(f["n"] for f in r["folds"]) == 6, r
assert r["split"]["kind"] == "image" and len(r["best_epochs"]) == 2
PY
"$GRASP" study --config "$T/tiny.json" --dataset "$T/scenes" --k 2 --seed 9 --out "$T/study" > "$T/s3.txt" 2>&1 \
  && bad "study folder reused with another split" || { grep -q "different split" "$T/s3.txt" && ok "study refuses another split in its folder"; }
"$GRASP" study-report --study "$T/study" --study "$T/study" --out "$T/table.md" --plot "$T/fig5.png" > /dev/null 2>&1 \
  && [ "$(grep -c '^| cls + REM' "$T/table.md")" -eq 2 ] && [ -s "$T/fig5.png" ] && ok "study-report" || bad "study-report"

echo "$pass passed, $fail failed"
[ "$fail" -eq 0 ]
