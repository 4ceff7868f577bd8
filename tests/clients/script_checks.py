"""The pass/fail bookkeeping of the script tests.

ScriptChecks (cli_test.py, load_test.py): one thing after another, stopping
at the first failure, printing what failed and how many checks had passed.
run_named_checks (sim_cli_test.py, sim_resilience_test.py,
python_client_test.py): named checks that each run whatever the others did.
ctest reads the exit code.
"""

from __future__ import annotations

import sys
from typing import Callable, Sequence, Tuple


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


def run_named_checks(checks: Sequence[Tuple[str, Callable[[], None]]]) -> int:
    """Runs every check, prints "ok: NAME" or "FAILED: NAME: error" for each and
    "N passed, M failed" last; returns the exit code (0 when none failed)."""
    passed, failed = 0, 0
    for name, check in checks:
        try:
            check()
            print(f"ok: {name}", flush=True)
            passed += 1
        except Exception as error:  # report every failure, not just the first
            print(f"FAILED: {name}: {error!r}", flush=True)
            failed += 1
    print(f"{passed} passed, {failed} failed", flush=True)
    return 0 if failed == 0 else 1
