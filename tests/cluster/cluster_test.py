#!/usr/bin/python3
"""Three replicas behind HAProxy on one Redis (issue 13): failures cost retries, not episodes.

    cluster_test.py --rbplan-sim PATH --server-binary PATH --stubs DIR [--only NAME]

Starts its own clusters (scripts/cluster.py: redis-server, rbplan-server
replicas with --store=redis://..., HAProxy) on loopback:

- affinity: a session's calls all reach one replica (no replica ever has to
  load a session from Redis), and the sessions spread over the replicas;
- replica failover: 20 seeded episodes through the proxy while a replica is
  killed with SIGKILL and started again every ~2 s; every episode finishes,
  no step is lost or applied twice, and every episode equals its undisturbed
  run on a single in-memory server (actions, beliefs, rewards);
- Redis restarted: Redis killed with SIGKILL mid-run and started again on
  its append-only file: the calls in between get UNAVAILABLE and are retried,
  nothing acknowledged is lost, the episodes equal their undisturbed run;
- racing replicas: the same UpdateBelief (same expected_step) sent at once
  to two replicas: exactly one applies it and the other answers it as a
  replay; two different updates at once: exactly one applies;
- draining replica: a replica given SIGTERM answers gRPC health with
  NOT_SERVING while it drains; HAProxy's check (grpc.health.v1 in raw
  HTTP/2, docker/haproxy/rbplan.cfg) marks it down, so it gets no new call,
  and its sessions are served by the others.

Every wait is bounded. Prints "N passed, 0 failed" last.
"""

from __future__ import annotations

import argparse
import os
import random
import signal
import sys
import threading
import time
import urllib.request
from typing import List

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(os.path.dirname(HERE))
sys.path.insert(0, os.path.join(ROOT, "scripts"))
sys.path.insert(0, os.path.join(ROOT, "tests", "sim"))
sys.path.insert(0, os.path.join(ROOT, "tests", "clients"))
sys.path.insert(0, os.path.join(ROOT, "tests", "support"))
sys.path.insert(0, os.path.join(ROOT, "client", "python"))

import resilience_harness  # noqa: E402
from cluster import Cluster  # noqa: E402
from sim_resilience_test import (  # noqa: E402
    SimProcess, check_episodes, read_csv, strip, wait_for_episode_under_way)
from with_server import Server  # noqa: E402

REPLICA_FLAGS = ["--workers=1", "--drain-delay=0", "--shutdown-grace=1s"]
# Plans of some tens of ms (an iteration cap: repeatable), so that replicas
# die in the middle of episodes; generous retries, since a replica's death
# and Redis' restart each cost a second or two.
SIM_FLAGS = ["--iterations=6000", "--particles=50", "--progress=false", "--deadline=2s",
             "--max_retries=20", "--retry_initial_backoff=100ms", "--retry_max_backoff=1s"]


def reference_run(args: argparse.Namespace, workdir: str, name: str, flags: List[str]):
    """The undisturbed episodes, on one in-memory server."""
    server = Server(args.server_binary, ["--metrics-port=-1", "--workers=1", "--drain-delay=0"],
                    30.0)
    try:
        server.wait_listening()
        sim = SimProcess(args.rbplan_sim, server.address, workdir, name, flags)
        code = sim.wait(timeout=300)
        assert code == 0, (code, sim.stderr_text())
        return sim
    finally:
        server.stop()


def check_same_episodes(sim: SimProcess, reference: SimProcess, episodes_expected: int) -> None:
    steps, episodes = read_csv(sim.steps_csv), read_csv(sim.episodes_csv)
    ref_steps, ref_episodes = read_csv(reference.steps_csv), read_csv(reference.episodes_csv)
    assert len(episodes) == episodes_expected, episodes
    assert all(e["error"] == "" for e in episodes), [e for e in episodes if e["error"]]
    check_episodes(steps, episodes)
    assert strip(steps) == strip(ref_steps), "the disturbed run's steps differ from the reference"
    assert strip(episodes) == strip(ref_episodes), (episodes, ref_episodes)
    assert {s["update"] for s in steps} <= {"applied", "replayed"}, steps


