#!/usr/bin/env bash
# Set-up command 2 of 2: builds (if needed) and runs the whole test suite.
# The real recorded data is found through GRASP_SHARED_DATA (default: ../shared/data beside the project).
set -euo pipefail
cd "$(dirname "$0")/.."
export GRASP_SHARED_DATA="${GRASP_SHARED_DATA:-$(realpath -m ../shared/data)}"
export OMP_NUM_THREADS="${OMP_NUM_THREADS:-2}"
# Tests run two at a time, each with two OpenMP threads: threads that spin while waiting would steal the other
# test's core (measured: half the CPU time of a training epoch went to spinning when the cores were shared).
export OMP_WAIT_POLICY="${OMP_WAIT_POLICY:-PASSIVE}"
cmake -S . -B build -DCMAKE_BUILD_TYPE=Release > /dev/null
cmake --build build -j"$(nproc)"
cd build
ctest --output-on-failure -j"$(nproc)"
