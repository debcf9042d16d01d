#!/usr/bin/env bash
# End-to-end: a whole calibration session on the simulated arm and camera, and the same session killed (SIGKILL)
# after its 10th view and resumed: the same result, every view present once.
# Usage: cli_session_test.sh PATH/TO/grasp
set -uo pipefail
GRASP=$1
T=$(mktemp -d)
SIM=""
cleanup() { [ -n "$SIM" ] && kill "$SIM" 2>/dev/null; wait 2>/dev/null; rm -rf "$T"; }
trap cleanup EXIT
pass=0; fail=0
ok() { echo "ok: $1"; pass=$((pass + 1)); }
bad() { echo "FAIL: $1"; fail=$((fail + 1)); }

"$GRASP" sim-arm --link "$T/dobot.pty" --time-scale 20 > "$T/sim.log" 2>&1 &
SIM=$!
for _ in $(seq 100); do grep -q "simulated Dobot" "$T/sim.log" && break; sleep 0.05; done
ARGS=(--port "$T/dobot.pty" --capture sim --seed 4 --marker-z-m 0.02 --poses 20)

# 1. Uninterrupted.
if "$GRASP" calibrate session "${ARGS[@]}" --out "$T/full" > "$T/full.log" 2>&1 && python3 - "$T/full" <<'PY'
import json, sys
s = json.load(open(sys.argv[1] + "/solve.json"))
e = s["error_vs_truth"]
assert s["views"] == 20 and e["translation_mm"] <= 2.0 and e["rotation_deg"] <= 0.2, s  # the issue's per-session bar
PY
then
  ok "session: $(tail -3 "$T/full.log" | head -1)"
else
  bad "session"; tail -20 "$T/full.log"
fi

# 2. Killed after the 10th view, resumed.
"$GRASP" calibrate session "${ARGS[@]}" --out "$T/cut" > "$T/cut1.log" 2>&1 &
S=$!
views() { python3 -c "import json,sys; print(len(json.load(open(sys.argv[1]))['views']))" "$1" 2>/dev/null || echo 0; }
for _ in $(seq 600); do [ "$(views "$T/cut/recording.json")" -ge 10 ] && break; sleep 0.02; done
kill -9 $S; wait $S 2>/dev/null
n_cut=$(views "$T/cut/recording.json")
"$GRASP" calibrate session "${ARGS[@]}" --out "$T/cut" > "$T/cut2.log" 2>&1
rc=$?
if [ $rc -eq 2 ] && grep -q "holds a session already" "$T/cut2.log"; then
  ok "a session folder is not continued or overwritten without --resume (exit 2)"
else
  bad "session folder without --resume (rc $rc)"; cat "$T/cut2.log"
fi
"$GRASP" calibrate session "${ARGS[@]}" --out "$T/cut" --resume > "$T/cut3.log" 2>&1
rc=$?
if [ $rc -eq 0 ] && python3 - "$T/full" "$T/cut" "$n_cut" <<'PY'
import json, sys
full = json.load(open(sys.argv[1] + "/solve.json")); cut = json.load(open(sys.argv[2] + "/solve.json"))
rf = json.load(open(sys.argv[1] + "/recording.json")); rc = json.load(open(sys.argv[2] + "/recording.json"))
names = [v["name"] for v in rc["views"]]
assert len(names) == len(set(names)) == 20, names
assert names == [v["name"] for v in rf["views"]], (names, [v["name"] for v in rf["views"]])
a = full["base_from_camera"]; b = cut["base_from_camera"]
d = max(abs(x - y) for ra, rb in zip(a, b) for x, y in zip(ra, rb))
assert d < 1e-6, d
print("killed after", sys.argv[3], "views, resumed: 20 views once each, base_from_camera within", d,
      "of the uninterrupted session; error against the truth", cut["error_vs_truth"])
PY
then
  ok "kill + resume gives the uninterrupted result"
else
  bad "kill + resume (rc $rc)"; tail -5 "$T/cut3.log"
fi

# 3. Early stop at --target-mm: fewer than 20 views, the last solve at or below the target.
if "$GRASP" calibrate session "${ARGS[@]}" --target-mm 0.3 --out "$T/early" > "$T/early.log" 2>&1 && \
   grep -q "target reached" "$T/early.log" && python3 - "$T/early" <<'PY'
import json, sys
s = json.load(open(sys.argv[1] + "/solve.json"))
assert s["views"] < 20 and s["translation_stddev_mm"] <= 0.3, s
print("stopped at", s["views"], "views with stddev", round(s["translation_stddev_mm"], 3), "mm")
PY
then
  ok "--target-mm 0.3 stops early"
else
  bad "--target-mm"; tail -5 "$T/early.log"
fi

# 4. Bad input.
"$GRASP" calibrate session --port "$T/dobot.pty" --capture 0 --marker-z-m 0.02 --out "$T/x" > "$T/bad.log" 2>&1
[ $? -eq 2 ] && grep -q "\-\-camera is required" "$T/bad.log" && ok "no camera description: exit 2" || { bad "no camera"; cat "$T/bad.log"; }

echo "$pass passed, $fail failed"
[ $fail -eq 0 ]
