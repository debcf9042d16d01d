#!/usr/bin/env bash
# End-to-end tests of the grasp command. Usage: cli_test.sh PATH/TO/grasp
# Needs the shared data (GRASP_SHARED_DATA, else ../shared/data beside the sources) for the scorer agreement.
set -euo pipefail
GRASP=$1
SRC=${2:-}
DATA=${GRASP_SHARED_DATA:-$2/../shared/data}
TOOLS=$DATA/../tools
T=$(mktemp -d)
trap 'rm -rf "$T"' EXIT
pass=0; fail=0
ok() { echo "ok: $1"; pass=$((pass + 1)); }
# Whether this binary was built without the network (its train command says so). Not a pipe into grep -q: under
# pipefail the command's own exit status 2 would make the test false.
NO_NET=0
"$GRASP" train > "$T/net_probe.txt" 2>&1 || true
grep -q "GRASP_WITH_TORCH=OFF" "$T/net_probe.txt" && NO_NET=1
bad() { echo "FAIL: $1"; fail=$((fail + 1)); }

# 1. grasp eval agrees exactly with the independent scorer (pins the angle and width convention).
if [ -d "$DATA/cornell/01" ] && [ -f "$TOOLS/score.py" ]; then
  for rot in 0 15 45 90; do
    python3 "$TOOLS/gt_predictions.py" "$DATA/cornell/01" --rotate "$rot" > "$T/gt$rot.json"
    python3 "$TOOLS/score.py" "$DATA/cornell/01" "$T/gt$rot.json" > "$T/ref$rot.json"
    "$GRASP" eval --dataset "$DATA/cornell/01" --predictions "$T/gt$rot.json" --json "$T/ours$rot.json" > /dev/null 2>&1
    if python3 - "$T/ref$rot.json" "$T/ours$rot.json" <<'PY'
import json, sys
ref = json.load(open(sys.argv[1])); ours = json.load(open(sys.argv[2]))
f = ours["folds"][0]
assert ref["n"] == f["n"], (ref["n"], f["n"])
assert ref["missing"] == f["missing"]
for k, v in ref["acc"].items():
    assert abs(v - f["accuracy"][k]) == 0.0, (k, v, f["accuracy"][k])
print(sys.argv[1], ref["acc"], "==", {k: f["accuracy"][k] for k in ref["acc"]})
PY
    then ok "eval agrees with score.py at rotation $rot"; else bad "eval disagrees with score.py at rotation $rot"; fi
  done
  # Our own gt command writes the same rectangles (up to float printing) and scores 100 %.
  "$GRASP" gt --dataset "$DATA/cornell/01" --out "$T/own_gt.json" > /dev/null 2>&1
  python3 "$TOOLS/score.py" "$DATA/cornell/01" "$T/own_gt.json" | grep -q '"0.25": 1.0, "0.30": 1.0, "0.35": 1.0' \
    && ok "score.py gives 100 % to grasp gt" || bad "score.py does not give 100 % to grasp gt"
else
  if [ -n "${CI:-}" ]; then bad "shared data or tools missing in CI ($DATA)"; else echo "skip: shared data not found"; fi
fi

# 2. Folds run one by one and merged equal the whole study.
"$GRASP" synth --out "$T/scenes" --count 12 --seed 3 > /dev/null
"$GRASP" gt --dataset "$T/scenes" --rotate 20 --out "$T/p.json" > /dev/null 2>&1
"$GRASP" split --dataset "$T/scenes" --split image --folds 3 --seed 0 --out "$T/split.json" > /dev/null 2>&1
"$GRASP" eval --dataset "$T/scenes" --predictions "$T/p.json" --split-file "$T/split.json" --json "$T/whole.json" > /dev/null 2>&1
for k in 0 1 2; do
  "$GRASP" eval --dataset "$T/scenes" --predictions "$T/p.json" --split-file "$T/split.json" --fold $k \
    --json "$T/fold$k.json" > /dev/null 2>&1
done
"$GRASP" eval --merge "$T/fold2.json" "$T/fold0.json" "$T/fold1.json" --json "$T/merged.json" > "$T/merged.txt" 2>&1
if cmp -s "$T/whole.json" "$T/merged.json"; then ok "merged per-fold reports equal the whole study"; else bad "merge differs"; diff "$T/whole.json" "$T/merged.json" || true; fi
grep -q "mean ± std" "$T/merged.txt" && ok "merge prints the table" || bad "merge printed no table"

