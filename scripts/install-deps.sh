#!/usr/bin/env bash
# Installs the Debian packages the build and the tests need, only those that
# are missing. Safe to run again; needs root (or sudo) when something is missing.
#
#   scripts/install-deps.sh               everything: build, tests, clients, plots
#   scripts/install-deps.sh --build-only  only what compiling the programs with
#                                         tests and benchmarks off needs (the
#                                         container's build stage)
set -euo pipefail

build_only=false
case "${1:-}" in
  "") ;;
  --build-only) build_only=true ;;
  *)
    echo "install-deps: unknown argument '$1' (use --build-only or nothing)" >&2
    exit 2
    ;;
esac

# Compiling the programs (RBPLAN_BUILD_TESTS=OFF, RBPLAN_BUILD_BENCHMARKS=OFF).
packages=(
  cmake ninja-build g++ pkg-config
  libeigen3-dev libabsl-dev
  libgrpc++-dev libprotobuf-dev protobuf-compiler protobuf-compiler-grpc
  prometheus-cpp-dev
  # The durable session stores (--store=sqlite:..., --store=redis://...).
  libsqlite3-dev libhiredis-dev
)
if ! $build_only; then
  packages+=(
    # The test suites and the benchmarks.
    libgtest-dev libgmock-dev libbenchmark-dev
    # The real engines the store and replica tests start: Redis and HAProxy.
    redis-server haproxy
    # tests/container/manifests_test.py reads the compose file and the
    # Kubernetes manifests (PyYAML, for /usr/bin/python3).
    python3-yaml
    # Clients (client/python, client/node) and their tests.
    python3-grpcio python3-protobuf nodejs
    # The packages (tests/install, tests/package): the Python package built
    # with Debian's setuptools into a venv, the .deb made by cpack.
    python3-venv python3-pip python3-setuptools dpkg-dev fakeroot
    # The plots of docs/RESULTS.md (docs/plot_results.py).
    python3-matplotlib
    # The episode viewer's browser test and the README screenshot (headless
    # Chromium, tests/viewer/), and promtool for the alert rule tests
    # (tests/alerts/, deploy/prometheus/).
    chromium prometheus
  )
  # npm: Debian's package, unless npm is already there (NodeSource's nodejs
  # bundles it and conflicts with Debian's npm package).
  if ! command -v npm >/dev/null 2>&1; then
    packages+=(npm)
  fi
fi

missing=()
for package in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$package" 2>/dev/null | grep -q "install ok installed" ||
    missing+=("$package")
done
if ((${#missing[@]} == 0)); then
  exit 0
fi
echo "install-deps: installing ${missing[*]}"
sudo=""
if [ "$(id -u)" -ne 0 ]; then sudo="sudo"; fi
export DEBIAN_FRONTEND=noninteractive
$sudo apt-get update -qq
$sudo apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
