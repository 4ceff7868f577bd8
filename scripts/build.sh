#!/usr/bin/env bash
# Configures and builds rbplan into ${RBPLAN_BUILD_DIR:-build} (Release).
# Extra arguments go to CMake's configure step, e.g. -DRBPLAN_SANITIZE=ON.
set -euo pipefail
cd "$(dirname "$0")/.."
build_dir="${RBPLAN_BUILD_DIR:-build}"
bash scripts/install-deps.sh
cmake -S . -B "$build_dir" -G Ninja -DCMAKE_BUILD_TYPE="${RBPLAN_BUILD_TYPE:-Release}" "$@" >/dev/null
cmake --build "$build_dir" -j "$(nproc)"
