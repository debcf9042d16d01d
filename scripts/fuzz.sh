#!/usr/bin/env bash
# Fuzzing every reader of outside data (issue 13; the targets are the table of fuzz/harnesses.cc):
#   scripts/fuzz.sh [--seconds N] [--seed S] [--no-torch] [--no-log] [--leaks-per-input] [TARGET...]
#                                       run each target N s (default 60; all targets when none is named); --seed:
#                                       libFuzzer's random seed (default: a new one each run), so that a short run
#                                       such as CI's smoke tries the same inputs every time
#   scripts/fuzz.sh --summary                                          the table of docs/fuzz_runs.jsonl (markdown)
#   scripts/fuzz.sh --list                                             the targets of this build
#   scripts/fuzz.sh --build-only [--no-torch]                          only (re)build build-fuzz/
#   --no-build: run what build-fuzz/ holds without checking it is up to date (runs started side by side after one
#   --build-only, as scripts/test.sh's smoke does)
# Builds build-fuzz/ (clang, -DGRASP_FUZZ=ON: libFuzzer + ASan + UBSan, only the libraries the harnesses need) when
# needed, makes the seed corpora at run time (never committed) from the real files of GRASP_SHARED_DATA (default
# ../shared/data), data/, and files the grasp command writes (GRASP_CLI, default build/apps/grasp, when built), then
# runs each target with -timeout=5 -rss_limit_mb=2048 -max_len=(the largest seed, at least 1024) and prints its
# executions, coverage (cov: edges, ft: features), exec/s and findings (crash, timeout, leak or OOM inputs, kept in
# build-fuzz/work/artifacts/TARGET/). Each run is appended as one JSON line to docs/fuzz_runs.jsonl (commit it:
# build-fuzz/ does not outlive a checkout, the log does). --no-torch configures without the libtorch targets
# (train_config, model), whose build costs minutes. Exits 1 when anything was found.
# Leaks: libFuzzer checks them after each input whose mallocs outnumber its frees, by a LeakSanitizer scan of the whole
# heap. The model target's libtorch leaks its zip reader's state on some damaged archives (fuzz/lsan.supp), so it scans
# after many inputs: 167 inputs a second with per-input checks, 600 without (measured 2026-12-20, same corpus, 3000
# runs). It runs with -detect_leaks=0: LeakSanitizer then checks once, when the process exits (the same suppressions;
# a leak there ends the run non-zero, a finding without its input: rerun with --leaks-per-input on the run's corpus
# to get it). --leaks-per-input: per-input checks for every target. The log records which ("leak_check").
set -euo pipefail
cd "$(dirname "$0")/.."
ROOT=$PWD
SHARED="${GRASP_SHARED_DATA:-$(realpath -m ../shared/data)}"
BUILD="${GRASP_FUZZ_BUILD:-$ROOT/build-fuzz}"
WORK="$BUILD/work"
CLI="${GRASP_CLI:-$ROOT/build/apps/grasp}"
LOG="$ROOT/docs/fuzz_runs.jsonl"
export CCACHE_BASEDIR="${CCACHE_BASEDIR:-$ROOT}"
export OMP_NUM_THREADS=1  # libtorch (the model target) in one thread

seconds=60 seed="" torch=ON log=1 summary=0 list=0 build_only=0 no_build=0 leaks_per_input=0
targets=()
while [ $# -gt 0 ]; do
  case "$1" in
    --seconds) seconds="$2"; shift 2 ;;
    --seed) seed="$2"; shift 2 ;;
    --no-torch) torch=OFF; shift ;;
    --no-log) log=0; shift ;;
    --summary) summary=1; shift ;;
    --list) list=1; shift ;;
    --build-only) build_only=1; shift ;;
    --no-build) no_build=1; shift ;;
    --leaks-per-input) leaks_per_input=1; shift ;;
    -h|--help) sed -n '2,26p' "$0"; exit 0 ;;
    -*) echo "fuzz.sh: unknown option $1" >&2; exit 2 ;;
    *) targets+=("$1"); shift ;;
  esac
done

if [ $summary -eq 1 ]; then
  python3 - "$LOG" <<'PY'
import json, sys
runs = [json.loads(l) for l in open(sys.argv[1]) if l.strip()] if __import__("os").path.exists(sys.argv[1]) else []
by = {}
for r in runs:
    t = by.setdefault(r["target"], {"runs": 0, "exec": 0, "sec": 0, "cov": 0, "ft": 0, "found": 0, "reader": r.get("reader", ""),
                                    "kind": r.get("kind", "text"), "last_found": 0, "last": ""})
    t["runs"] += 1; t["exec"] += r["executions"]; t["sec"] += r["seconds_run"]
    t["cov"] = max(t["cov"], r["cov"]); t["ft"] = max(t["ft"], r["ft"]); t["found"] += r["findings"]
    t["last_found"] = r["findings"]; t["last"] = r["date"][:10]
