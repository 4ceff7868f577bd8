#!/usr/bin/python3
"""cmake --install of a build into a fresh prefix, and what it must hold.

    check_install.py --build BUILD --prefix PREFIX --cmake CMAKE --version X.Y.Z

Removes PREFIX, runs `CMAKE --install BUILD --prefix PREFIX`, then checks: the
six programs in bin/; the libraries and the CMake package (rbplanConfig,
its version file, the exported targets naming rbplan::core, ::client,
::proto, ::model_plugin); rbplan.pc, which pkg-config resolves with Debian's .pc files; the
.proto contract; the systemd unit pointing at PREFIX's binary and flag file;
public headers only (no quadrature_internal.h, core/util, the server's
stored-session or token messages, the programs' TLS flags); and that every
header an installed header includes as "core/...", "client/...",
"rbplan/..." or "grpc/health/..." is installed too, so that the consumer
never reaches into a source tree. Exits 1 if a check fails.
"""

from __future__ import annotations

import argparse
import glob
import os
import re
import shutil
import subprocess
import sys

PROGRAMS = ["rbplan-server", "rbplan", "rbplan-sim", "rbplan-load", "rbplan-experiments",
            "rbplan-model-check"]
INTERNAL = ["core/quadrature/quadrature_internal.h", "core/util", "client/tls_flags.h",
            "rbplan/store", "rbplan/auth", "server", "sim"]
OUR_INCLUDE = re.compile(r'^\s*#\s*include\s+"((?:core|client|rbplan|grpc/health)/[^"]+)"', re.M)


def main() -> int:
    parser = argparse.ArgumentParser()
    parser.add_argument("--build", required=True)
    parser.add_argument("--prefix", required=True)
    parser.add_argument("--cmake", required=True)
    parser.add_argument("--version", required=True)
    args = parser.parse_args()
    prefix = os.path.abspath(args.prefix)
    failures = []

    def check(what: str, ok: bool) -> None:
        print(f"{'ok  ' if ok else 'FAIL'} {what}", flush=True)
        if not ok:
            failures.append(what)

    shutil.rmtree(prefix, ignore_errors=True)
    done = subprocess.run([args.cmake, "--install", args.build, "--prefix", prefix],
                          stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True, timeout=100)
    check("cmake --install exits 0", done.returncode == 0)
    if done.returncode != 0:
        print(done.stdout)
        return 1

    for program in PROGRAMS:
        check(f"bin/{program}", os.access(os.path.join(prefix, "bin", program), os.X_OK))
    libs = {os.path.basename(p) for p in glob.glob(os.path.join(prefix, "lib*", "**", "*.a"),
                                                    recursive=True)}
    check(f"libraries {sorted(libs)}",
          libs == {"librbplan_core.a", "librbplan_client.a", "librbplan_proto.a"})

    config_dirs = glob.glob(os.path.join(prefix, "lib*", "**", "cmake", "rbplan"), recursive=True)
    check("lib/.../cmake/rbplan", len(config_dirs) == 1)
    if config_dirs:
        files = set(os.listdir(config_dirs[0]))
        check(f"CMake package files {sorted(files)}",
              {"rbplanConfig.cmake", "rbplanConfigVersion.cmake", "rbplanTargets.cmake"} <= files)
        targets = open(os.path.join(config_dirs[0], "rbplanTargets.cmake"), encoding="utf-8").read()
        for target in ("rbplan::core", "rbplan::client", "rbplan::proto"):
            check(f"exported target {target}", f"add_library({target} STATIC IMPORTED)" in targets)
        check("exported target rbplan::model_plugin (header-only)",
              "add_library(rbplan::model_plugin INTERFACE IMPORTED)" in targets)
        check("no source or build path in the exported targets",
              os.path.abspath(args.build) not in targets and "/tests/" not in targets)

    pc = glob.glob(os.path.join(prefix, "lib*", "**", "pkgconfig", "rbplan.pc"), recursive=True)
    check("rbplan.pc", len(pc) == 1)
    if pc:
        env = dict(os.environ, PKG_CONFIG_PATH=os.path.dirname(pc[0]))
        flags = subprocess.run(["pkg-config", "--cflags", "--libs", "rbplan"], env=env,
                               stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
        include_dirs = {os.path.normpath(token[2:]) for token in flags.stdout.split()
                        if token.startswith("-I")}
        check(f"pkg-config --cflags --libs rbplan resolves, -I{prefix}/include/rbplan",
              flags.returncode == 0 and os.path.join(prefix, "include", "rbplan") in include_dirs
              and "-lrbplan_client" in flags.stdout.split())
        modversion = subprocess.run(["pkg-config", "--modversion", "rbplan"], env=env,
                                    stdout=subprocess.PIPE, text=True).stdout.strip()
        check(f"pkg-config --modversion rbplan: {modversion}", modversion == args.version)

    proto = os.path.join(prefix, "share", "rbplan", "proto")
    check("share/rbplan/proto/rbplan/v1/planning_service.proto",
          os.path.isfile(os.path.join(proto, "rbplan", "v1", "planning_service.proto")))
    check("share/rbplan/proto/grpc/health/v1/health.proto",
          os.path.isfile(os.path.join(proto, "grpc", "health", "v1", "health.proto")))
    unit_path = os.path.join(prefix, "lib", "systemd", "system", "rbplan-server.service")
    unit = open(unit_path, encoding="utf-8").read() if os.path.isfile(unit_path) else ""
    check("systemd unit runs this prefix's server with its flag file",
          f"ExecStart={prefix}/bin/rbplan-server --flagfile={prefix}/etc/rbplan/"
          "rbplan-server.flags" in unit and "\nUser=rbplan\n" in unit)
    check("etc/rbplan/rbplan-server.flags",
          os.path.isfile(os.path.join(prefix, "etc", "rbplan", "rbplan-server.flags")))

    include = os.path.join(prefix, "include", "rbplan")
    headers = sorted(os.path.relpath(p, include)
                     for p in glob.glob(os.path.join(include, "**", "*.h"), recursive=True))
    check(f"{len(headers)} headers under include/rbplan", len(headers) > 40)
    for internal in INTERNAL:
        leaked = [h for h in headers if h == internal or h.startswith(internal + "/")]
        check(f"not installed: {internal}", not leaked)
    for must in ("core/version/version.h", "client/rbplan_client.h",
                 "rbplan/v1/planning_service.grpc.pb.h", "grpc/health/v1/health.grpc.pb.h"):
        check(f"installed: {must}", must in headers)
    installed = set(headers)
    missing = set()
    for header in headers:
        with open(os.path.join(include, header), encoding="utf-8") as f:
            for included in OUR_INCLUDE.findall(f.read()):
                if included not in installed:
                    missing.add(f"{header} -> {included}")
    check("every included rbplan header is installed" +
          (f" (missing: {sorted(missing)})" if missing else ""), not missing)

    if failures:
        print(f"{len(failures)} check(s) failed")
        return 1
    print("install: all checks passed")
    return 0


if __name__ == "__main__":
    sys.exit(main())
