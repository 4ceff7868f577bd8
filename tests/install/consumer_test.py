#!/usr/bin/python3
"""Builds tests/consumer against an installed prefix and runs it with a server.

    consumer_test.py --source DIR --prefix PREFIX --build DIR --cmake CMAKE --cxx CXX
                     [--compiler-launcher ccache] --server-binary PATH --with-server PATH

The consumer is configured with CMAKE_PREFIX_PATH=PREFIX alone (a fresh
build folder, nothing of rbplan's build tree), so find_package(rbplan CONFIG)
must find the package, its targets and, through the config file, their
dependencies. The program then runs under with_server.py against a freshly
started rbplan-server and must print "consumer: ok" (it checks that the
server's GetServerInfo version is the library's). Exits 1 on any failure.
"""

from __future__ import annotations

import argparse
import os
import shutil
import subprocess
import sys


def run(command, timeout: float) -> bool:
    print("+ " + " ".join(command), flush=True)
    return subprocess.run(command, timeout=timeout).returncode == 0


def main() -> int:
    parser = argparse.ArgumentParser()
    for name in ("--source", "--prefix", "--build", "--cmake", "--cxx", "--server-binary",
                 "--with-server"):
        parser.add_argument(name, required=True)
    parser.add_argument("--compiler-launcher", default="")
    args = parser.parse_args()
    args.with_server = os.path.abspath(args.with_server)
    args.server_binary = os.path.abspath(args.server_binary)

    shutil.rmtree(args.build, ignore_errors=True)
    configure = [args.cmake, "-S", args.source, "-B", args.build, "-DCMAKE_BUILD_TYPE=Release",
                 f"-DCMAKE_PREFIX_PATH={args.prefix}", f"-DCMAKE_CXX_COMPILER={args.cxx}"]
    if shutil.which("ninja"):
        configure += ["-G", "Ninja"]
    if args.compiler_launcher:
        configure.append(f"-DCMAKE_CXX_COMPILER_LAUNCHER={args.compiler_launcher}")
    if not run(configure, 120):
        print("consumer: configure failed")
        return 1
    if not run([args.cmake, "--build", args.build, "--parallel", "1"], 240):
        print("consumer: build failed")
        return 1
    ok = run(["/usr/bin/python3", args.with_server, "--server-binary", args.server_binary,
              "--server-arg=--metrics-port=-1", "--server-arg=--workers=2", "--timeout", "60",
              "--expect", r"^consumer: in process: action [0-9]+ after 50 iterations$",
              "--expect", r"^consumer: server [0-9]+\.[0-9]+\.[0-9]+ \(rbplan\.v1\)$",
              "--expect", r"^consumer: ok$", "--",
              f"{args.build}/rbplan_consumer", "--server={address}"], 120)
    print("consumer: passed" if ok else "consumer: FAILED")
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
