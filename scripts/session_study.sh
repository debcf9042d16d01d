#!/usr/bin/env bash
# Ten seeded calibration sessions on the simulated arm and camera (20 views each, no early stop): the error of
# base_from_camera against the simulation's truth per session, its median and its worst. Usage:
#   bash scripts/session_study.sh [GRASP_BINARY] [SESSIONS]
set -euo pipefail
GRASP=${1:-build/apps/grasp}
N=${2:-10}
T=$(mktemp -d)
trap 'kill $SIM 2>/dev/null; rm -rf "$T"' EXIT
"$GRASP" sim-arm --link "$T/dobot.pty" --time-scale 20 > "$T/sim.log" 2>&1 &
SIM=$!
for _ in $(seq 100); do grep -q "simulated Dobot" "$T/sim.log" && break; sleep 0.05; done
for s in $(seq 0 $((N - 1))); do
  "$GRASP" calibrate session --port "$T/dobot.pty" --capture sim --seed "$s" --marker-z-m 0.02 --poses 20 \
      --out "$T/s$s" > "$T/s$s.log" 2>&1 || { echo "session $s failed:"; tail -5 "$T/s$s.log"; exit 1; }
done
python3 - "$T" "$N" <<'PY'
import json, statistics, sys
rows = [json.load(open(f"{sys.argv[1]}/s{s}/solve.json")) for s in range(int(sys.argv[2]))]
t = [r["error_vs_truth"]["translation_mm"] for r in rows]; a = [r["error_vs_truth"]["rotation_deg"] for r in rows]
for s, r in enumerate(rows):
    print(f"seed {s}: {r['views']} views, {t[s]:.3f} mm, {a[s]:.4f} deg, stddev {r['translation_stddev_mm']:.3f} mm")
print(json.dumps({"sessions": len(rows), "median_mm": statistics.median(t), "max_mm": max(t),
                  "median_deg": statistics.median(a), "max_deg": max(a)}))
PY
