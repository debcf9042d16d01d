#!/usr/bin/env bash
# Set-up command 2 of 2: builds (what setup.sh has not built yet) and runs the whole test suite:
#   1. the Release build and its tests (build/, configured exactly as setup.sh configures it, so nothing rebuilds);
#   2. the installed package: `cmake --install` into build/install, then examples/ built against it with
#      find_package(grasp), as a user's own project would, and run on a shipped frame; the installed command run
#      on a shipped frame with the installed model; the installed Python module
#      imported from there (its data found beside it) and examples/python/detect_refine_plan.py run on a real frame;
#   3. the build without the network (-DGRASP_WITH_TORCH=OFF, in build-notorch/) and the tests whose code or
#      binaries differ there (-DGRASP_LIBRARY_TESTS=OFF: the library suites are the same sources and flags as in 1);
#   4. the fuzz smoke: every fuzz target but the libtorch ones 5 s (scripts/fuzz.sh --no-torch: clang, libFuzzer +
#      ASan + UBSan, in build-fuzz/), failing on any crash, hang, sanitizer report or foreign exception.
# Each step's time is printed. The real recorded data is found through GRASP_SHARED_DATA at run time (default:
# ../shared/data beside the project); nothing of it is compiled in.
set -euo pipefail
cd "$(dirname "$0")/.."
ROOT=$PWD
export GRASP_SHARED_DATA="${GRASP_SHARED_DATA:-$(realpath -m ../shared/data)}"
export OMP_NUM_THREADS="${OMP_NUM_THREADS:-2}"
# Tests run two at a time, each with two OpenMP threads: threads that spin while waiting would steal the other
# test's core (measured: half the CPU time of a training epoch went to spinning when the cores were shared).
export OMP_WAIT_POLICY="${OMP_WAIT_POLICY:-PASSIVE}"
# Paths relative to the project in ccache's keys: build/ and build-notorch/ then share every object whose flags
# agree (every library but the network), so the second configuration costs little more than its own files.
export CCACHE_BASEDIR="${CCACHE_BASEDIR:-$ROOT}"
jobs=$(nproc)
t0=$SECONDS
step() { echo "== $1: $((SECONDS - t0)) s so far"; }

# `bash scripts/test.sh --sanitize`: instead of the above, every target and test built with AddressSanitizer and
# UndefinedBehaviorSanitizer (gcc, -O1 -g, in build-asan/) and the whole suite run under them; any report fails
# the test that produced it. Slow (a cold build is ~25 min here), so run by hand, not by CI; see docs/reliability.md.
# `--sanitize --no-network` does the same without the libtorch network (-DGRASP_WITH_TORCH=OFF, in
# build-asan-notorch/): every other target, in about half the build time.
if [ "${1:-}" = "--sanitize" ]; then
  # EIGEN_MALLOC_ALREADY_ALIGNED=1: under -fsanitize=address Eigen stops trusting malloc's 16-byte alignment and
  # allocates with its own offset scheme, while the Debian Ceres it links (not sanitized) uses plain malloc; a
  # matrix Ceres allocates and our code frees (ceres::GradientChecker's results, BDCSVD's work) was then freed
  # 8 bytes off (ASan: bad-free). ASan's malloc is 16-byte aligned on x86-64, as glibc's, so both sides agree again.
  san="-fsanitize=address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer -DEIGEN_MALLOC_ALREADY_ALIGNED=1"
  asan_dir=build-asan
  torch=ON
  if [ "${2:-}" = "--no-network" ]; then asan_dir=build-asan-notorch; torch=OFF; fi
  # -DGRASP_PYTHON=OFF: a sanitized extension cannot be loaded into Debian's unsanitized python3.
  cmake -S . -B "$asan_dir" -DGRASP_WITH_TORCH=$torch -DGRASP_PYTHON=OFF -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O1 -g" \
    -DCMAKE_C_FLAGS_RELWITHDEBINFO="-O1 -g" -DCMAKE_CXX_FLAGS="$san" -DCMAKE_C_FLAGS="$san" \
    -DCMAKE_EXE_LINKER_FLAGS="$san" -DCMAKE_SHARED_LINKER_FLAGS="$san" > /dev/null
  cmake --build "$asan_dir" -j"$jobs"
  step "sanitized build"
  # Leaks are checked (detect_leaks=1) with suppressions only for one-time allocations inside third-party
  # libraries that live until exit (scripts/sanitize.supp says which, and why).
  export ASAN_OPTIONS="detect_leaks=1:abort_on_error=0:strict_string_checks=1:detect_stack_use_after_return=0:check_initialization_order=1"
  export LSAN_OPTIONS="suppressions=$ROOT/scripts/sanitize.supp:print_suppressions=0"
  export UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1"
  # Tests whose bar is a Release measurement (peak memory) skip it under the sanitizers, saying so.
  export GRASP_SANITIZED=1
  (cd "$asan_dir" && ctest --output-on-failure -j"$jobs" --timeout 3000)
  step "sanitized tests"
  exit 0
fi

