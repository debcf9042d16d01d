#!/usr/bin/env bash
# Values at every edge of the command line (issue 13). Usage: cli_values_test.sh PATH/TO/grasp SOURCE_DIR
#  1. The four cases of the first sweep that ended with exit 1 and a message naming neither the file nor the value:
#     a wrong JSON type in a recording (grasp calibrate), in a calibration and in refined grasps (grasp plan, twice).
#     Each must exit 2 with "FILE: /json/pointer: reason".
#  2. Every numeric option of every subcommand given nan, inf, -1, 0, 1e10 and abc: exit 2 naming the option, unless
#     the table below gives the value a documented meaning. The options are checked at parse time, so each value is
#     tried with --help after it: a refused value exits 2 before the help, an accepted one prints the help (exit 0);
#     nothing runs. The numeric options are read from each subcommand's --help, so a new one missing from the table
#     fails the test.
set -uo pipefail
GRASP=$1
SRC=$2
T=$(mktemp -d)
trap 'rm -rf "$T"' EXIT
pass=0; fail=0
ok() { pass=$((pass + 1)); }
bad() { echo "FAIL: $1"; fail=$((fail + 1)); }
NO_NET=0
"$GRASP" train > "$T/net_probe.txt" 2>&1
grep -q "GRASP_WITH_TORCH=OFF" "$T/net_probe.txt" && NO_NET=1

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
# 2. Numeric options: "SUBCOMMAND|OPTION|VALUES WITH A DOCUMENTED MEANING (of -1 0)|WHY".
TABLE=$(cat <<'EOF'
sim-arm|--time-scale||
sim-arm|--seed|0|a seed like any other
sim-arm|--repeatability-mm|0|a perfect arm
execute|--rank|0|the best planned grasp
execute|--speed-pct||
execute|--tolerance-mm||
execute|--move-timeout-s||
execute|--answer-timeout-ms||
calibrate session|--marker-z-m|0|the marker in the flange's plane
calibrate session|--poses||
calibrate session|--target-mm|0|off
calibrate session|--seed|0|a seed like any other
calibrate session|--speed-pct||
calibrate session|--move-timeout-s||
calibrate session|--answer-timeout-ms||
calibrate|--marker-z-m|0|the marker in the flange's plane
calibrate|--camera-z-m|0|the camera in the flange's plane
calibrate|--corner-sigma-px||
calibrate plan|--count||
synth-recording|--poses||
synth-recording|--corner-noise-px|0|exact corners
synth-recording|--robot-noise-mm|0|an exact arm
synth-recording|--robot-noise-deg|0|an exact arm
synth-recording|--seed|0|a seed like any other
bench calibrate|--trials||
bench calibrate|--seed|0|a seed like any other
synth|--count||
synth|--seed|0|a seed like any other
synth|--first-id|0|pcd0000
synth|--gripper-opening-mm||
synth|--min-objects||
synth|--max-objects||
synth|--tilt-deg|0|straight down
synth|--table-z-mm|-1 0|a height in the base frame, either sign
split|--folds||
split|--seed|0|a seed like any other
split|--val-fraction|0|no validation part
gt|--rotate|-1 0|an angle, either sign
detect|--threshold|0|every grasp a candidate
detect|--gripper-opening-mm|0|no ranking by the gripper (the default)
demo|--count||
demo|--seed|0|a seed like any other
demo|--table-z-mm|-1 0|a height in the base frame, either sign
eval|--folds||
eval|--seed|0|a seed like any other
eval|--val-fraction|0|no validation part
eval|--fold|0|the first fold
eval|--thresholds||
draw|--max-candidates||
refine|--mu||
bench refine-dataset|--overlays|0|none
bench refine|--scenes||
bench refine|--seed|0|a seed like any other
bench real|--top-k||
bench real|--trials|0|no stability measure
plan|--max-approach-tilt-deg|0|only a vertical approach
plan|--max-closing-tilt-deg|0|only a horizontal closing axis
plan|--pre-grasp-mm|0|no pre-grasp height
plan|--lift-mm|0|no lift
plan|--table-clearance-mm|0|the fingers may touch the table
plan|--table-z-mm|-1 0|a height in the base frame, either sign
plan|--tool-offset-x-mm|-1 0|an offset, either sign
plan|--tool-offset-y-mm|-1 0|an offset, either sign
plan|--tool-offset-z-mm|-1 0|an offset, either sign
plan|--gripper-closing-angle-deg|-1 0|an angle, either sign
train|--fold|0|the first fold
train|--val-fraction|0|no hold-out
train|--val-seed|0|a seed like any other
study|--k||
study|--seed|0|a seed like any other
study|--val-fraction|0|no validation part
study|--fold|0|the first fold
bench detect|--runs||
bench detect|--size||
bench detect|--threads||
bench detect|--rem-channels||
bench detect|--sweep-widths||
bench detect|--sweep-sizes||
EOF
)

