#!/usr/bin/env bash
# Copies a study folder into the project without its checkpoints and model files (report, split, per-fold
# config.json, log.csv, val_accuracy.png, test_predictions.json). Usage: bash scripts/keep_study.sh RUN_DIR DEST_DIR
set -euo pipefail
src=$1; dst=$2
mkdir -p "$dst"
(cd "$src" && find . -type f ! -name '*.pt' ! -name '*.tmp' ! -path './synth_*' -print0) | while IFS= read -r -d '' f; do
  mkdir -p "$dst/$(dirname "$f")"
  cp "$src/$f" "$dst/$f"
done
echo "kept $(find "$dst" -type f | wc -l) files of $src in $dst"