# 3. Bad input: clean errors naming the file, non-zero exit, nothing half-written.
printf '{"images": [{"id": "pcd5000", "grasps": [{"x": 1,' > "$T/trunc.json"
if "$GRASP" eval --dataset "$T/scenes" --predictions "$T/trunc.json" --json "$T/never.json" 2> "$T/err.txt"; then
  bad "truncated predictions accepted"
else
  grep -q "trunc.json" "$T/err.txt" && [ ! -e "$T/never.json" ] && ok "truncated predictions: error names the file" \
    || bad "truncated predictions: unclear error"
fi
if "$GRASP" eval --dataset "$T/no_such_dir" --predictions "$T/p.json" 2> "$T/err.txt"; then bad "missing dataset accepted"
else grep -q "no_such_dir" "$T/err.txt" && ok "missing dataset: error names the folder" || bad "missing dataset: unclear error"; fi
if "$GRASP" detect --rgb "$T/scenes/pcd5000r.png" --depth "$T/trunc.json" --out "$T/d.json" 2> "$T/err.txt"; then
  bad "bad depth accepted"
else grep -q "trunc.json" "$T/err.txt" && ok "bad depth: error names the file" || bad "bad depth: unclear error"; fi

# 4. Detection on one frame writes predictions and an overlay.
"$GRASP" detect --rgb "$T/scenes/pcd5000r.png" --depth "$T/scenes/pcd5000d.tiff" --out "$T/one.json" \
  --overlay "$T/one.png" > /dev/null
python3 -c "import json,sys; p=json.load(open('$T/one.json')); assert p['images'][0]['id']=='pcd5000' and p['images'][0]['grasps']" \
  && [ -s "$T/one.png" ] && ok "detect on one frame" || bad "detect on one frame"

# 5. Refinement of one frame writes 3-D grasps; the bench prints its JSON keys.
"$GRASP" gt --dataset "$T/scenes" --out "$T/gt_all.json" > /dev/null 2>&1
python3 - "$T/gt_all.json" "$T/gt_one.json" <<'PY'
import json, sys
p = json.load(open(sys.argv[1]))
json.dump({"images": [im for im in p["images"] if im["id"] == "pcd5001"]}, open(sys.argv[2], "w"))
PY
if "$GRASP" refine --rgb "$T/scenes/pcd5001r.png" --depth "$T/scenes/pcd5001d.tiff" --intrinsics "$T/scenes/intrinsics.json" \
    --in "$T/gt_one.json" --out "$T/refined.json" --overlay "$T/refined.png" > "$T/refine.txt" 2>&1 \
  && python3 - "$T/refined.json" <<'PY'
import json, sys
g = json.load(open(sys.argv[1]))["images"][0]["grasps"]
assert g, "no grasp"
for x in g:
    d = x["grasp3d"]
    for k in ("center_m", "contacts_m", "closing_axis", "approach", "opening_mm", "quality", "force_closure"):
        assert k in d, k
    assert len(d["contacts_m"]) == 2 and abs(sum(v * v for v in d["approach"]) - 1) < 1e-9
# labelled grasps of graspable objects on exact synthetic scenes: most pass
assert sum(x["grasp3d"]["force_closure"] for x in g) >= 0.8 * len(g), [x["grasp3d"]["force_closure"] for x in g]
PY
then ok "refine writes 3-D grasps in force closure"; else bad "refine"; cat "$T/refine.txt"; fi
"$GRASP" bench refine --scenes 2 > "$T/bench.json" 2> /dev/null && python3 - "$T/bench.json" <<'PY' && ok "bench refine JSON" || bad "bench refine JSON"
import json, sys
j = json.load(open(sys.argv[1]))
for m in ("refiner", "baseline"):
    for k in ("center_err_px_median", "angle_err_deg_median", "width_err_mm_median", "force_closure_before",
              "force_closure_after", "ms_per_candidate_median", "ms_per_image_median"):
        assert k in j[m], (m, k)
PY

