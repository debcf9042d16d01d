#!/usr/bin/env bash
# The scale study of a k-fold study (docs/detection.md, "Scale without a camera"): each fold's test frames resized
# by each factor (labels scaled alike: grasp dataset --resize), detected with the model that fold trained, through
# `grasp detect --dataset` with its defaults (no camera: the pyramid), and scored on that fold's test part
# (grasp eval --split-file --fold, merged per factor). Prints one line per factor: mean and std over the folds at
# IoU 0.25, and writes OUT/scale_study.json.
#
# Usage: scale_study.sh GRASP STUDY_DIR DATASET OUT_DIR [FACTORS]   (FACTORS: comma-separated, default the issue's
#        0.5,0.6,0.71,0.85,1,1.2,1.41,1.7,2; 1 is the dataset itself). Extra `grasp detect` options: DETECT_OPTS.
set -euo pipefail
grasp=$1 study=$2 data=$3 out=$4
factors=${5:-0.5,0.6,0.71,0.85,1,1.2,1.41,1.7,2}
mkdir -p "$out"
split="$study/split.json"
folds=$(python3 -c "import json,sys; print(len(json.load(open(sys.argv[1]))['folds']))" "$split")
rows=()
for s in ${factors//,/ }; do
  if [ "$s" = "1" ]; then src=$(realpath "$data"); else
    src="$out/data_$s"
    [ -f "$src/z.txt" ] || "$grasp" dataset --dataset "$data" --resize "$s" --out "$src" > /dev/null 2> "$out/data_$s.log"
  fi
  reports=()
  for ((k = 0; k < folds; k++)); do
    reports+=("$out/eval_${s}_$k.json")
    [ -s "$out/eval_${s}_$k.json" ] && continue  # done by an earlier, interrupted run
    # The fold's test frames only, as a dataset of links (the same ids, objects and labels).
    sub="$out/test_${s}_$k"
    rm -rf "$sub" && mkdir -p "$sub"
    for id in $(python3 -c "import json,sys; print(' '.join(json.load(open(sys.argv[1]))['folds'][int(sys.argv[2])]['test']))" "$split" "$k"); do
      for e in r.png d.tiff cpos.txt cneg.txt; do [ -e "$src/$id$e" ] && ln -s "$src/$id$e" "$sub/$id$e"; done
    done
    z="$src/z.txt"; [ -f "$z" ] || z="$src/../z.txt"
    cp "$z" "$sub/z.txt"
    "$grasp" detect --model "$study/fold_$k/best.pt" --dataset "$sub" ${DETECT_OPTS:-} --out "$out/pred_${s}_$k.json" \
      > /dev/null 2> "$out/pred_${s}_$k.log"
    "$grasp" eval --dataset "$src" --predictions "$out/pred_${s}_$k.json" --split-file "$split" --fold "$k" \
      --json "$out/eval_${s}_$k.json" > /dev/null 2>&1
  done
  "$grasp" eval --merge "${reports[@]}" --json "$out/eval_$s.json" > /dev/null 2>&1
  rows+=("$s:$out/eval_$s.json")
done
python3 - "$out/scale_study.json" "${rows[@]}" <<'PY'
import json, sys
table = {}
for row in sys.argv[2:]:
    s, path = row.split(":", 1)
    r = json.load(open(path))
    table[s] = {"mean_025": r["mean"]["0.25"], "std_025": r["std"]["0.25"],
                "folds_025": [f["accuracy"]["0.25"] for f in r["folds"]]}
    print(f"scale {s:>5}: {100 * r['mean']['0.25']:5.1f} +- {100 * (r['std']['0.25'] or 0):4.1f} % at IoU 0.25")
json.dump(table, open(sys.argv[1], "w"), indent=1)
PY
