#!/usr/bin/python3
"""One noisy principal at 10x its quota beside a quiet one (issue 14, item 4).

    /usr/bin/python3 scripts/measure_quotas.py [--build=build] [--seconds=10]

Starts rbplan-server (--workers=2, --auth-tokens with principals "noisy" and
"quiet"), then two rbplan-load clients at once, each with its own token:
"noisy" offers 10x its plan quota in open loop (--rate), "quiet" half of
its quota; both 20 ms budgets, 30 ms deadlines.
Runs it with --principal-plans-per-second and without (fair shares only),
and prints for each principal: plans answered, refused (and by what),
deadline misses, p50/p99. Not run by CI; the numbers go to docs/SECURITY.md.
"""

from __future__ import annotations

import argparse
import hashlib
import json
import os
import subprocess
import sys
import tempfile
from typing import Dict, List

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(HERE)
sys.path.insert(0, os.path.join(ROOT, "tests", "clients"))

from with_server import Server  # noqa: E402

QUOTA = 20.0  # plans per second per principal


def start_load(build: str, address: str, token: str, seconds: float, extra: List[str]):
    command = [os.path.join(build, "client", "load", "rbplan-load"), f"--server={address}",
               f"--token={token}", "--mode=plan", "--budget=20ms", "--deadline_margin=10ms",
               f"--duration={seconds:g}s", "--warmup=2s", "--format=json", *extra]
    return subprocess.Popen(command, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)


def summary(report: Dict) -> str:
    codes = report.get("status_codes", {})
    latency = report["latency_ms"]
    return (f"{report['ok']} OK ({report['accepted_per_sec']:.1f}/s), "
            f"{report['refused']} refused, "
            f"{codes.get('DEADLINE_EXCEEDED', 0)} deadline exceeded, "
            f"p50 {latency['p50']:.1f} ms, p99 {latency['p99']:.1f} ms")


def main() -> int:
    parser = argparse.ArgumentParser()
    parser.add_argument("--build", default=os.path.join(ROOT, "build"))
    parser.add_argument("--seconds", type=float, default=10.0)
    args = parser.parse_args()
    with tempfile.TemporaryDirectory() as folder:
        tokens = os.path.join(folder, "tokens.json")
        with open(tokens, "w") as out:
            json.dump({"tokens": [
                {"sha256": hashlib.sha256(b"noisy-token").hexdigest(), "principal": "noisy"},
                {"sha256": hashlib.sha256(b"quiet-token").hexdigest(), "principal": "quiet"},
            ]}, out)
        for label, quota_flags in (
                ("fair shares only", []),
                (f"--principal-plans-per-second={QUOTA:g}",
                 [f"--principal-plans-per-second={QUOTA:g}"])):
            server = Server(os.path.join(args.build, "server", "rbplan-server"),
                            ["--metrics-port=-1", "--workers=2", f"--auth-tokens={tokens}",
                             *quota_flags], 30.0)
            try:
                server.wait_listening()
                noisy = start_load(args.build, server.address, "noisy-token", args.seconds,
                                   [f"--rate={10 * QUOTA:g}", "--concurrency=8"])
                quiet = start_load(args.build, server.address, "quiet-token", args.seconds,
                                   [f"--rate={QUOTA / 2:g}", "--concurrency=2"])
                results = {}
                for name, process in (("noisy", noisy), ("quiet", quiet)):
                    out, err = process.communicate(timeout=args.seconds + 120)
                    if process.returncode not in (0, 3):
                        raise RuntimeError(f"{name}: rbplan-load {process.returncode}: {err}")
                    results[name] = json.loads(out)
                print(f"{label}:")
                print(f"  noisy (offers {10 * QUOTA:g}/s): {summary(results['noisy'])}")
                print(f"  quiet (offers {QUOTA / 2:g}/s): {summary(results['quiet'])}")
                examples = results["noisy"].get("error_examples", {})
                if "RESOURCE_EXHAUSTED" in examples:
                    print(f"  noisy refused with: {examples['RESOURCE_EXHAUSTED'][:160]}")
            finally:
                server.stop()
    return 0


if __name__ == "__main__":
    sys.exit(main())