# 6. The main job runs with no arguments.
(cd "$T" && "$GRASP" demo > demo.txt 2>&1) && [ -s "$T/grasp_demo/eval.json" ] && [ -s "$T/grasp_demo/overlays/pcd5000_overlay.png" ] \
  && [ -s "$T/grasp_demo/refined.json" ] && [ -s "$T/grasp_demo/targets.json" ] && grep -q "\[4/6\] plan" "$T/demo.txt" \
  && ok "grasp demo" || { bad "grasp demo"; cat "$T/demo.txt"; }
python3 - "$T/grasp_demo/targets.json" <<'PY' && ok "demo targets: every grasp planned or rejected with reasons" || bad "demo targets"
import json, sys
t = json.load(open(sys.argv[1]))
assert t["format"] == "grasp-targets/1" and t["summary"]["planned"] >= 1, t["summary"]
for im in t["images"]:
    for g in im["grasps"]:
        assert (g["status"] == "planned") == (not g["reasons"]) and all(r["message"] for r in g["reasons"]), g
        if g["status"] == "planned":
            assert len(g["waypoints"]) == 3 and all(k in g["waypoints"][1] for k in ("x_mm", "r_deg", "j1_deg", "j4_deg"))
PY

# 7. The shipped scenes load cleanly and are what their documented command makes.
if [ -n "$SRC" ]; then
  "$GRASP" dataset --dataset "$SRC/data/scenes" --check-images > "$T/ds.txt" 2>&1 \
    && grep -q "rectangles skipped: 0" "$T/ds.txt" && grep -q "complete samples:   3" "$T/ds.txt" \
    && ok "shipped scenes load" || { bad "shipped scenes"; cat "$T/ds.txt"; }
  "$GRASP" synth --out "$T/regen" --count 3 --seed 1 --depth-format png > /dev/null
  same=1
  for f in scene.json z.txt pcd5000cpos.txt pcd5001cneg.txt pcd5002d.png pcd5002r.png; do
    cmp -s "$T/regen/$f" "$SRC/data/scenes/$f" || { same=0; echo "differs: $f"; }
  done
  [ $same -eq 1 ] && ok "shipped scenes are reproduced by their command" || bad "shipped scenes not reproduced"
fi

# 8. grasp plan: bad input gets a clear error naming the file (and the JSON path), and nothing is written.
if [ -n "$SRC" ]; then
  CAL="$SRC/data/calibration/dobot_eye_to_hand.json"
  if "$GRASP" plan --calibration "$T/no_such.json" --in "$T/refined.json" --out "$T/never.json" 2> "$T/err.txt"; then
    bad "plan accepted a missing calibration"
  else grep -q "no_such.json" "$T/err.txt" && [ ! -e "$T/never.json" ] && ok "plan: missing calibration named" || bad "plan: unclear error"; fi
  python3 - "$CAL" "$T/eih.json" "$T/refined.json" "$T/bad_refined.json" <<'PY'
import json, sys
c = json.load(open(sys.argv[1])); c["setup"] = "eye_in_hand"
c["flange_from_camera"] = c["base_from_camera"]; c["base_from_marker"] = c["flange_from_marker"]
json.dump(c, open(sys.argv[2], "w"))
r = json.load(open(sys.argv[3])); r["images"][0]["grasps"][0]["grasp3d"]["center_m"] = "here"
json.dump(r, open(sys.argv[4], "w"))
PY
  if "$GRASP" plan --calibration "$T/eih.json" --in "$T/refined.json" --out "$T/never.json" 2> "$T/err.txt"; then
    bad "plan accepted an eye-in-hand calibration"
  else grep -q "eye-to-hand" "$T/err.txt" && [ ! -e "$T/never.json" ] && ok "plan: eye-in-hand refused" || bad "plan: eye-in-hand unclear"; fi
  rc=0; "$GRASP" plan --calibration "$CAL" --in "$T/bad_refined.json" --out "$T/never.json" 2> "$T/err.txt" || rc=$?
  [ $rc -eq 2 ] && grep -q "bad_refined.json: /images/0/grasps/0/grasp3d/center_m: " "$T/err.txt" && [ ! -e "$T/never.json" ] \
    && ok "plan: malformed grasp3d named by its JSON pointer" || { bad "plan: malformed grasp3d (rc $rc)"; cat "$T/err.txt"; }
  # refined.json records the gripper it was refined for: plan refuses another one, naming both files (exit 2).
  rc=0; "$GRASP" plan --calibration "$CAL" --in "$T/refined.json" --gripper "$SRC/data/grippers/wide_parallel_jaw.json" \
    --out "$T/never.json" 2> "$T/err.txt" || rc=$?
  [ $rc -eq 2 ] && grep -q "wide_parallel_jaw.json: not the gripper the grasps of $T/refined.json were refined for" "$T/err.txt" \
    && [ ! -e "$T/never.json" ] && ok "plan: another gripper than the refinement's refused, both named" \
    || { bad "plan: another gripper (rc $rc)"; cat "$T/err.txt"; }
