#!/usr/bin/env bash
# The main job: installs what is missing, builds, and runs one episode of the
# canonical scenario. For now the episode runs in process (the RBPF belief and
# the RB-POMCPOW planner in one program); it becomes a server + simulator run
# once the gRPC service lands.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/build.sh >/dev/null
exec "${RBPLAN_BUILD_DIR:-build}/sim/rbplan-episode" "$@"
