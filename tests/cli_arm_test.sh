#!/usr/bin/env bash
# End-to-end: grasp sim-arm on a pseudo-terminal and grasp execute on the main job's targets.
# Usage: cli_arm_test.sh PATH/TO/grasp
set -uo pipefail
GRASP=$1
T=$(mktemp -d)
SIM=""
cleanup() { [ -n "$SIM" ] && kill "$SIM" 2>/dev/null; wait 2>/dev/null; rm -rf "$T"; }
trap cleanup EXIT
pass=0; fail=0
ok() { echo "ok: $1"; pass=$((pass + 1)); }
bad() { echo "FAIL: $1"; fail=$((fail + 1)); }

start_sim() {  # start_sim ARGS...: a fresh simulated arm on $T/dobot.pty
  [ -n "$SIM" ] && kill "$SIM" 2>/dev/null && wait "$SIM" 2>/dev/null
  "$GRASP" sim-arm --link "$T/dobot.pty" "$@" > "$T/sim.log" 2>&1 &
  SIM=$!
  for _ in $(seq 100); do [ -L "$T/dobot.pty" ] && grep -q "simulated Dobot" "$T/sim.log" && return 0; sleep 0.05; done
  echo "sim-arm did not start:"; cat "$T/sim.log"; return 1
}

OMP_NUM_THREADS=1 "$GRASP" demo --out "$T/demo" > "$T/demo.log" 2>&1 || { bad "grasp demo"; exit 1; }
TARGETS=$T/demo/targets.json
n_exec=$(python3 -c "import json,sys; print(sum(im['best'] is not None for im in json.load(open(sys.argv[1]))['images']))" "$TARGETS")
[ "$n_exec" -ge 5 ] && ok "the demo's default scenes: $n_exec of 6 images end with a grasp to execute" || bad "demo: only $n_exec of 6 images with a planned grasp"
if OMP_NUM_THREADS=1 "$GRASP" demo --out "$T/demo_exec" --execute-sim > "$T/demo_exec.log" 2>&1 && \
   grep -q "execute-sim: done" "$T/demo_exec.log" && [ "$(grep -c 'mm from the target' "$T/demo_exec.log")" -eq 3 ]; then
  ok "grasp demo --execute-sim: $(grep 'lift: reached' "$T/demo_exec.log" | sed 's/^ *//')"
else
  bad "grasp demo --execute-sim"; tail -12 "$T/demo_exec.log"
fi

# 1. Every planned grasp of the demo's targets reaches each waypoint within 0.5 mm as the arm reports it.
mapfile -t PLANNED < <(python3 - "$TARGETS" <<'PY'
import json, sys
t = json.load(open(sys.argv[1]))
for im in t["images"]:
    planned = [g for g in im["grasps"] if g["status"] == "planned"]
    for k in range(len(planned)):
        print(im["id"], k)
PY
)
[ "${#PLANNED[@]}" -ge 1 ] && ok "demo targets hold ${#PLANNED[@]} planned grasp(s)" || bad "no planned grasp in the demo"
start_sim --time-scale 50 --seed 1 || exit 1
for entry in "${PLANNED[@]}"; do
  set -- $entry
  if "$GRASP" execute --targets "$TARGETS" --port "$T/dobot.pty" --image "$1" --rank "$2" --log "$T/exec.jsonl" \
      > "$T/exec.out" 2>&1 && grep -q "executed: every waypoint within 0.5 mm" "$T/exec.out"; then
    ok "image $1 grasp rank $2 executed: $(grep -c 'mm from the target' "$T/exec.out") waypoints within 0.5 mm"
  else
    bad "image $1 rank $2"; cat "$T/exec.out"
  fi
done

# 2. A dry run checks and prints and sends nothing (no port needed).
if "$GRASP" execute --targets "$TARGETS" --dry-run > "$T/dry.out" 2>&1 && grep -q "dry run: nothing sent" "$T/dry.out"; then
  ok "dry run"
else
  bad "dry run"; cat "$T/dry.out"