def affinity(args: argparse.Namespace, workdir: str) -> None:
    cluster = Cluster(args.server_binary, 3, server_args=REPLICA_FLAGS)
    cluster.start()
    try:
        flags = ["--iterations=500", "--particles=30", "--progress=false", "--episodes=8",
                 "--seed=5", "--mode=run"]
        sim = SimProcess(args.rbplan_sim, cluster.proxy_address, workdir, "affinity", flags)
        code = sim.wait(timeout=120)
        assert code == 0, (code, sim.stderr_text())
        loads = [cluster.replica_metric(i, "rbplan_store_loads_total") for i in range(3)]
        print(f"store loads per replica: {loads}", flush=True)
        assert sum(loads) == 0, loads
        # Each session's stream ran on one replica; 8 sessions hashed over 3
        # replicas land on one alone with probability 3 / 3^8.
        used = [i for i in range(3) if _served_runs(cluster, i) > 0]
        assert len(used) >= 2, used
    finally:
        cluster.stop()


def _served_runs(cluster: Cluster, index: int) -> float:
    """How many Run streams one replica finished."""
    try:
        url = f"http://127.0.0.1:{cluster.metrics_ports[index]}/metrics"
        with urllib.request.urlopen(url, timeout=5) as response:
            text = response.read().decode()
        return sum(float(line.split()[-1]) for line in text.splitlines()
                   if line.startswith('rbplan_rpcs_total{') and 'method="Run"' in line)
    except OSError:
        return 0.0


def replica_failover(args: argparse.Namespace, workdir: str, mode: str, episodes: int) -> None:
    flags = [*SIM_FLAGS, f"--mode={mode}", f"--episodes={episodes}", "--seed=21"]
    reference = reference_run(args, workdir, f"failover_ref_{mode}", flags)
    cluster = Cluster(args.server_binary, 3, server_args=REPLICA_FLAGS)
    cluster.start()
    stop = threading.Event()
    kills: List[int] = []
    errors: List[BaseException] = []

    def killer() -> None:
        chooser = random.Random(7)
        try:
            while not stop.wait(1.5):
                index = chooser.randrange(3)
                cluster.kill_replica(index)
                kills.append(index)
                if stop.wait(0.7):
                    cluster.start_replica(index)
                    break
                cluster.start_replica(index)
        except BaseException as error:  # reported after the run
            errors.append(error)

    thread = threading.Thread(target=killer, daemon=True)
    try:
        sim = SimProcess(args.rbplan_sim, cluster.proxy_address, workdir, f"failover_{mode}",
                         flags)
        thread.start()
        code = sim.wait(timeout=300)
        stop.set()
        thread.join(timeout=60)
        stderr = sim.stderr_text()
        assert not errors, errors
        print(f"{len(kills)} replica kills during the run; "
              f"{stderr.count(': retry ')} retries", flush=True)
        assert code == 0, (code, stderr[-4000:])
        assert len(kills) >= 3, kills
        check_same_episodes(sim, reference, episodes)
    finally:
        stop.set()
        thread.join(timeout=60)
        cluster.stop()


def redis_restarted(args: argparse.Namespace, workdir: str) -> None:
    flags = [*SIM_FLAGS, "--mode=unary", "--episodes=6", "--seed=33"]
    reference = reference_run(args, workdir, "redis_ref", flags)
    cluster = Cluster(args.server_binary, 3, server_args=REPLICA_FLAGS)
    cluster.start()
    try:
        sim = SimProcess(args.rbplan_sim, cluster.proxy_address, workdir, "redis", flags)
        # In the middle of an episode (ListSessions through the proxy: every
        # replica lists what Redis holds).
        wait_for_episode_under_way(cluster.proxy_address)
        cluster.redis.kill()
        time.sleep(1.5)
        cluster.redis.start()
        code = sim.wait(timeout=300)
        stderr = sim.stderr_text()
        assert code == 0, (code, stderr[-4000:])
        assert "UNAVAILABLE" in stderr and "session store redis://" in stderr, stderr[-4000:]
        check_same_episodes(sim, reference, 6)
    finally:
        cluster.stop()


