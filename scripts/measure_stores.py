#!/usr/bin/python3
"""What a durable store costs (issue 13): latency per step and steps/s.

    /usr/bin/python3 scripts/measure_stores.py [--build=build] [--seconds=10]

1. Added latency per step: one rbplan-server (--workers=2) per store —
   memory, sqlite (fsync per commit), sqlite --store-sync=false, redis
   (append-only, fsync per write) — and one rbplan-load --mode=step client
   with one call in flight (UpdateBelief, then a 5 ms Plan): the
   UpdateBelief latency p50/p99 (the step that is written to the store)
   and the Plan's (read: a version check per call).
2. Steps/s: the same client with 8 calls in flight and 2 ms plans, against
   one server on memory and on Redis, and through HAProxy against 1 and 3
   replicas on one Redis (scripts/cluster.py, --workers=1 each).

Everything on this machine's cores, the client included: the figures say
what the store and the proxy add, not what several machines would serve.
Not run by CI; the numbers go to docs/PERFORMANCE.md and docs/SCALING.md.
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile
from typing import Dict, List

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(HERE)
sys.path.insert(0, HERE)
sys.path.insert(0, os.path.join(ROOT, "tests", "clients"))

from cluster import Cluster, Redis  # noqa: E402
from with_server import Server  # noqa: E402


def load(build: str, address: str, seconds: float, concurrency: int, budget: str) -> Dict:
    command = [os.path.join(build, "client", "load", "rbplan-load"), f"--server={address}",
               "--mode=step", f"--concurrency={concurrency}", f"--sessions={concurrency}",
               f"--duration={seconds:g}s", "--warmup=2s", f"--budget={budget}",
               "--deadline_margin=2s", "--format=json", f"--connections={min(2, concurrency)}"]
    out = subprocess.run(command, capture_output=True, text=True, timeout=seconds + 120)
    if out.returncode not in (0, 3):
        raise RuntimeError(f"rbplan-load failed ({out.returncode}): {out.stderr[-2000:]}")
    return json.loads(out.stdout)


def rpc_latency(report: Dict, method: str) -> str:
    rpc = report["rpcs"].get(method)
    if rpc is None:
        return "-"
    latency = rpc["latency_ms"]
    return f"{latency['p50']:.3f} / {latency['p99']:.3f}"


def main() -> int:
    parser = argparse.ArgumentParser()
    parser.add_argument("--build", default=os.path.join(ROOT, "build"))
    parser.add_argument("--seconds", type=float, default=10.0)
    args = parser.parse_args()
    server_binary = os.path.join(args.build, "server", "rbplan-server")

    with tempfile.TemporaryDirectory() as folder:
        redis = Redis(folder)
        redis.start()
        stores = {
            "memory": "memory",
            "sqlite (fsync per commit)": f"sqlite:{folder}/full.db",
            "sqlite --store-sync=false": f"sqlite:{folder}/normal.db",
            "redis (appendfsync always)": f"redis://127.0.0.1:{redis.port}/0",
        }
        rows: List[str] = []
        throughput: List[str] = []
        try:
            for label, store in stores.items():
                flags = ["--metrics-port=-1", "--workers=2", f"--store={store}"]
                if "sync=false" in label:
                    flags.append("--store-sync=false")
                server = Server(server_binary, flags, 30.0)
                try:
                    server.wait_listening()
                    one = load(args.build, server.address, args.seconds, 1, "5ms")
                    rows.append(f"| {label} | {rpc_latency(one, 'UpdateBelief')} | "
                                f"{rpc_latency(one, 'Plan')} | {one['accepted_per_sec']:.1f} |")
                    if label in ("memory", "redis (appendfsync always)"):
                        many = load(args.build, server.address, args.seconds, 8, "2ms")
                        throughput.append(f"| one server, {label} | "
                                          f"{many['accepted_per_sec']:.1f} | "
                                          f"{rpc_latency(many, 'UpdateBelief')} |")
                finally:
                    server.stop()
        finally:
            redis.stop()

        for replicas in (1, 3):
            cluster = Cluster(server_binary, replicas, server_args=["--workers=1",
                                                                    "--metrics-port=-1"])
            cluster.start()
            try:
                many = load(args.build, cluster.proxy_address, args.seconds, 8, "2ms")
                throughput.append(f"| HAProxy + {replicas} replica(s) on Redis | "
                                  f"{many['accepted_per_sec']:.1f} | "
                                  f"{rpc_latency(many, 'UpdateBelief')} |")
            finally:
                cluster.stop()

    print("| store | UpdateBelief p50 / p99 ms | Plan (5 ms) p50 / p99 ms | steps/s |")
    print("|---|---|---|---|")
    print("\n".join(rows))
    print()
    print("| topology | steps/s (8 in flight, 2 ms plans) | UpdateBelief p50 / p99 ms |")
    print("|---|---|---|")
    print("\n".join(throughput))
    return 0


if __name__ == "__main__":
    sys.exit(main())