fi

# 3. A mis-homed joint is caught at the first waypoint.
start_sim --time-scale 50 --joint-offset j2=1.0 || exit 1
"$GRASP" execute --targets "$TARGETS" --port "$T/dobot.pty" --log "$T/offset.jsonl" > "$T/offset.out" 2>&1
rc=$?
if [ $rc -eq 1 ] && grep -q "stopped at pre_grasp: the arm reports" "$T/offset.out" && grep -q "force-stopped" "$T/offset.out"; then
  ok "mis-homed J2 caught at pre_grasp (exit $rc)"
else
  bad "mis-homed joint (exit $rc)"; cat "$T/offset.out"
fi

# 3b. Each injected fault ends the command with the queue stopped (or, when the device went away, said to be
# unconfirmed), the step and the cause named, exit 1, and a log of whole JSON lines.
for f in drop-byte:2 corrupt-byte:2 no-answer:2 alarm-in-move:2 vanish:2; do
  start_sim --time-scale 50 --fault "$f" || exit 1
  "$GRASP" execute --targets "$TARGETS" --port "$T/dobot.pty" --log "$T/f.jsonl" > "$T/f.out" 2>&1
  rc=$?
  if [ $rc -eq 1 ] && grep -q "error: stopped at grasp: " "$T/f.out" && \
     { grep -q "queue was force-stopped" "$T/f.out" || { [ "$f" = vanish:2 ] && grep -q "could not be confirmed" "$T/f.out"; }; } && \
     python3 -c "import json,sys; [json.loads(l) for l in open(sys.argv[1])]" "$T/f.jsonl"; then
    ok "fault $f: $(grep 'error: stopped' "$T/f.out" | cut -c1-110)"
  else
    bad "fault $f (exit $rc)"; cat "$T/f.out"
  fi
  rm -f "$T/f.jsonl"
done

# 4. SIGINT in the middle of a move: the queue is force-stopped, the waypoint named, exit non-zero, log complete.
start_sim --time-scale 0.5 || exit 1
"$GRASP" execute --targets "$TARGETS" --port "$T/dobot.pty" --log "$T/int.jsonl" > "$T/int.out" 2>&1 &
EX=$!
# Interrupt once the first move is on its way (the command's start-up time varies with the machine's load).
for _ in $(seq 400); do grep -q '"SetPTPCmd (84)","dir":"rx"' "$T/int.jsonl" 2>/dev/null && break; sleep 0.05; done
sleep 0.2
kill -INT $EX
wait $EX
rc=$?
if [ $rc -ne 0 ] && grep -q "stopped at pre_grasp: interrupted" "$T/int.out" && \
   tail -1 "$T/int.jsonl" | grep -q "SetQueuedCmdForceStopExec" && \
   python3 -c "import json,sys; [json.loads(l) for l in open(sys.argv[1])]" "$T/int.jsonl"; then
  ok "SIGINT mid-move: force-stopped at pre_grasp, exit $rc, log complete"
else
  bad "SIGINT (exit $rc)"; cat "$T/int.out"; tail -3 "$T/int.jsonl"
fi

# 5. Bad input: a targets file of another format, a missing port.
echo '{"format": "grasp-calibration/1"}' > "$T/bad.json"
"$GRASP" execute --targets "$T/bad.json" --dry-run > "$T/bad.out" 2>&1
rc=$?
[ $rc -eq 2 ] && grep -q "bad.json: /format" "$T/bad.out" && ok "wrong format: exit 2 naming the file" || { bad "wrong format (exit $rc)"; cat "$T/bad.out"; }
"$GRASP" execute --targets "$TARGETS" --port "$T/nope.pty" > "$T/noport.out" 2>&1
rc=$?
[ $rc -eq 1 ] && grep -q "nope.pty: cannot open" "$T/noport.out" && ok "missing device: exit 1 naming it" || { bad "missing device (exit $rc)"; cat "$T/noport.out"; }

echo "$pass passed, $fail failed"
[ $fail -eq 0 ]
