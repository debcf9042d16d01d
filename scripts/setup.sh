#!/usr/bin/env bash
# Set-up command 1 of 2: installs what a fresh Debian 12 machine lacks (scripts/debian-packages.txt), builds in
# Release what the main job needs, then runs it on its embedded default.  Usage: bash scripts/setup.sh [--deps-only]
set -euo pipefail
cd "$(dirname "$0")/.."
pkgs=$(grep -v '^\s*#' scripts/debian-packages.txt | grep -v '^\s*$' | xargs)
missing=""
for p in $pkgs; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing="$missing $p"
done
if [ -n "$missing" ]; then
  SUDO=""
  [ "$(id -u)" -ne 0 ] && SUDO=sudo
  echo "installing:$missing"
  $SUDO apt-get update -q
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -q --no-install-recommends $missing
fi
[ "${1:-}" = "--deps-only" ] && exit 0
export CCACHE_BASEDIR="${CCACHE_BASEDIR:-$PWD}"  # as scripts/test.sh, so its second configuration reuses these objects
cmake -S . -B build -DCMAKE_BUILD_TYPE=Release
# Only what the main job needs (the grasp command, and grasp-net, which it hands the network's verbs to); the tests
# are built by scripts/test.sh.
cmake --build build -j"$(nproc)" --target grasp
OMP_NUM_THREADS=2 build/apps/grasp demo --out build/demo
