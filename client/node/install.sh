#!/usr/bin/env bash
# Installs the Node client's packages (@grpc/grpc-js, @grpc/proto-loader)
# exactly as package-lock.json pins them, with `npm ci`.
#
#   client/node/install.sh [DEST]
#
# DEST (default: this folder) receives package.json, package-lock.json and
# node_modules/; tests install into the build tree and point NODE_PATH there,
# so the source tree stays clean. A stamp of the lock file's hash skips the
# install when node_modules already matches it, so repeated test runs do not
# touch the network; the first run needs the npm registry (or a warm cache:
# --prefer-offline uses the cache whenever it can). Any failure exits non-zero
# so that a test depending on it fails loudly instead of skipping.
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
dest="${1:-$here}"
mkdir -p "$dest"
dest="$(cd "$dest" && pwd)"

command -v node >/dev/null || { echo "install.sh: node is not installed" >&2; exit 1; }
command -v npm >/dev/null || { echo "install.sh: npm is not installed" >&2; exit 1; }

if [ "$dest" != "$here" ]; then
  cp "$here/package.json" "$here/package-lock.json" "$dest/"
fi
stamp="$dest/node_modules/.rbplan-lock-sha256"
want="$(sha256sum "$here/package-lock.json" | cut -d' ' -f1)"
if [ -f "$stamp" ] && [ "$(cat "$stamp")" = "$want" ] &&
   [ -d "$dest/node_modules/@grpc/grpc-js" ] && [ -d "$dest/node_modules/@grpc/proto-loader" ]; then
  exit 0
fi

# Bounded: a registry that does not answer must fail the install, not hang it.
timeout 300 npm ci --prefix "$dest" --prefer-offline --no-audit --no-fund --loglevel=error \
  --fetch-retries=2 --fetch-timeout=60000
node -e "require('$dest/node_modules/@grpc/grpc-js'); require('$dest/node_modules/@grpc/proto-loader')"
echo "$want" > "$stamp"
