#!/usr/bin/env bash
# Installs what is missing, builds, and runs every test.  Exits non-zero on
# any failure.  `.ci/run` calls this and nothing else.
#
#   tools/test.sh                 # Release build in build/ with the Sawyer backend, ctest
#   VMPC_WITH_ROS=OFF tools/test.sh   # without ROS (no Sawyer backend, no fake-Sawyer tests)
#   BUILD_DIR=build-dbg CMAKE_BUILD_TYPE=Debug tools/test.sh
set -euo pipefail
cd "$(dirname "$0")/.."
# ccache: paths relative to the checkout, so clones in other folders share the cache
export CCACHE_BASEDIR="$PWD"
build_dir=${BUILD_DIR:-build}
jobs=${JOBS:-$(nproc)}
# CI builds and tests the Sawyer backend against the fake Sawyer (ROS 1 from Debian)
export VMPC_WITH_ROS=${VMPC_WITH_ROS:-ON}

tools/setup.sh
echo "[test] configuring ${build_dir} (${CMAKE_BUILD_TYPE:-Release})"
cmake -S . -B "$build_dir" -G Ninja -DCMAKE_BUILD_TYPE="${CMAKE_BUILD_TYPE:-Release}" \
  -DVMPC_WITH_ROS="$VMPC_WITH_ROS" >/dev/null
echo "[test] building with $jobs jobs"
start=$(date +%s)
cmake --build "$build_dir" -j "$jobs"
echo "[test] build took $(( $(date +%s) - start )) s"
start=$(date +%s)
ctest --test-dir "$build_dir" --output-on-failure -j "$jobs" --timeout 600
echo "[test] tests took $(( $(date +%s) - start )) s"
