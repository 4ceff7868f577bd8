#!/usr/bin/python3
"""Goodput under overload (issue 12, item 2): capacity first, then 5x and 10x.

Starts rbplan-server (--workers=2, metrics on), measures its capacity with a
closed-loop rbplan-load at as many calls in flight as workers, then offers 5x
and 10x that in open loop (--rate) and in closed loop (5x, 10x the calls in
flight), and the 10x closed loop again from a client that backs off. For
each run it prints the goodput (plans answered OK per second, and its share
of the capacity; and the search iterations those plans ran per second, since
a plan that queued searches for what its deadline leaves), refusals, the server-side refusal latency
(p50/p99 of rbplan_refusal_latency_seconds over the run, interpolated within
Prometheus buckets) and the CPU the client and the server used, in cores,
from /proc. Not run by CI: a measurement, its numbers go to
docs/PERFORMANCE.md.

  /usr/bin/python3 scripts/measure_overload.py --build=build [--seconds=10]
"""
import argparse
import json
import os
import subprocess
import sys
import tempfile
import time
import urllib.request

CLOCK_TICKS = os.sysconf("SC_CLK_TCK")


def cpu_seconds(pid):
    """User + system CPU seconds of a process so far (its threads included)."""
    with open(f"/proc/{pid}/stat") as stat:
        fields = stat.read().rsplit(")", 1)[1].split()
    return (int(fields[11]) + int(fields[12])) / CLOCK_TICKS


def refusal_histogram(metrics_address):
    """{upper bound: cumulative count} of rbplan_refusal_latency_seconds."""
    text = urllib.request.urlopen(f"http://{metrics_address}/metrics", timeout=10).read().decode()
    buckets = {}
    for line in text.splitlines():
        if line.startswith("rbplan_refusal_latency_seconds_bucket"):
            bound = line.split('le="', 1)[1].split('"', 1)[0]
            buckets[float("inf") if bound == "+Inf" else float(bound)] = float(line.split()[-1])
    return buckets


def quantile(before, after, q):
    """The q-quantile (seconds) of what `after` counted beyond `before`."""
    bounds = sorted(after)
    counts = [after[b] - before.get(b, 0.0) for b in bounds]
    total = counts[-1] if counts else 0.0
    if total <= 0:
        return None
    target = q * total
    lower, below = 0.0, 0.0
    for bound, count in zip(bounds, counts):
        if count >= target:
            if bound == float("inf"):
                return lower
            return lower + (bound - lower) * (target - below) / max(count - below, 1e-12)
        lower, below = bound, count
    return lower


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("--build", default="build")
    parser.add_argument("--seconds", type=int, default=10)
    parser.add_argument("--budget-ms", type=int, default=20)
    parser.add_argument("--server-arg", action="append", default=[])
    args = parser.parse_args()
    server = subprocess.Popen(
        [f"{args.build}/server/rbplan-server", "--host=127.0.0.1", "--port=0", "--metrics-port=0",
         "--workers=2", *args.server_arg], stdout=subprocess.PIPE, text=True)
    try:
        address = server.stdout.readline().split()[-1]
        metrics = server.stdout.readline().split()[-1]
        out = tempfile.mkdtemp(prefix="rbplan-overload-")

        def load(name, *flags):
            report = os.path.join(out, name + ".json")
            command = [f"{args.build}/client/load/rbplan-load", f"--server={address}", "--mode=plan",
                       f"--budget={args.budget_ms}ms", f"--duration={args.seconds}s", "--warmup=2s",
                       "--format=json", f"--output={report}", *flags]
            histogram_before = refusal_histogram(metrics)
            server_cpu_before = cpu_seconds(server.pid)
            started = time.monotonic()
            client = subprocess.Popen(command)
            client_cpu = 0.0
            while client.poll() is None:
                try:
                    client_cpu = cpu_seconds(client.pid)
                except (FileNotFoundError, ProcessLookupError):
                    break
                time.sleep(0.1)
            client.wait()
            wall = time.monotonic() - started
            server_cpu = cpu_seconds(server.pid) - server_cpu_before
            histogram_after = refusal_histogram(metrics)
            with open(report) as f:
                result = json.load(f)
            p50 = quantile(histogram_before, histogram_after, 0.5)
            p99 = quantile(histogram_before, histogram_after, 0.99)
            server_side = result.get("server", {})
            return {
                "name": name,
                "goodput": result["accepted_per_sec"],
                "iterations_per_sec": result["accepted_per_sec"] *
                server_side.get("iterations_per_plan", 0.0),
                "search_p50_ms": server_side.get("search_ms", {}).get("p50"),
                "offered": result["requests_per_sec"],
                "refused": result["refused"],
                "failed": result["failed"],
                "status_codes": result.get("rpcs", {}),
                "refusal_p50_ms": None if p50 is None else 1e3 * p50,
                "refusal_p99_ms": None if p99 is None else 1e3 * p99,
                "client_cores": client_cpu / wall,
                "server_cores": server_cpu / wall,
            }

        capacity_run = load("capacity", "--concurrency=2", "--sessions=8")
        capacity = capacity_run["goodput"]
        runs = [capacity_run,
                load("5x-open", f"--rate={5 * capacity:.0f}", "--concurrency=64", "--sessions=128"),
                load("10x-open", f"--rate={10 * capacity:.0f}", "--concurrency=128",
                     "--sessions=256"),
                load("5x-closed", "--concurrency=10", "--sessions=40"),
                load("10x-closed", "--concurrency=20", "--sessions=80"),
                # The same offer from a client that backs off when refused.
                load("10x-closed-backoff", "--concurrency=20", "--sessions=80", "--max-retries=5",
                     "--retry-initial-backoff=10ms", "--retry-max-backoff=200ms")]
        search_capacity = capacity_run["iterations_per_sec"]
        print(f"capacity: {capacity:.1f} plans/s ({args.budget_ms} ms budget, 2 workers)")
        print("| run | offered calls/s | goodput plans/s | of capacity | search p50 ms "
              "| search iterations/s, of capacity | refused | failed "
              "| server refusal p50 / p99 ms | client cores | server cores |")
        print("|---|---|---|---|---|---|---|---|---|---|---|")
        for run in runs:
            refusal = ("–" if run["refusal_p50_ms"] is None
                       else f"{run['refusal_p50_ms']:.3f} / {run['refusal_p99_ms']:.3f}")
            print(f"| {run['name']} | {run['offered']:.1f} | {run['goodput']:.1f} | "
                  f"{100 * run['goodput'] / capacity:.0f} % | {run['search_p50_ms']:.1f} | "
                  f"{run['iterations_per_sec']:,.0f}, {100 * run['iterations_per_sec'] / search_capacity:.0f} % | "
                  f"{run['refused']} | {run['failed']} | "
                  f"{refusal} | {run['client_cores']:.2f} | {run['server_cores']:.2f} |")
        print(f"reports in {out}")
    finally:
        server.terminate()
        server.wait(timeout=60)
    return 0


if __name__ == "__main__":
    sys.exit(main())
