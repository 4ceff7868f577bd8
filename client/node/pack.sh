#!/usr/bin/env bash
# Makes the Node client's package tarball (npm pack) in DEST.
#
#   client/node/pack.sh DEST      prints DEST/rbplan-client-<version>.tgz
#
# The package needs the .proto contract inside it (the client loads it at
# run time), which lives in the repository's proto/, outside this folder: the
# package is staged in DEST/stage (package.json, the client, its example, the
# README and proto/rbplan/v1 + proto/grpc/health/v1) and packed from there,
# so the checkout is left as it was. npm pack needs no registry.
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
root="$(cd "$here/../.." && pwd)"
dest="${1:?usage: pack.sh DEST}"
command -v npm >/dev/null || { echo "pack.sh: npm is not installed" >&2; exit 1; }
mkdir -p "$dest"
dest="$(cd "$dest" && pwd)"
stage="$dest/stage"
rm -rf "$stage"
mkdir -p "$stage/examples" "$stage/proto/rbplan/v1" "$stage/proto/grpc/health/v1"
cp "$here/package.json" "$here/rbplan_client.js" "$here/README.md" "$stage/"
cp "$here/examples/"*.js "$stage/examples/"
cp "$root/proto/rbplan/v1/"*.proto "$stage/proto/rbplan/v1/"
cp "$root/proto/grpc/health/v1/health.proto" "$stage/proto/grpc/health/v1/"
# --json: the file name from npm itself, not guessed from package.json.
tarball=$(cd "$stage" && npm pack --json --pack-destination "$dest" --loglevel=error |
  node -e 'let s = ""; process.stdin.on("data", d => s += d).on("end", () => console.log(JSON.parse(s)[0].filename))')
echo "$dest/$tarball"