is_net() { [[ "$1" == "train" || "$1" == "study" || "$1" == "bench detect" ]]; }

# Every numeric option a subcommand's help lists must be in the table.
SUBS=$(echo "$TABLE" | cut -d'|' -f1 | sort -u)
for extra in "frames" "dataset" "study-report" "calibrate import" "calibrate verify"; do SUBS="$SUBS"$'\n'"$extra"; done
while IFS= read -r sub; do
  is_net "$sub" && [ $NO_NET -eq 1 ] && continue
  # shellcheck disable=SC2086
  "$GRASP" $sub --help > "$T/help.txt" 2>&1
  for opt in $(grep -oE '^ +--[a-z0-9-]+ +(FLOAT|INT|UINT)' "$T/help.txt" | awk '{print $1}'); do
    echo "$TABLE" | grep -q "^$sub|$opt|" || bad "grasp $sub $opt: a numeric option missing from the table"
  done
done <<< "$SUBS"
# Every subcommand is one of those.
for sub in $("$GRASP" --help | sed -n '/Subcommands:/,$p' | grep -oE '^  [a-z-]+' | tr -d ' '); do
  case "$sub" in bench|calibrate) continue;; esac
  echo "$SUBS" | grep -qx "$sub" || bad "grasp $sub: a subcommand the test does not know"
done

tried=0; options=0
while IFS='|' read -r sub opt meaningful why; do
  is_net "$sub" && [ $NO_NET -eq 1 ] && continue
  options=$((options + 1))
  for v in nan inf -1 0 1e10 abc; do
    tried=$((tried + 1))
    rc=0
    # shellcheck disable=SC2086
    "$GRASP" $sub "$opt" "$v" --help > /dev/null 2> "$T/err.txt" || rc=$?
    if [[ " $meaningful " == *" $v "* ]]; then
      [ $rc -eq 0 ] && ok || bad "grasp $sub $opt $v: documented ($why), yet exit $rc: $(head -1 "$T/err.txt")"
    else
      [ $rc -eq 2 ] && grep -q -- "^$opt: " "$T/err.txt" && ok \
        || bad "grasp $sub $opt $v: exit $rc, want 2 naming the option: $(head -1 "$T/err.txt")"
    fi
  done
done <<< "$TABLE"
echo "numeric options: $options options, $tried values tried"

# A refused value in a real run (no --help): exit 2 before anything runs, the message naming the option.
rc=0; "$GRASP" plan --calibration "$CAL" --in "$T/refined.json" --out "$T/never.json" --lift-mm nan 2> "$T/err.txt" || rc=$?
[ $rc -eq 2 ] && grep -q "^--lift-mm: must be a finite number" "$T/err.txt" && [ ! -e "$T/never.json" ] && ok \
  || bad "plan --lift-mm nan: exit $rc: $(cat "$T/err.txt")"
rc=0; "$GRASP" synth --out "$T/never_dir" --count 1e10 2> "$T/err.txt" || rc=$?
[ $rc -eq 2 ] && grep -q "^--count: must be an integer" "$T/err.txt" && [ ! -e "$T/never_dir" ] && ok \
  || bad "synth --count 1e10: exit $rc: $(cat "$T/err.txt")"

echo "passed $pass, failed $fail"
[ $fail -eq 0 ]
