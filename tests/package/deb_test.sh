#!/usr/bin/env bash
# The .deb on a fresh machine: made with cpack from a build, installed with
# apt into a throwaway debian:bookworm-slim container, its server started as
# the systemd unit would start it, asked over gRPC, then removed and purged,
# and the machine checked for leftovers. Nothing is installed on the host.
#
#   bash tests/package/deb_test.sh [BUILD_DIR]     (default: build)
#
# BUILD_DIR must hold a build of the five programs (scripts/test.sh makes
# one). Needs podman set up by ../shared/tools/container-base (a local
# bookworm-slim base, host network to reach Debian's archive for the
# package's dependencies); .ci/run runs this after the container test.
# Environment: ENGINE=podman, BASE=docker.io/library/debian:bookworm-slim.
set -euo pipefail
cd "$(dirname "$0")/../.."
build=${1:-build}
engine=${ENGINE:-podman}
base=${BASE:-docker.io/library/debian:bookworm-slim}
for tool in "$engine" cpack python3; do
  command -v "$tool" >/dev/null || { echo "deb test: needs $tool" >&2; exit 1; }
done
[ -f "$build/CPackConfig.cmake" ] || { echo "deb test: no $build/CPackConfig.cmake (configure and build first)" >&2; exit 1; }

start=$(date +%s)
packages=$(mktemp -d /tmp/rbplan-deb-test.XXXXXX)
name=rbplan-deb-test-$$
cleanup() {
  "$engine" rm -f "$name" >/dev/null 2>&1 || true
  rm -rf "$packages"
}
trap cleanup EXIT

echo "== cpack -G DEB ($build)"
cpack -G DEB --config "$build/CPackConfig.cmake" -B "$packages" >"$packages/cpack.log" 2>&1 ||
  { cat "$packages/cpack.log"; echo "deb test: cpack failed" >&2; exit 1; }
deb=$(ls "$packages"/rbplan_*.deb)
version=$(sed -n 's/^project(rbplan VERSION \([0-9.]*\).*/\1/p' CMakeLists.txt)
echo "  $(basename "$deb"), $(($(stat -c %s "$deb") / 1000)) kB; project version $version"
port=$(python3 -c 'import socket; s = socket.socket(); s.bind(("127.0.0.1", 0)); print(s.getsockname()[1])')

echo "== install, start as the unit does, remove, purge (in $base)"
"$engine" run --rm --name "$name" --network=host --pull=never \
  -v "$packages:/packages:ro" -v "$PWD/tests/package/in_container.sh:/in_container.sh:ro" \
  -e RBPLAN_VERSION="$version" -e RBPLAN_PORT="$port" -e DEB="/packages/$(basename "$deb")" \
  "$base" bash /in_container.sh
echo "deb test: passed in $(($(date +%s) - start)) s"
