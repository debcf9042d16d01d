#!/usr/bin/env bash
# Start-up of the grasp command (issue 23, item 6): wall time and peak resident memory of `grasp plan --help` and of
# `grasp plan` on the README's example (the shipped calibration, grasps refined on the demo's first scene), median
# and largest of N runs each (the shell's clock around GNU time, and its %M), as JSON. With a second binary (an older build, say), both are
# timed in the same run, interleaved, so the ratio is measured under the same load.
#   bash scripts/bench_startup.sh [--runs N] GRASP [OTHER_GRASP]
set -euo pipefail
cd "$(dirname "$0")/.."
runs=9
[ "${1:-}" = "--runs" ] && { runs=$2; shift 2; }
bins=("$@")
[ ${#bins[@]} -ge 1 ] || bins=(build/apps/grasp)
T=$(mktemp -d)
trap 'rm -rf "$T"' EXIT
G0=$(realpath "${bins[0]}")
# The input: the demo's first scene, detected and refined as in the README (once, with the first binary).
"$G0" synth --out "$T/scenes" --count 1 --seed 0 > /dev/null 2>&1
S="$T/scenes"
img=$(ls "$S" | grep -m1 'r\.png$'); id=${img%r.png}
"$G0" detect --method depth-blob --rgb "$S/${id}r.png" --depth "$S/${id}d.tiff" --out "$T/p.json" > /dev/null 2>&1
"$G0" refine --rgb "$S/${id}r.png" --depth "$S/${id}d.tiff" --intrinsics "$S/intrinsics.json" --in "$T/p.json" \
  --out "$T/r.json" > /dev/null 2>&1
cases=("plan --help" "plan --calibration data/calibration/dobot_eye_to_hand.json --in $T/r.json --out $T/t.json")
for ((r = 0; r < runs; ++r)); do
  for ((b = 0; b < ${#bins[@]}; ++b)); do
    for ((c = 0; c < ${#cases[@]}; ++c)); do
      # shellcheck disable=SC2086
      t0=$EPOCHREALTIME
      /usr/bin/time -f "%M" -o "$T/peak" "${bins[b]}" ${cases[c]} > "$T/out" 2>&1 \
        || { echo "bench_startup: ${bins[b]} ${cases[c]} failed:" >&2; cat "$T/out" >&2; exit 1; }
      t1=$EPOCHREALTIME
      echo "$b $c $(python3 -c "print($t1 - $t0)") $(tail -1 "$T/peak")" >> "$T/times"
    done
  done
done
python3 - "$T/times" "${bins[@]}" <<'PY'
import json, statistics, sys
rows = [l.split() for l in open(sys.argv[1]) if l.strip()]
bins = sys.argv[2:]
names = ["plan --help", "plan (README example)"]
out = {"runs_each": sum(1 for r in rows if r[0] == "0" and r[1] == "0"), "results": []}
for b, path in enumerate(bins):
    for c, name in enumerate(names):
        t = [float(r[2]) for r in rows if r[0] == str(b) and r[1] == str(c)]
        m = [int(r[3]) for r in rows if r[0] == str(b) and r[1] == str(c)]
        out["results"].append({"binary": path, "command": name, "wall_s_median": round(statistics.median(t), 4),
                               "wall_s_max": round(max(t), 4), "peak_resident_mb_max": round(max(m) / 1024, 1)})
print(json.dumps(out, indent=1))
PY
