#!/usr/bin/python3
"""The Node client packed, installed into a fresh project, and its example run.

    node_package_test.py --root SOURCE_DIR --work DIR --version X.Y.Z --npm NPM
                         --server-binary PATH --with-server PATH

client/node/pack.sh makes the tarball (npm pack of a staged copy that
carries the .proto files); the tarball must hold the client, the example and
the contract, and be named rbplan-client-X.Y.Z.tgz. A fresh project in DIR
(its own package.json, no NODE_PATH) installs it with npm, from the registry
or npm's cache for @grpc/grpc-js; require('rbplan-client') there must give
VERSION X.Y.Z; the installed package's examples/episode.js then plays a short
episode against a fresh server (with_server.py). Exits 1 on any failure.
"""

from __future__ import annotations

import argparse
import json
import os
import shutil
import subprocess
import sys
import tarfile


def main() -> int:
    parser = argparse.ArgumentParser()
    for name in ("--root", "--work", "--version", "--npm", "--server-binary", "--with-server"):
        parser.add_argument(name, required=True)
    args = parser.parse_args()
    args.with_server = os.path.abspath(args.with_server)
    args.server_binary = os.path.abspath(args.server_binary)
    work = os.path.abspath(args.work)
    project = os.path.join(work, "project")
    env = {k: v for k, v in os.environ.items() if k not in ("NODE_PATH", "RBPLAN_PROTO_DIR")}
    failures = []

    def check(what: str, ok: bool) -> None:
        print(f"{'ok  ' if ok else 'FAIL'} {what}", flush=True)
        if not ok:
            failures.append(what)

    def run(command, cwd, timeout=120):
        print("+ " + " ".join(command), flush=True)
        return subprocess.run(command, env=env, cwd=cwd, timeout=timeout,
                              stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)

    shutil.rmtree(work, ignore_errors=True)
    os.makedirs(project)
    packed = run(["bash", os.path.join(args.root, "client", "node", "pack.sh"),
                  os.path.join(work, "pack")], cwd=work)
    tarball = packed.stdout.strip().split("\n")[-1]
    check(f"pack.sh: {tarball}", packed.returncode == 0 and os.path.isfile(tarball))
    if packed.returncode != 0 or not os.path.isfile(tarball):
        print(packed.stdout)
        return 1
    check(f"named rbplan-client-{args.version}.tgz",
          os.path.basename(tarball) == f"rbplan-client-{args.version}.tgz")
    with tarfile.open(tarball) as archive:
        names = set(archive.getnames())
    for member in ("package/package.json", "package/rbplan_client.js",
                   "package/examples/episode.js", "package/proto/rbplan/v1/planning_service.proto",
                   "package/proto/grpc/health/v1/health.proto"):
        check(f"tarball holds {member}", member in names)

    with open(os.path.join(project, "package.json"), "w", encoding="utf-8") as f:
        json.dump({"name": "rbplan-node-consumer", "version": "1.0.0", "private": True}, f)
    # Bounded: a registry that does not answer fails the test, not hangs it.
    installed = run([args.npm, "install", "--prefer-offline", "--no-audit", "--no-fund",
                     "--loglevel=error", "--fetch-retries=2", "--fetch-timeout=60000", tarball],
                    cwd=project, timeout=300)
    check("npm install TARBALL in a fresh project", installed.returncode == 0)
    if installed.returncode != 0:
        print(installed.stdout)
        return 1
    probe = run(["node", "-e", "const rb = require('rbplan-client'); "
                 "console.log(rb.VERSION); console.log(require.resolve('rbplan-client'))"],
                cwd=project)
    lines = probe.stdout.split("\n")
    check(f"require('rbplan-client'): {probe.stdout.strip()!r}",
          probe.returncode == 0 and lines[0] == args.version and
          lines[1].startswith(os.path.join(project, "node_modules", "rbplan-client")))

    example = os.path.join(project, "node_modules", "rbplan-client", "examples", "episode.js")
    episode = run(["/usr/bin/python3", args.with_server, "--server-binary", args.server_binary,
                   "--server-arg=--metrics-port=-1", "--server-arg=--workers=2",
                   "--timeout", "90",
                   "--expect", rf"^server {args.version.replace('.', '[.]')} \(rbplan\.v1\)$",
                   "--expect", "^session sessions/", "--expect", "^step 3: action ",
                   "--expect", "^outcome: ", "--",
                   "node", example, "--server", "{address}", "--steps", "3", "--iterations", "10",
                   "--particles", "50"], cwd=project)
    print(episode.stdout)
    check("the installed package's examples/episode.js", episode.returncode == 0)

    if failures:
        print(f"{len(failures)} check(s) failed")
        return 1
    print("node package: all checks passed")
    return 0


if __name__ == "__main__":
    sys.exit(main())
