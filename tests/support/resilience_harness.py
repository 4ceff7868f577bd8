"""The command line and set-up shared by the scripts that drive rbplan-sim
against servers they start and stop themselves (tests/sim/sim_resilience_test.py,
tests/cluster/cluster_test.py):

    SCRIPT --rbplan-sim PATH --server-binary PATH --stubs DIR [--only NAME]

main() parses that, makes the generated Python stubs importable (the checks
import the Python client only once they run), turns SIGTERM (ctest's timeout)
into SystemExit, so that the checks' finally blocks stop the servers they
started, and runs the named checks in a temporary directory that is removed
afterwards. The exit code is run_named_checks' (0 when none failed); a bad
command line is argparse's (2).
"""

from __future__ import annotations

import argparse
import os
import signal
import sys
import tempfile
from typing import Callable, List, Tuple

HERE = os.path.dirname(os.path.abspath(__file__))
CLIENTS = os.path.join(os.path.dirname(HERE), "clients")  # script_checks.py
if CLIENTS not in sys.path:
    sys.path.insert(0, CLIENTS)

from script_checks import run_named_checks  # noqa: E402

# The checks of one script, given the parsed command line and the temporary
# directory: (name, check) pairs, in the order they run.
Checks = List[Tuple[str, Callable[[], None]]]


def main(program: str, make_checks: Callable[[argparse.Namespace, str], Checks]) -> int:
    """Runs the checks whose name contains --only; `program` names the script
    in the message of a SIGTERM."""
    parser = argparse.ArgumentParser()
    parser.add_argument("--rbplan-sim", required=True)
    parser.add_argument("--server-binary", required=True)
    parser.add_argument("--stubs", required=True, help="the generated Python stubs' folder")
    parser.add_argument("--only", default="", help="run the checks whose name contains this")
    args = parser.parse_args()
    os.environ["RBPLAN_PYTHON_STUBS"] = args.stubs
    sys.path.insert(0, args.stubs)

    def on_signal(signum, _frame):
        raise SystemExit(f"{program}: got signal {signum}")
    signal.signal(signal.SIGTERM, on_signal)

    with tempfile.TemporaryDirectory() as workdir:
        checks = make_checks(args, workdir)
        return run_named_checks([(name, check) for name, check in checks if args.only in name])