fi

# 9. Calibrated chain end to end: a synthetic Dobot recording and its calibration; scenes seen from the recording's
#    TRUE camera over a table at z = -50 mm; labelled grasps refined and planned with the SOLVED calibration land
#    within 2 mm of the true grasp points (the scenes' exact geometry mapped with the true transform).
cat > "$T/true_cal.py" <<'PY'
import json, sys
rec = json.load(open(sys.argv[1])); cal = json.load(open(sys.argv[2]))
cal["base_from_camera"] = rec["truth"]["base_from_camera"]
json.dump(cal, open(sys.argv[3], "w"))
PY
cat > "$T/check_targets.py" <<'PY'
import json, sys
scenes = {s["id"]: s for s in json.load(open(sys.argv[1]))["scenes"]}
t = json.load(open(sys.argv[2]))
assert t["format"] == "grasp-targets/1"
def seg(p, a, b):
    d = [b[i] - a[i] for i in range(3)]; n = sum(x * x for x in d)
    u = 0 if n == 0 else max(0, min(1, sum((p[i] - a[i]) * d[i] for i in range(3)) / n))
    return sum((p[i] - a[i] - u * d[i]) ** 2 for i in range(3)) ** 0.5
def base(c, h):  # table frame -> base frame: the table at z = -50 mm, axes along the base's
    return [c[0] * 1000, c[1] * 1000, h * 1000 - 50]
worst, planned, total = 0, 0, 0
for im in t["images"]:
    fams = [f for o in scenes[im["id"]]["objects"] for f in o["families"]]
    for g in im["grasps"]:
        total += 1
        assert (g["status"] == "planned") == (not g["reasons"]), g
        if g["status"] != "planned":
            continue
        planned += 1
        assert [x["name"] for x in g["waypoints"]] == ["pre_grasp", "grasp", "lift"]
        w = g["waypoints"][1]
        p = [w["x_mm"], w["y_mm"], w["z_mm"]]
        worst = max(worst, min(seg(p, base(f.get("center_from_m", f.get("center_m")), f["grasp_height_m"]),
                                   base(f.get("center_to_m", f.get("center_m")), f["grasp_height_m"])) for f in fams))
assert planned >= total // 2, (planned, total)
assert worst < 2.0, worst
print("planned %d of %d labelled grasps, worst %.2f mm from the true grasp" % (planned, total, worst))
PY
if "$GRASP" synth-recording --seed 13 --out "$T/rec.json" > /dev/null 2>&1 \
  && "$GRASP" calibrate --recording "$T/rec.json" --out "$T/solved.json" > /dev/null 2>&1 \
  && python3 "$T/true_cal.py" "$T/rec.json" "$T/solved.json" "$T/true.json" \
  && "$GRASP" synth --calibration "$T/true.json" --table-z-mm -50 --out "$T/cs" --count 4 --seed 5 > /dev/null \
  && "$GRASP" gt --dataset "$T/cs" --out "$T/cs_gt.json" > /dev/null 2>&1 \
  && "$GRASP" refine --dataset "$T/cs" --in "$T/cs_gt.json" --out "$T/cs_ref.json" > /dev/null 2>&1 \
  && "$GRASP" plan --calibration "$T/solved.json" --in "$T/cs_ref.json" --out "$T/cs_targets.json" > "$T/plan.txt" 2>&1 \
  && python3 "$T/check_targets.py" "$T/cs/scene.json" "$T/cs_targets.json"; then
  ok "calibrated chain: planned grasps within 2 mm of the truth"
else
  bad "calibrated chain"; cat "$T/plan.txt" 2>/dev/null || true
