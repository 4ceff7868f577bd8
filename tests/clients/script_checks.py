"""The pass/fail bookkeeping of the script tests (cli_test.py, load_test.py).

A script test checks one thing after another and stops at the first failure,
printing what failed and how many checks had passed; ctest reads its exit code.
"""

from __future__ import annotations

import sys


class ScriptChecks:
    def __init__(self) -> None:
        self.passed = 0

    def check(self, condition: bool, what: str) -> None:
        if not condition:
            self.fail(what)
        self.passed += 1

    def fail(self, what: str) -> None:
        print(f"FAIL: {what}", flush=True)
        print(f"{self.passed} passed, 1 failed", flush=True)
        sys.exit(1)

    def note(self, what: str) -> None:
        print(f"ok {what}", flush=True)
