#!/usr/bin/python3
"""The project's version is the same everywhere a package states it.

    check_versions.py --version X.Y.Z --root SOURCE_DIR

X.Y.Z is project(rbplan VERSION) as CMake read it. Checked: that it is
semantic-versioning shaped; client/node/package.json and package-lock.json;
client/python/pyproject.toml leaves it to setup.py (dynamic, no literal);
CHANGELOG.md has a section for it. Prints one line
per check and exits 1 if any fails. That the installed Python package reports
the version (setup.py reads it from CMakeLists.txt) is install.python_package's
check.
"""

from __future__ import annotations

import argparse
import json
import os
import re
import sys


def main() -> int:
    parser = argparse.ArgumentParser()
    parser.add_argument("--version", required=True)
    parser.add_argument("--root", required=True)
    args = parser.parse_args()
    version, root = args.version, args.root
    failures = []

    def check(what: str, ok: bool) -> None:
        print(f"{'ok  ' if ok else 'FAIL'} {what}")
        if not ok:
            failures.append(what)

    check(f"{version} is MAJOR.MINOR.PATCH", re.fullmatch(r"\d+\.\d+\.\d+", version) is not None)
    with open(os.path.join(root, "client", "node", "package.json"), encoding="utf-8") as f:
        package = json.load(f)
    check(f"package.json version {package.get('version')}", package.get("version") == version)
    with open(os.path.join(root, "client", "node", "package-lock.json"), encoding="utf-8") as f:
        lock = json.load(f)
    lock_versions = {lock.get("version"), lock.get("packages", {}).get("", {}).get("version")}
    check(f"package-lock.json version {sorted(map(str, lock_versions))}", lock_versions == {version})

    with open(os.path.join(root, "client", "python", "pyproject.toml"), encoding="utf-8") as f:
        pyproject = f.read()
    check("pyproject.toml: version dynamic (from setup.py)",
          re.search(r'^dynamic\s*=\s*\["version"\]', pyproject, re.M) is not None and
          re.search(r"^version\s*=", pyproject, re.M) is None)
    with open(os.path.join(root, "CHANGELOG.md"), encoding="utf-8") as f:
        changelog = f.read()
    check(f"CHANGELOG.md has a section ## [{version}]",
          re.search(rf"^## \[{re.escape(version)}\]", changelog, re.M) is not None)

    if failures:
        print(f"{len(failures)} check(s) failed")
        return 1
    print("all versions agree")
    return 0


if __name__ == "__main__":
    sys.exit(main())