print("| target | reader | runs | executions (issue's bar) | fuzzing time | best cov / ft | findings (all runs) | last run clean | command |")
print("|---|---|---|---|---|---|---|---|---|")
def human(n):
    return f"{n / 1e6:.1f} M".replace(".0 M", " M") if n >= 1e6 else f"{n / 1e3:.0f} k" if n >= 1e3 else str(n)
for name in sorted(by):
    t = by[name]
    bar = 1e6 if t["kind"] == "image" else 1e7
    print(f"| {name} | {t['reader']} | {t['runs']} | {human(t['exec'])} ({human(int(bar))}{', met' if t['exec'] >= bar else ''}) | "
          f"{t['sec'] / 60:.1f} min | {t['cov']} / {t['ft']} | "
          f"{t['found']} | {'yes' if t['last_found'] == 0 else 'no'} | `scripts/fuzz.sh --seconds 600 {name}` |")
tot = sum(t["exec"] for t in by.values())
print(f"\n{len(runs)} runs, {human(tot)} executions in all (bars of issue 13: 10 M per text reader, 1 M per image or model decoder).")
PY
  exit 0
fi

# ---- the build (only the fuzz targets and the libraries they link)
t0=$SECONDS
if [ $no_build -eq 0 ]; then
  if [ ! -f "$BUILD/CMakeCache.txt" ] || ! grep -q "^GRASP_WITH_TORCH:BOOL=$torch$" "$BUILD/CMakeCache.txt"; then
    mkdir -p "$BUILD"
    CC=clang CXX=clang++ cmake -S . -B "$BUILD" -DGRASP_FUZZ=ON -DGRASP_BUILD_TESTS=OFF -DGRASP_WITH_TORCH=$torch \
      > "$BUILD/configure.log" 2>&1 || { cat "$BUILD/configure.log"; exit 2; }
  fi
  nice -n 10 cmake --build "$BUILD" -j"${JOBS:-2}" --target grasp_fuzz_all
  echo "== fuzz build: $((SECONDS - t0)) s"
elif [ ! -x "$BUILD/fuzz/fuzz_seeds" ]; then
  echo "fuzz.sh: --no-build, but $BUILD holds no fuzz build" >&2; exit 2
