#!/usr/bin/env bash
# Values at every edge, through the grasp command (issue 13). Usage: cli_values_test.sh PATH/TO/grasp SOURCE_DIR
#  1. The four cases of the first sweep that ended with exit 1 and a message naming neither the file nor the value:
#     a wrong JSON type in a recording (grasp calibrate), in a calibration and in refined grasps (grasp plan, twice).
#     Each must exit 2 with "FILE: /json/pointer: reason".
#  2. A bad numeric option in a real run exits 2 naming the option (the whole table: tests/cli_options_test.cc).
set -uo pipefail
GRASP=$1
SRC=$2
T=$(mktemp -d)
trap 'rm -rf "$T"' EXIT
pass=0; fail=0
ok() { pass=$((pass + 1)); }
bad() { echo "FAIL: $1"; fail=$((fail + 1)); }

# ---------------------------------------------------------------------------------------------------------------
# 1. The four cases.
mutate() {  # mutate IN OUT POINTER JSON-VALUE
  python3 - "$@" <<'PY'
import json, sys
src, dst, pointer, value = sys.argv[1:5]
doc = json.load(open(src))
node = doc
keys = pointer.split("/")[1:]
for k in keys[:-1]:
    node = node[int(k)] if isinstance(node, list) else node[k]
last = keys[-1]
if isinstance(node, list): node[int(last)] = json.loads(value)
else: node[last] = json.loads(value)
json.dump(doc, open(dst, "w"), indent=1)
PY
}
expect_named() {  # expect_named WHAT FILE POINTER COMMAND...
  local what=$1 file=$2 pointer=$3; shift 3
  local rc=0
  "$@" > /dev/null 2> "$T/err.txt" || rc=$?
  if [ $rc -eq 2 ] && grep -qF "$file: $pointer: " "$T/err.txt"; then ok; echo "ok: $what: $(head -1 "$T/err.txt")"
  else bad "$what (exit $rc): $(cat "$T/err.txt")"; fi
}

"$GRASP" synth-recording --seed 21 --poses 8 --out "$T/rec.json" > /dev/null 2>&1 || bad "synth-recording"
mutate "$T/rec.json" "$T/rec_bad.json" /views/3/joints_deg/2 '{"deg": 12}'
expect_named "calibrate: an object among a view's joint angles" "$T/rec_bad.json" /views/3/joints_deg/2 \
  "$GRASP" calibrate --recording "$T/rec_bad.json" --out "$T/never_cal.json"

CAL="$SRC/data/calibration/dobot_eye_to_hand.json"
python3 - "$T/refined.json" <<'PY'
import json, sys
g = {"x": 320.0, "y": 240.0, "theta": 0.3, "w": 50.0, "h": 20.0, "score": 0.9,
     "grasp3d": {"center_m": [0.0, 0.0, 0.55], "contacts_m": [[0.01, 0.0, 0.55], [-0.01, 0.0, 0.55]],
                 "closing_axis": [1.0, 0.0, 0.0], "approach": [0.0, 0.0, 1.0], "opening_mm": 20.0,
                 "approach_depth_mm": 15.0, "grasp_height_mm": 15.0,
                 "quality": {"antipodal_angle_deg": 3.0, "edge_distance_mm": 1.0, "clearance_mm": 4.0},
                 "force_closure": True, "feasible": True, "approximate": False}}
json.dump({"format": "grasp-predictions/1", "images": [{"id": "pcd0100", "grasps": [g]}]}, open(sys.argv[1], "w"))
PY
if "$GRASP" plan --calibration "$CAL" --in "$T/refined.json" --out "$T/targets.json" > /dev/null 2> "$T/err.txt"; then ok
else bad "plan on the valid seed: $(cat "$T/err.txt")"; fi
mutate "$CAL" "$T/cal_bad.json" /observability/eigenvalues/0 '{"value": 1}'
expect_named "plan: an object among a calibration's eigenvalues" "$T/cal_bad.json" /observability/eigenvalues/0 \
  "$GRASP" plan --calibration "$T/cal_bad.json" --in "$T/refined.json" --out "$T/never.json"
mutate "$T/refined.json" "$T/ref_bad1.json" /images/0/grasps/0/grasp3d/quality/clearance_mm '{"mm": 4}'
expect_named "plan: an object for a refined grasp's clearance" "$T/ref_bad1.json" \
  /images/0/grasps/0/grasp3d/quality/clearance_mm \
  "$GRASP" plan --calibration "$CAL" --in "$T/ref_bad1.json" --out "$T/never.json"
mutate "$T/refined.json" "$T/ref_bad2.json" /images/0/grasps/0/grasp3d/feasible '"yes"'
expect_named "plan: a string for a refined grasp's feasible flag" "$T/ref_bad2.json" /images/0/grasps/0/grasp3d/feasible \
  "$GRASP" plan --calibration "$CAL" --in "$T/ref_bad2.json" --out "$T/never.json"
[ ! -e "$T/never.json" ] && [ ! -e "$T/never_cal.json" ] && ok || bad "a refused input left an output behind"

# ---------------------------------------------------------------------------------------------------------------
# 2. Numeric options: every value of the table is tried in-process by tests/cli_options_test.cc; here a refused value
# in a real run, for the exit status: 2, before anything runs, the message naming the option.
rc=0; "$GRASP" plan --calibration "$CAL" --in "$T/refined.json" --out "$T/never.json" --lift-mm nan 2> "$T/err.txt" || rc=$?
[ $rc -eq 2 ] && grep -q "^--lift-mm: must be a finite number" "$T/err.txt" && [ ! -e "$T/never.json" ] && ok \
  || bad "plan --lift-mm nan: exit $rc: $(cat "$T/err.txt")"
rc=0; "$GRASP" synth --out "$T/never_dir" --count 1e10 2> "$T/err.txt" || rc=$?
[ $rc -eq 2 ] && grep -q "^--count: must be an integer" "$T/err.txt" && [ ! -e "$T/never_dir" ] && ok \
  || bad "synth --count 1e10: exit $rc: $(cat "$T/err.txt")"

echo "passed $pass, failed $fail"
[ $fail -eq 0 ]