fi
# The shipped example calibration is what its documented command makes (data/README.md).
if [ -n "$SRC" ]; then
  "$GRASP" synth-recording --seed 13 --out "$T/rec13.json" > /dev/null 2>&1
  "$GRASP" calibrate --recording "$SRC/data/calibration/dobot_recording.json" --out "$T/cal13.json" > /dev/null 2>&1
  python3 - "$T/rec13.json" "$SRC/data/calibration/dobot_recording.json" "$T/cal13.json" \
    "$SRC/data/calibration/dobot_eye_to_hand.json" <<'PY' && ok "shipped calibration is reproduced by its command" \
    || bad "shipped calibration not reproduced (regenerate it with the command in data/README.md)"
import json, sys
a, b, c, d = (json.load(open(x)) for x in sys.argv[1:])
assert a["truth"] == b["truth"] and a["views"] == b["views"]
for i in range(4):
    for j in range(4):
        assert abs(c["base_from_camera"][i][j] - d["base_from_camera"][i][j]) < 1e-6, (i, j)
PY
fi

# 10. Hand-eye: a 4-axis recording without the marker's height is refused with exit 2, naming the directions, and
# writes nothing; with it, verify and plan run on the result.
"$GRASP" synth-recording --seed 21 --poses 12 --no-height --out "$T/noh.json" > /dev/null 2>&1
set +e
"$GRASP" calibrate --recording "$T/noh.json" --out "$T/noh_cal.json" > /dev/null 2> "$T/noh.err"
rc=$?
set -e
if [ "$rc" -eq 2 ] && grep -q "camera z in the base and marker z on the flange are not separately observable" "$T/noh.err" \
  && [ ! -e "$T/noh_cal.json" ]; then ok "unobservable 4-axis recording refused (exit 2, directions named)"
else bad "unobservable recording: exit $rc"; cat "$T/noh.err"; fi
if "$GRASP" synth-recording --seed 21 --poses 12 --out "$T/h.json" > /dev/null 2>&1 \
  && "$GRASP" calibrate --recording "$T/h.json" --out "$T/h_cal.json" > /dev/null 2>&1 \
  && "$GRASP" calibrate verify --recording "$T/h.json" --calibration "$T/h_cal.json" --json "$T/h_ver.json" > /dev/null \
  && "$GRASP" calibrate plan --recording "$T/h.json" --calibration "$T/h_cal.json" --count 2 --out "$T/h_plan.json" > /dev/null \
  && python3 - "$T/h_ver.json" "$T/h_plan.json" "$T/h_cal.json" <<'PY'
import json, sys
v, p, c = (json.load(open(x)) for x in sys.argv[1:])
assert 0 < v["rms_px"] < 1.5, v["rms_px"]
assert len(p["poses"]) == 2 and p["poses"][1]["log_det_after"] > p["log_det_before"]
assert c["observability"]["observable"] and c["loo"]["rms_px"] > 0 and "base_from_camera.tz_m" in c["stddev"]
PY
then ok "calibrate, verify and plan"; else bad "calibrate, verify and plan"; fi

