#!/usr/bin/env bash
# The build stage of docker/Dockerfile (also runnable on a host, for a look at
# what the image would get): configures a Release build with tests and
# benchmarks off, builds the programs the image ships, copies them to
# OUT/bin, and writes OUT/runtime-packages.txt, the Debian packages that own
# the shared libraries they link (found with ldd + dpkg -S, so the runtime
# stage never carries a hand-kept list that drifts from the build).
#
#   docker/build-stage.sh SOURCE_DIR BUILD_DIR OUT_DIR
#
# Environment: RBPLAN_JOBS (default 2), RBPLAN_REQUIRED_BINARIES (default
# "rbplan-server rbplan": the build fails without them), RBPLAN_OPTIONAL_BINARIES
# (default "rbplan-sim rbplan-load": shipped when their targets exist).
set -euo pipefail
src=${1:?source dir}
build=${2:?build dir}
out=${3:?output dir}
jobs=${RBPLAN_JOBS:-2}
required=${RBPLAN_REQUIRED_BINARIES:-rbplan-server rbplan}
optional=${RBPLAN_OPTIONAL_BINARIES:-rbplan-sim rbplan-load}

cmake -S "$src" -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=Release \
  -DRBPLAN_BUILD_TESTS=OFF -DRBPLAN_BUILD_BENCHMARKS=OFF >/dev/null

# Build only the programs the image ships, not everything in the tree.
targets=()
for target in $required $optional; do
  if ninja -C "$build" -t query "$target" >/dev/null 2>&1; then
    targets+=("$target")
  elif [[ " $required " == *" $target "* ]]; then
    echo "build-stage: required target $target does not exist in this tree" >&2
    exit 1
  else
    echo "build-stage: optional target $target does not exist (yet); not shipped" >&2
  fi
done
cmake --build "$build" --target "${targets[@]}" -j "$jobs"

# The project has no install() rules: take the executables from the build tree.
mkdir -p "$out/bin"
for target in "${targets[@]}"; do
  binary=$(find "$build" -type f -name "$target" -perm -u+x -not -path '*/CMakeFiles/*' | head -1)
  [[ -n "$binary" ]] || { echo "build-stage: built $target but found no executable" >&2; exit 1; }
  install -m 0755 "$binary" "$out/bin/$target"
  strip --strip-unneeded "$out/bin/$target"
done

# Owner package of every shared library the binaries link. With merged /usr
# dpkg may know a library under /lib or /usr/lib only: try both spellings.
owner() {
  local lib=$1 real candidate
  real=$(readlink -f "$lib")
  for candidate in "$lib" "$real" "${lib#/usr}" "/usr${lib}" "${real#/usr}" "/usr${real}"; do
    if dpkg-query -S "$candidate" 2>/dev/null; then return 0; fi
  done
  echo "build-stage: no Debian package owns $lib" >&2
  return 1
}
libs=$(for binary in "$out"/bin/*; do ldd "$binary"; done | awk '$2 == "=>" && $3 ~ /^\// {print $3}' | sort -u)
for lib in $libs; do owner "$lib"; done | cut -d: -f1 | sort -u >"$out/runtime-packages.txt"
echo "build-stage: shipped ${targets[*]}; runtime packages: $(tr '\n' ' ' <"$out/runtime-packages.txt")"