fi
[ $build_only -eq 0 ] || exit 0
SEEDS="$BUILD/fuzz/fuzz_seeds"
export ASAN_OPTIONS="detect_leaks=1:allocator_may_return_null=1"
export LSAN_OPTIONS="suppressions=$ROOT/fuzz/lsan.supp:print_suppressions=0"
export UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1"
if [ $list -eq 1 ]; then "$SEEDS" list; exit 0; fi
[ ${#targets[@]} -gt 0 ] || mapfile -t targets < <("$SEEDS" list | cut -d' ' -f1)

# ---- files the toolkit writes, once per build folder
GEN="$WORK/gen"
if [ ! -f "$GEN/.done" ]; then
  rm -rf "$GEN" && mkdir -p "$GEN"
  "$SEEDS" gen "$SHARED" "$GEN"
  if [ -x "$CLI" ]; then
    (cd "$GEN" && timeout 600 "$CLI" demo > demo.txt 2>&1) || echo "fuzz.sh: grasp demo failed (see $GEN/demo.txt)" >&2
    mkdir -p "$GEN"/{predictions,refined,targets,eval,split,recording}
    cp "$GEN/grasp_demo/predictions.json" "$GEN/predictions/" 2>/dev/null || true
    cp "$GEN/grasp_demo/refined.json" "$GEN/refined/" 2>/dev/null || true
    cp "$GEN/grasp_demo/targets.json" "$GEN/targets/" 2>/dev/null || true
    cp "$GEN/grasp_demo/eval.json" "$GEN/grasp_demo/eval_refined.json" "$GEN/eval/" 2>/dev/null || true
    # The demo's files hold dozens of grasps (38 KB and more): cut copies of one image and three grasps too.
    python3 - "$GEN" <<'PY' || true
import json, pathlib, sys
gen = pathlib.Path(sys.argv[1])
for kind in ("predictions", "refined", "targets"):
    for f in list((gen / kind).glob("*.json")):
        j = json.loads(f.read_text())
        j["images"] = j["images"][:1]
        for im in j["images"]:
            im["grasps"] = im["grasps"][:3]
            if "best" in im and im["best"] is not None and im["best"] >= len(im["grasps"]):
                im["best"] = None
        (gen / kind / (f.stem + "_cut.json")).write_text(json.dumps(j, indent=1))
PY
    "$CLI" split --dataset "$SHARED/cornell/01" --folds 5 --out "$GEN/split/cornell_image.json" > /dev/null 2>&1 || true
    "$CLI" split --dataset "$SHARED/cornell/01" --split object --folds 5 --out "$GEN/split/cornell_object.json" \
      > /dev/null 2>&1 || true
    "$CLI" synth-recording --poses 4 --out "$GEN/recording/synth4.json" > /dev/null 2>&1 || true
  else
    echo "fuzz.sh: no grasp command at $CLI (build/ not built): no seeds of predictions, refined grasps, targets" >&2
  fi
  touch "$GEN/.done"
fi

# ---- the runs
commit=$(git rev-parse --short HEAD 2>/dev/null || echo unknown)
[ -z "$(git status --porcelain --untracked-files=no 2>/dev/null)" ] || commit="$commit+changes"
printf '%-24s %12s %8s %8s %10s %9s\n' target executions cov ft exec/s findings
any=0
for name in "${targets[@]}"; do
  exe="$BUILD/fuzz/fuzz_$name"
  [ -x "$exe" ] || { echo "fuzz.sh: no target $name in this build" >&2; exit 2; }
  dir="$WORK/corpus/$name" art="$WORK/artifacts/$name"
  rm -rf "$dir/seeds" && mkdir -p "$dir/seeds" "$dir/run" "$art"
  read -r nseeds largest < <("$SEEDS" corpus "$name" "$SHARED" "$ROOT/data" "$GEN" "$dir/seeds" 2> "$dir/seeds.log")
  max_len=$(( largest > 1024 ? largest : 1024 ))
  before=$(ls "$art" | wc -l)
  out="$WORK/$name.log"
  leak_check="per input" leak_flag=""
  if [ $leaks_per_input -eq 0 ] && [ "$name" = model ]; then leak_check="at exit" leak_flag="-detect_leaks=0"; fi
  start=$SECONDS
  set +e
  (cd "$art" && timeout $((seconds + 120)) nice -n 10 "$exe" -timeout=5 -rss_limit_mb=2048 -max_len=$max_len \
     -max_total_time="$seconds" ${seed:+-seed=$seed} $leak_flag -print_final_stats=1 -artifact_prefix="$art/" "$dir/run" "$dir/seeds") > "$out" 2>&1
  rc=$?
  set -e
  ran=$((SECONDS - start))
  after=$(ls "$art" | wc -l)
  findings=$((after - before))
  [ $rc -eq 0 ] || [ $findings -gt 0 ] || findings=1  # died without saving an input (e.g. killed by timeout)
  [ $findings -eq 0 ] || any=1
  read -r execs cov ft eps < <(python3 - "$out" <<'PY'
import re, sys
text = open(sys.argv[1], errors="replace").read()
ex = re.findall(r"stat::number_of_executed_units:\s+(\d+)", text)
eps = re.findall(r"stat::average_exec_per_sec:\s+(\d+)", text)
cov = re.findall(r"cov: (\d+) ft: (\d+)", text)
execs = int(ex[-1]) if ex else max([int(x) for x in re.findall(r"^#(\d+)", text, re.M)] or [0])
c, f = cov[-1] if cov else (0, 0)
print(execs, c, f, eps[-1] if eps else 0)
PY
)
  printf '%-24s %12s %8s %8s %10s %9s\n' "$name" "$execs" "$cov" "$ft" "$eps" "$findings"
  if [ "$findings" -gt 0 ]; then
    echo "   finding(s) in $art (log $out):"; ls -t "$art" | head -$findings | sed 's/^/     /'
    grep -m3 -E "ERROR: |runtime error|fuzz finding|terminate called|uncaught|what\(\)" "$out" | sed 's/^/     /' || true
  fi
  if [ $log -eq 1 ]; then
    info=$("$SEEDS" list | awk -v n="$name" '$1 == n')
    python3 - "$LOG" "$name" "$seconds" "$ran" "$execs" "$cov" "$ft" "$eps" "$findings" "$commit" "$nseeds" "$max_len" \
      "$(echo "$info" | cut -d' ' -f2)" "$(echo "$info" | cut -d' ' -f3-)" "$leak_check" <<'PY'
import datetime, json, sys
a = sys.argv
rec = {"target": a[2], "seconds": int(a[3]), "seconds_run": int(a[4]), "executions": int(a[5]), "cov": int(a[6]),
       "ft": int(a[7]), "exec_per_s": int(a[8]), "findings": int(a[9]), "kind": a[13], "seeds": int(a[11]),
       "max_len": int(a[12]), "reader": a[14], "date": datetime.datetime.now(datetime.timezone.utc).strftime("%Y-%m-%dT%H:%M:%SZ"),
       "commit": a[10], "leak_check": a[15]}
open(a[1], "a").write(json.dumps(rec) + "\n")
PY
  fi
done
exit $any