cmake -S . -B build -DCMAKE_BUILD_TYPE=Release > /dev/null
cmake --build build -j"$jobs"
step "Release build"
(cd build && ctest --output-on-failure -j"$jobs")
step "Release tests"

rm -rf build/install build/examples
cmake --install build --prefix build/install > /dev/null
cmake -S examples -B build/examples -DCMAKE_BUILD_TYPE=Release -DCMAKE_PREFIX_PATH="$ROOT/build/install" > /dev/null
cmake --build build/examples -j"$jobs"
build/examples/refine_and_plan data/scenes/pcd5000 data/scenes/intrinsics.json data/calibration/dobot_eye_to_hand.json
# The installed command: PREFIX/bin/grasp hands over to its partners beside it and finds the installed data.
build/install/bin/grasp detect --rgb data/scenes/pcd5000r.png --depth data/scenes/pcd5000d.png \
  --out build/install/detect_check.json 2> build/install/detect_check.err > /dev/null
grep -q "$ROOT/build/install/share/grasp/data/models/rem/model.pt" build/install/detect_check.err \
  || { echo "the installed grasp does not run the installed model:"; cat build/install/detect_check.err; exit 1; }
echo "installed command: $(head -1 build/install/detect_check.err)"
# The installed Python module: importable from the prefix with the one PYTHONPATH line of docs/python.md, finding
# the data installed beside it (not the source tree's), and its example run on a real frame.
if [ -d build/install/lib/python3/dist-packages/grasp ]; then
  (cd /tmp && PYTHONPATH="$ROOT/build/install/lib/python3/dist-packages" /usr/bin/python3 -c "
import grasp, os
assert grasp.data_dir() == os.path.join('$ROOT', 'build/install/share/grasp/data'), grasp.data_dir()
assert os.path.exists(grasp.shipped_model()) and os.path.exists(grasp.shipped_calibration())
print('installed module', grasp.__version__, 'data in', grasp.data_dir())")
  if [ -d "$GRASP_SHARED_DATA/rgbd_real/gqcnn_primesense" ]; then
    PYTHONPATH="$ROOT/build/install/lib/python3/dist-packages" /usr/bin/python3 examples/python/detect_refine_plan.py
  fi
fi
step "installed package and examples/"

cmake -S . -B build-notorch -DCMAKE_BUILD_TYPE=Release -DGRASP_WITH_TORCH=OFF -DGRASP_LIBRARY_TESTS=OFF > /dev/null
cmake --build build-notorch -j"$jobs"
step "build without the network"
(cd build-notorch && ctest --output-on-failure -j"$jobs")
step "tests without the network"

# The fuzz smoke. --no-torch: the model and training-config targets need detect_net built with clang and the
# sanitizers, minutes of compiling for 10 s of fuzzing; they run in the campaigns (docs/reliability.md#fuzzing).
# Its own build folder, so that a build-fuzz/ of campaigns (with the libtorch targets) is not reconfigured.
# Measured here (the 2 cores shared with other builds): a cold build 3.5-4.5 min, the 28 runs and their seeds 4 min
# one at a time.
export GRASP_FUZZ_BUILD="$ROOT/build-fuzz-ci"
bash scripts/fuzz.sh --no-torch --no-log --build-only
step "fuzz build"
# The runs, one per core: the first target alone (it also makes the seeds the command's outputs give), then the
# others split between $jobs runs of fuzz.sh at once, each with its own targets; any finding fails.
mapfile -t fuzz_targets < <(ASAN_OPTIONS=detect_leaks=0 "$GRASP_FUZZ_BUILD/fuzz/fuzz_seeds" list | cut -d' ' -f1)
[ ${#fuzz_targets[@]} -gt 0 ] || { echo "test.sh: no fuzz target listed" >&2; exit 1; }
smoke() { bash scripts/fuzz.sh --no-torch --no-log --no-build --seconds 5 --seed 1 "$@"; }
smoke "${fuzz_targets[0]}"
rest=("${fuzz_targets[@]:1}")
pids=()
for ((k = 0; k < jobs; ++k)); do
  mine=()
  for ((i = k; i < ${#rest[@]}; i += jobs)); do mine+=("${rest[i]}"); done
  [ ${#mine[@]} -gt 0 ] || continue
  smoke "${mine[@]}" > "$GRASP_FUZZ_BUILD/smoke_$k.log" 2>&1 &
  pids+=($!)
done
failed=0
for ((k = 0; k < ${#pids[@]}; ++k)); do
  wait "${pids[k]}" || failed=1
done
for ((k = 0; k < ${#pids[@]}; ++k)); do grep -v "Built target\|^== fuzz build\|^\[" "$GRASP_FUZZ_BUILD/smoke_$k.log" || true; done
[ $failed -eq 0 ] || { echo "test.sh: the fuzz smoke found something (above; inputs in $GRASP_FUZZ_BUILD/work/artifacts/)" >&2; exit 1; }
step "fuzz smoke (5 s per target, ${#fuzz_targets[@]} targets, $jobs at a time)"