def racing_replicas(args: argparse.Namespace) -> None:
    import rbplan_client as rb
    cluster = Cluster(args.server_binary, 2, server_args=REPLICA_FLAGS)
    cluster.start()
    try:
        with rb.RbplanClient(cluster.replica_address(0), default_timeout=10.0) as one, \
                rb.RbplanClient(cluster.replica_address(1), default_timeout=10.0) as two:
            config = rb.session_config(particles=200)
            session = one.create_session(config, session_id="race").name
            observation = [5.0, 0.1, 5.0, 0.2, 5.0, 0.3, 5.0, 0.4]
            for step in range(10):
                same = step % 2 == 0
                barrier = threading.Barrier(2)
                answers: List = [None, None]

                def send(index: int, client) -> None:
                    obs = observation if same else [v + 0.01 * index for v in observation]
                    barrier.wait(timeout=10)
                    try:
                        answers[index] = client.update_belief(session, 1, obs, expected_step=step)
                    except rb.RbplanError as error:
                        answers[index] = error

                threads = [threading.Thread(target=send, args=(i, c))
                           for i, c in enumerate((one, two))]
                for t in threads:
                    t.start()
                for t in threads:
                    t.join(timeout=30)
                applied = [a for a in answers if not isinstance(a, Exception) and not a.replayed]
                assert len(applied) == 1, (step, answers)
                other = next(a for a in answers if a is not applied[0])
                if same:
                    # The loser read the winner's step and answered the replay.
                    assert not isinstance(other, Exception) and other.replayed, (step, other)
                else:
                    assert isinstance(other, Exception), (step, other)
                    assert other.code.name == "FAILED_PRECONDITION", (step, other)
                # Exactly one step more, whichever replica is asked.
                assert one.get_session(session).step == step + 1
                assert two.get_session(session).step == step + 1
    finally:
        cluster.stop()


def _calls(cluster: Cluster, index: int, method: str) -> float:
    """How many calls of `method` one replica finished."""
    url = f"http://{cluster.replica_hosts[index]}:{cluster.metrics_ports[index]}/metrics"
    with urllib.request.urlopen(url, timeout=5) as response:
        text = response.read().decode()
    return sum(float(line.split()[-1]) for line in text.splitlines()
               if line.startswith("rbplan_rpcs_total{") and f'method="{method}"' in line)


def draining_replica(args: argparse.Namespace) -> None:
    import rbplan_client as rb
    # A long drain: the replica serves (and answers NOT_SERVING) throughout.
    flags = ["--workers=1", "--drain-delay=30s", "--shutdown-grace=1s"]
    cluster = Cluster(args.server_binary, 3, server_args=flags)
    cluster.start()
    try:
        with rb.RbplanClient(cluster.proxy_address, default_timeout=10.0) as client:
            config = rb.session_config(particles=30)
            names = [client.create_session(config, session_id=f"drain-{i}").name
                     for i in range(24)]
            for name in names:
                client.get_session(name)
            before = _calls(cluster, 0, "GetSession")
            # 24 sessions hashed over 3 replicas miss one with probability 3 (2/3)^24.
            assert before > 0, "no session reached replica 0"
            cluster.replicas[0].process.send_signal(signal.SIGTERM)
            # Checked every 500 ms, down after two misses: until a pass over
            # every session sends it nothing (bounded).
            deadline = time.monotonic() + 10.0
            while True:
                start = _calls(cluster, 0, "GetSession")
                for name in names:
                    client.get_session(name)
                if _calls(cluster, 0, "GetSession") == start:
                    break
                assert time.monotonic() < deadline, "replica 0 still got calls 10 s into its drain"
                time.sleep(0.2)
            during = _calls(cluster, 0, "GetSession")
            for _ in range(3):
                for name in names:
                    assert client.get_session(name).name == name
            after = _calls(cluster, 0, "GetSession")
            print(f"replica 0: {before:.0f} calls before its drain, {after - during:.0f} "
                  f"of {3 * len(names)} while draining", flush=True)
            assert after == during, (during, after)
    finally:
        # Every replica drains 30 s on its first signal: the first here, so
        # that the stop's is the second, which cuts the drain short.
        for replica in cluster.replicas[1:]:
            if replica is not None and replica.process.poll() is None:
                replica.process.send_signal(signal.SIGTERM)
        cluster.stop()


def checks(args: argparse.Namespace, workdir: str) -> resilience_harness.Checks:
    return [
        ("affinity", lambda: affinity(args, workdir)),
        ("racing replicas", lambda: racing_replicas(args)),
        ("draining replica", lambda: draining_replica(args)),
        ("replica failover, run mode", lambda: replica_failover(args, workdir, "run", 20)),
        ("replica failover, unary mode", lambda: replica_failover(args, workdir, "unary", 20)),
        ("redis restarted", lambda: redis_restarted(args, workdir)),
    ]


if __name__ == "__main__":
    sys.exit(resilience_harness.main("cluster_test", checks))
