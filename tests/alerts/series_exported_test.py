#!/usr/bin/python3
"""Every rbplan_* series the alert rules use is one rbplan-server exports.

    series_exported_test.py --server-binary PATH --rbplan PATH --rules deploy/prometheus/rbplan-rules.yml

Starts the server on free loopback ports (gRPC and metrics), makes one
failing call with the rbplan CLI (so the labelled call counters have a
sample), reads /metrics, and checks each metric name in the rules' exprs
(histograms by their _bucket/_count series) against it, and the labels the
rules group by (method, code) on the call counters. A renamed metric would
leave an alert silent for ever; this fails instead. Bounded: every wait has
a timeout, and the server is stopped (SIGKILL if SIGTERM does not do) when
done.
"""

from __future__ import annotations

import argparse
import re
import select
import signal
import subprocess
import sys
import time
import urllib.request

import yaml


def read_line(process: subprocess.Popen, timeout: float) -> str:
    deadline = time.monotonic() + timeout
    line = b""
    while not line.endswith(b"\n"):
        remaining = deadline - time.monotonic()
        if remaining <= 0:
            raise RuntimeError("the server printed no address in time")
        ready, _, _ = select.select([process.stdout], [], [], remaining)
        if ready:
            chunk = process.stdout.read1(1) if hasattr(process.stdout, "read1") else \
                process.stdout.read(1)
            if not chunk:
                raise RuntimeError(f"the server exited ({process.poll()})")
            line += chunk
    return line.decode().strip()


def main() -> int:
    parser = argparse.ArgumentParser()
    parser.add_argument("--server-binary", required=True)
    parser.add_argument("--rbplan", required=True)
    parser.add_argument("--rules", required=True)
    args = parser.parse_args()

    with open(args.rules) as f:
        rules = yaml.safe_load(f)
    exprs = [rule["expr"] for group in rules["groups"] for rule in group["rules"]]
    used = sorted({name for expr in exprs for name in re.findall(r"\brbplan_[a-z_]+", expr)})
    if not used:
        print("FAILED: the rules use no rbplan_ series")
        return 1

    process = subprocess.Popen([args.server_binary, "--host", "127.0.0.1", "--port", "0",
                                "--metrics-port", "0", "--workers", "1"],
                               stdout=subprocess.PIPE, stderr=subprocess.DEVNULL,
                               stdin=subprocess.DEVNULL)
    try:
        grpc_line = read_line(process, 20)
        metrics_line = read_line(process, 20)
        match = re.search(r"metrics on (\S+):(\d+)", metrics_line)
        if not match:
            print(f"FAILED: second line {metrics_line!r} names no metrics address")
            return 1
        print(f"server: {grpc_line}; {metrics_line}")
        url = f"http://{match.group(1)}:{match.group(2)}/metrics"
        # A GetSession of a session that is not there is counted (NOT_FOUND):
        # it gives rbplan_rpcs_total and rbplan_rpc_errors_total a sample.
        address = grpc_line.split()[-1]
        done = subprocess.run([args.rbplan, f"--server={address}", "--deadline=10s", "get",
                               "sessions/not-there"], capture_output=True, text=True, timeout=30)
        if "NOT_FOUND" not in done.stderr:
            print(f"FAILED: rbplan get answered {done.returncode}: {done.stderr}")
            return 1
        body = urllib.request.urlopen(url, timeout=10).read().decode()
    finally:
        process.send_signal(signal.SIGTERM)
        try:
            process.wait(timeout=15)
        except subprocess.TimeoutExpired:
            process.kill()
            process.wait(timeout=10)

    exported = set(re.findall(r"^# TYPE (\S+) ", body, re.MULTILINE))
    missing = []
    for name in used:
        family = re.sub(r"_(bucket|count|sum)$", "", name)
        if name not in exported and family not in exported:
            missing.append(name)
    for name in used:
        print(f"{'ok' if name not in missing else 'MISSING'}: {name}")
    if missing:
        print(f"FAILED: the rules use series the server does not export: {missing}")
        return 1
    call = re.search(r'^rbplan_rpc_errors_total\{[^}]*code="NOT_FOUND"[^}]*\}', body, re.MULTILINE)
    if not call or 'method="GetSession"' not in call.group(0):
        print("FAILED: rbplan_rpc_errors_total has no sample with the method and code labels the "
              "rules group by")
        return 1
    print(f"all {len(used)} series the rules use are exported")
    return 0


if __name__ == "__main__":
    sys.exit(main())
