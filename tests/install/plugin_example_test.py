#!/usr/bin/python3
"""Builds examples/light_dark_plugin against an installed prefix and checks it.

    plugin_example_test.py --source DIR --prefix PREFIX --build DIR --cmake CMAKE --cxx CXX
                           [--compiler-launcher ccache]

What a team writing its first model does (docs/MODELS.md): configure the
example with CMAKE_PREFIX_PATH=PREFIX alone (find_package(rbplan CONFIG) and
its rbplan::model_plugin target, nothing of rbplan's build tree), build the
shared library, and run the installed rbplan-model-check on it at the
smallest and largest dimension. Each run must end "all checks passed" and
report the shape the dimension asks for. Exits 1 on any failure.
"""

from __future__ import annotations

import argparse
import glob
import os
import shutil
import subprocess
import sys


def main() -> int:
    parser = argparse.ArgumentParser()
    for name in ("--source", "--prefix", "--build", "--cmake", "--cxx"):
        parser.add_argument(name, required=True)
    parser.add_argument("--compiler-launcher", default="")
    args = parser.parse_args()
    shutil.rmtree(args.build, ignore_errors=True)
    configure = [args.cmake, "-S", args.source, "-B", args.build, "-DCMAKE_BUILD_TYPE=Release",
                 f"-DCMAKE_PREFIX_PATH={os.path.abspath(args.prefix)}",
                 f"-DCMAKE_CXX_COMPILER={args.cxx}"]
    if args.compiler_launcher:
        configure.append(f"-DCMAKE_CXX_COMPILER_LAUNCHER={args.compiler_launcher}")
    for command in (configure, [args.cmake, "--build", args.build]):
        print("+ " + " ".join(command), flush=True)
        if subprocess.run(command, timeout=240).returncode != 0:
            return 1
    built = glob.glob(os.path.join(args.build, "liblight_dark.so"))
    if len(built) != 1:
        print(f"FAIL: no liblight_dark.so in {args.build}", flush=True)
        return 1
    checker = os.path.join(args.prefix, "bin", "rbplan-model-check")
    failures = 0
    for dimension in (2, 12):
        command = [checker, built[0], f"--param=dimension={dimension}"]
        print("+ " + " ".join(command), flush=True)
        run = subprocess.run(command, capture_output=True, text=True, timeout=120)
        print(run.stdout, run.stderr, sep="", flush=True)
        expected_shape = f"shape: sampled 1, analytic {dimension - 1}, observation {dimension}"
        if run.returncode != 0 or "all checks passed" not in run.stdout or \
                expected_shape not in run.stdout:
            print(f"FAIL: dimension {dimension}: exit {run.returncode}", flush=True)
            failures += 1
    print("plugin example: ok" if failures == 0 else f"plugin example: {failures} failed",
          flush=True)
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