# 11. Real frames through camera files (docs/cameras.md): a folder read with its units; one frame detected at the
# model's pixel scale and refined with the camera's intrinsics; wrong units refused with exit 2 naming the file.
REAL=$DATA/rgbd_real
if [ -d "$REAL/graspnet_baseline" ] && [ -d "$REAL/arc_suction" ]; then
  "$GRASP" frames --dir "$REAL/ucn_demo" > "$T/frames.txt" 2>&1 && grep -q "^9 frames read" "$T/frames.txt" \
    && ok "frames: ucn_demo's 9 frames read" || { bad "frames"; cat "$T/frames.txt"; }
  G=$REAL/graspnet_baseline
  "$GRASP" detect --rgb "$G/color.png" --depth "$G/depth.png" --camera "$G/intrinsics.json" --out "$T/real.json" \
    > /dev/null 2> "$T/err.txt" && grep -q "depth: uint16 png x 0.001 m" "$T/err.txt" \
    && ok "detect --camera: the depth's units from the camera file" || { bad "detect --camera"; cat "$T/err.txt"; }
  if [ "$NO_NET" -eq 0 ]; then
    grep -q "resized by 0.37" "$T/err.txt" && ok "detect --camera: the frame searched at the model's pixel scale" \
      || { bad "detect --camera scale"; cat "$T/err.txt"; }
    grep -q "model 487 px/m, recorded in the model file" "$T/err.txt" \
      && ok "detect --camera: the model's training scale read from its file" || { bad "detect --camera model scale"; cat "$T/err.txt"; }
    grep -q "^objects: 12 objects on the table.* detections on them" "$T/err.txt" \
      && ok "detect --camera: the detections kept on the objects found on the table" || { bad "detect --camera objects"; cat "$T/err.txt"; }
  fi
  "$GRASP" refine --in "$T/real.json" --depth "$G/depth.png" --camera "$G/intrinsics.json" --out "$T/real_ref.json" \
    > /dev/null 2>&1 && python3 -c "import json,sys; d=json.load(open(sys.argv[1])); \
g=d['images'][0]['grasps'][0]['grasp3d']; sys.exit(0 if 'approximate' in g and not g['approximate'] else 1)" \
    "$T/real_ref.json" && ok "refine --camera: calibrated intrinsics, not approximate" || bad "refine --camera"
  printf '{"fx": 616.5, "fy": 616.5, "cx": 311.4, "cy": 231.1, "width": 640, "height": 480}' > "$T/no_scale.json"
  rc=0; "$GRASP" refine --in "$T/real.json" --depth "$REAL/arc_suction/test-image.depth.png" --camera "$T/no_scale.json" \
    --out "$T/never.json" > /dev/null 2> "$T/err.txt" || rc=$?
  [ $rc -eq 2 ] && grep -q "test-image.depth.png: median valid depth" "$T/err.txt" && [ ! -e "$T/never.json" ] \
    && ok "a 0.1 mm depth PNG read as mm: exit 2 naming the file" || { bad "wrong units (rc $rc)"; cat "$T/err.txt"; }
  # bench real on the eight frames with object masks: objects found on the table from depth alone in each, and (with
  # the network) the shipped model's top-1 on a masked object in at least 7 once the ranking keeps detections on
  # objects (docs/cameras.md).
  method=rem; [ "$NO_NET" -eq 1 ] && method=depth-blob
  "$GRASP" bench real --dataset "$REAL/gqcnn_primesense" --method $method --trials 1 --json \
    > "$T/bench_real.json" 2> "$T/err.txt" && python3 -c "
import json, sys
d = json.load(open(sys.argv[1])); t = d['total']
assert d['format'] == 'grasp-bench-real/1' and t['frames'] == 8 and t['masked_frames'] == 8, t
assert all(f['tabletop']['objects'] >= 1 for f in d['frames']), [f['tabletop'] for f in d['frames']]
assert sys.argv[2] != 'rem' or t['top1_on_object'] >= 7, t
" "$T/bench_real.json" $method && ok "bench real: objects found on the table, top-1 on them ($method)" \
    || { bad "bench real"; cat "$T/err.txt"; head -c 2000 "$T/bench_real.json"; }
elif [ -n "${CI:-}" ]; then
  bad "rgbd_real missing in CI ($DATA)"
fi

# 9. A build without the network (GRASP_WITH_TORCH=OFF): its commands exit 2 and say why; detection falls back to
# the depth-blob baseline (sections 4 and 6 above ran on it).
if [ "$NO_NET" -eq 1 ]; then
  rc=0; "$GRASP" study --config x.json --dataset "$T/scenes" --out "$T/st" 2> "$T/err.txt" || rc=$?
  [ $rc -eq 2 ] && grep -q "not built" "$T/err.txt" && ok "no network: study exits 2 saying so" || bad "no network: study"
  rc=0; "$GRASP" detect --rgb "$T/scenes/pcd5000r.png" --depth "$T/scenes/pcd5000d.tiff" --method rem \
    --out "$T/rem.json" 2> "$T/err.txt" || rc=$?
  [ $rc -eq 2 ] && grep -q "GRASP_WITH_TORCH=OFF" "$T/err.txt" && ok "no network: detect --method rem exits 2" \
    || { bad "no network: detect --method rem"; cat "$T/err.txt"; }
  rc=0; "$GRASP" bench detect 2> "$T/err.txt" || rc=$?
  [ $rc -eq 2 ] && ok "no network: bench detect exits 2" || bad "no network: bench detect"
fi

echo "$pass passed, $fail failed"
[ "$fail" -eq 0 ]
