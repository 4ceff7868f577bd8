#!/usr/bin/python3
"""The Python client installed as a package and its example run from there.

    python_package_test.py --root SOURCE_DIR --work DIR --version X.Y.Z
                           --server-binary PATH --with-server PATH

Makes a fresh virtual environment in DIR that sees Debian's site packages
(python3-grpcio, python3-protobuf: `/usr/bin/python3 -m venv
--system-site-packages`), runs `pip install --no-build-isolation --no-index
ROOT/client/python` in it (no index: every dependency must come from Debian),
then checks that `import rbplan` there is the installed package at version
X.Y.Z with its generated stubs, that the build left the checkout as it was,
and runs client/python/examples/episode.py with the environment's python
against a fresh server (with_server.py), without the build tree's stubs.
Exits 1 on any failure.
"""

from __future__ import annotations

import argparse
import os
import shutil
import subprocess
import sys


def main() -> int:
    parser = argparse.ArgumentParser()
    for name in ("--root", "--work", "--version", "--server-binary", "--with-server"):
        parser.add_argument(name, required=True)
    args = parser.parse_args()
    args.with_server = os.path.abspath(args.with_server)
    args.server_binary = os.path.abspath(args.server_binary)
    package = os.path.join(args.root, "client", "python")
    venv = os.path.join(args.work, "venv")
    python = os.path.join(venv, "bin", "python")
    # Nothing of a checkout's stubs may leak in: the package must stand alone.
    env = {k: v for k, v in os.environ.items()
           if k not in ("RBPLAN_PYTHON_STUBS", "PYTHONPATH", "PIP_INDEX_URL")}
    env["PIP_DISABLE_PIP_VERSION_CHECK"] = "1"
    failures = []

    def check(what: str, ok: bool) -> None:
        print(f"{'ok  ' if ok else 'FAIL'} {what}", flush=True)
        if not ok:
            failures.append(what)

    def run(command, timeout=180, cwd=None):
        print("+ " + " ".join(command), flush=True)
        return subprocess.run(command, env=env, cwd=cwd or args.work, timeout=timeout,
                              stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)

    before = sorted(os.listdir(package))
    shutil.rmtree(args.work, ignore_errors=True)
    os.makedirs(args.work)
    made = run(["/usr/bin/python3", "-m", "venv", "--system-site-packages", venv], timeout=60)
    check("python3 -m venv --system-site-packages", made.returncode == 0)
    if made.returncode != 0:
        print(made.stdout)
        return 1
    installed = run([python, "-m", "pip", "install", "--no-build-isolation", "--no-index",
                     package])
    check("pip install --no-build-isolation --no-index client/python", installed.returncode == 0)
    if installed.returncode != 0:
        print(installed.stdout)
        return 1
    check(f"the checkout's client/python unchanged by the build ({sorted(os.listdir(package))})",
          sorted(os.listdir(package)) == before)

    probe = run([python, "-c",
                 "import rbplan, rbplan.v1.planning_service_pb2_grpc as g, rbplan_client; "
                 "print(rbplan.__version__); print(rbplan.__file__); print(g.__file__); "
                 "print(rbplan.RbplanClient.__module__)"])
    lines = probe.stdout.split("\n")
    check(f"import rbplan: {probe.stdout.strip()!r}", probe.returncode == 0 and len(lines) >= 4)
    if probe.returncode == 0 and len(lines) >= 4:
        check(f"rbplan.__version__ == {args.version}", lines[0] == args.version)
        check("rbplan and its stubs come from the environment",
              lines[1].startswith(venv) and lines[2].startswith(venv))

    episode = run(["/usr/bin/python3", args.with_server, "--server-binary", args.server_binary,
                   "--server-arg=--metrics-port=-1", "--server-arg=--workers=2",
                   "--timeout", "90",
                   "--expect", rf"^server {args.version.replace('.', '[.]')} \(rbplan\.v1\)$",
                   "--expect", "^session sessions/", "--expect", "^step 3: action ",
                   "--expect", "^outcome: ", "--",
                   python, os.path.join(package, "examples", "episode.py"), "--server",
                   "{address}", "--steps", "3", "--iterations", "10", "--particles", "50"],
                  timeout=120)
    print(episode.stdout)
    check("examples/episode.py from the environment", episode.returncode == 0)

    if failures:
        print(f"{len(failures)} check(s) failed")
        return 1
    print("python package: all checks passed")
    return 0


if __name__ == "__main__":
    sys.exit(main())
