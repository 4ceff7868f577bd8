#!/usr/bin/python3
"""Partitions (issue 26): a replica cut from Redis, a client cut from a replica, slow links.

    partition_test.py --rbplan-sim PATH --server-binary PATH --stubs DIR [--only NAME]

Makes its own network namespaces (tests/support/netns.py: one per replica,
each with a veth pair to this namespace; names and addresses carry this
process' id) and its own clusters in them (scripts/cluster.py: redis-server
and HAProxy here, an rbplan-server replica in each namespace). A cut is an
nftables drop rule in a replica's namespace; this kernel has no netem, so a
slow or broken link is the fault-injecting TCP proxy of
tests/support/fault_proxy.py between the replicas and Redis. Every check
plays seeded episodes with rbplan-sim and asserts that each episode equals
its undisturbed run on one in-memory server (actions, beliefs, rewards: no
world step applied twice, none lost once answered) and that the sim retried:

- replica cut from Redis: the replica serving the episode loses Redis
  mid-episode for 4 s; its calls fail with UNAVAILABLE (`session store
  redis://...`); within its --store-health-interval it reports gRPC health
  NOT_SERVING (rbplan_store_reachable 0), HAProxy marks it down, and the
  sim's retries resume the episode on another replica, which loads the
  session from Redis; healed, the replica reports SERVING and serves again;
- client cut from its replica: rbplan-sim talks to one replica directly and
  is cut from it for 3 s mid-episode, Run mode: the stream's watchdog fires,
  the sim retries and resumes the episode on its session, same replica;
- HAProxy cut from a replica: the replica serving the episode is cut from
  HAProxy (and its health checks) for 4 s: HAProxy marks it down within
  about a second and sends the session's calls (its own resends, or the
  sim's retries) to another replica, which loads the session from Redis and
  resumes the episode; the cut replica gets none meanwhile;
- slow link to Redis: every replica reaches Redis through the proxy with
  50 ms per chunk and 200 kB/s; steps are slower but the episodes equal;
- broken link to Redis: the proxy blackholes the link for 2 s, then resets
  every connection; the calls in between are UNAVAILABLE and retried.

Exits 77 (ctest's SKIP_RETURN_CODE) with the reason when network namespaces
cannot be made here. Every wait is bounded; namespaces, proxies and
processes are removed in finally blocks. Prints "N passed, 0 failed" last.
"""

from __future__ import annotations

import argparse
import os
import sys
import time
from typing import Callable, Dict, List, Sequence

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(os.path.dirname(HERE))
sys.path.insert(0, HERE)
sys.path.insert(0, os.path.join(ROOT, "tests", "support"))

import netns  # noqa: E402
import resilience_harness  # noqa: E402
from cluster_test import (  # noqa: E402  (also puts scripts/, tests/sim, tests/clients on the path)
    REPLICA_FLAGS, SIM_FLAGS, _calls, check_same_episodes, reference_run)
from cluster import Cluster  # noqa: E402
from fault_proxy import FaultProxy  # noqa: E402
from sim_resilience_test import SimProcess, read_csv, wait_for_episode_under_way  # noqa: E402

SKIP = 77
# Off loopback, so plaintext needs --insecure; /metrics on the namespace's
# address (reachable from here). A store call that gets no answer fails
# within 500 ms: before the sim's 2 s deadline, as UNAVAILABLE.
PARTITION_FLAGS = [*REPLICA_FLAGS, "--insecure", "--store-timeout=500ms"]
EPISODES = 3


def sim_flags(mode: str) -> List[str]:
    return [*SIM_FLAGS, f"--mode={mode}", f"--episodes={EPISODES}", "--seed=61"]


class References:
    """The undisturbed runs, one per mode, made once."""

    def __init__(self, args: argparse.Namespace, workdir: str):
        self.args, self.workdir = args, workdir
        self.runs: Dict[str, SimProcess] = {}

    def get(self, mode: str) -> SimProcess:
        if mode not in self.runs:
            self.runs[mode] = reference_run(self.args, self.workdir, f"partition_ref_{mode}",
                                            sim_flags(mode))
        return self.runs[mode]


class PartitionedCluster:
    """A Cluster whose replica i runs in namespace spaces[i]; with `proxied`,
    replica i reaches Redis through proxies[i] (a FaultProxy on its veth peer)."""

    def __init__(self, args: argparse.Namespace, spaces: netns.Namespaces, replicas: int = 3,
                 proxied: bool = False):
        self.spaces = [spaces.add(f"r{i}") for i in range(replicas)]
        self.cluster = Cluster(args.server_binary, replicas, server_args=PARTITION_FLAGS,
                               replica_hosts=[s.address for s in self.spaces],
                               replica_prefixes=[s.prefix for s in self.spaces],
                               redis_bind=[s.peer for s in self.spaces])
        redis = self.cluster.redis.port
        self.proxies: List[FaultProxy] = []
        if proxied:
            self.proxies = [FaultProxy((s.peer, 0), ("127.0.0.1", redis), lifetime=170)
                            for s in self.spaces]
            self.cluster.store_urls = [f"redis://{p.host_port}/0" for p in self.proxies]
        else:
            self.cluster.store_urls = [f"redis://{s.peer}:{redis}/0" for s in self.spaces]

    def __enter__(self) -> "PartitionedCluster":
        try:
            self.cluster.start()
        except BaseException:
            self.close()
            raise
        return self

    def __exit__(self, *_exc) -> None:
        self.close()

    def close(self) -> None:
        for proxy in self.proxies:
            proxy.close()
        self.cluster.stop()

    def updates(self) -> List[float]:
        """UpdateBelief calls each replica finished."""
        return [_calls(self.cluster, i, "UpdateBelief") for i in range(len(self.spaces))]

    def serving_replica(self, timeout: float = 10.0) -> int:
        """The replica the episode under way is updated on (whose count grows)."""
        deadline = time.monotonic() + timeout
        before = self.updates()
        while time.monotonic() < deadline:
            time.sleep(0.1)
            now = self.updates()
            grown = [i for i, (a, b) in enumerate(zip(before, now)) if b > a]
            if len(grown) == 1:
                return grown[0]
            before = now
        raise AssertionError(f"no single replica serving the episode within {timeout} s")

    def cut_serving_replica(self, from_redis: bool, seconds: float) -> Dict[str, object]:
        """Mid-episode, cuts the replica the episode is on from Redis, or else
        from its clients here (HAProxy: its calls and health checks come from
        the veth peer), for `seconds`; then heals. Returns the replica's index
        and the UpdateBelief counts half a second into the cut ("before": a
        call the replica had begun has ended, its answer dropped) and at its end."""
        wait_for_episode_under_way(self.cluster.proxy_address)
        index = self.serving_replica()
        space = self.spaces[index]
        if from_redis:
            space.cut(space.peer, self.cluster.redis.port)
        else:
            space.cut(space.peer, self.cluster.replica_ports[index], serving=True)
        print(f"replica {index} cut from {'Redis' if from_redis else 'HAProxy'}", flush=True)
        state: Dict[str, object] = {"index": index}
        try:
            time.sleep(0.5)
            state["before"] = self.updates()
            time.sleep(seconds - 0.5)
        finally:
            try:
                state["during"] = self.updates()
                if from_redis:
                    # Asked directly: this namespace still reaches the replica.
                    state["health_during"] = self.health(index)
                    state["reachable_during"] = self.cluster.replica_metric(
                        index, "rbplan_store_reachable")
            finally:
                space.heal()
        return state

    def health(self, index: int) -> int:
        """The replica's grpc.health.v1 status, asked directly (not through HAProxy)."""
        import rbplan_client as rb
        with rb.RbplanClient(self.cluster.replica_address(index), default_timeout=2.0) as client:
            return client.check_health()


def run_sim(args, workdir: str, name: str, address: str, mode: str,
            disturb, references: References, retried: bool = True) -> SimProcess:
    """Plays the episodes against `address` while disturb(sim) runs, then
    checks them against the undisturbed run (and, if `retried`, that the
    sim had to retry)."""
    reference = references.get(mode)
    sim = SimProcess(args.rbplan_sim, address, workdir, name, sim_flags(mode))
    try:
        disturb(sim)
        code = sim.wait(timeout=120)
    finally:
        sim.kill()
    stderr = sim.stderr_text()
    retries = stderr.count(": retry ")
    if os.environ.get("PARTITION_TEST_VERBOSE"):
        start = sim.lines[0][0] if sim.lines else 0.0
        for at, line in sim.stderr_lines():
            print(f"  [sim +{at - start:6.2f} s] {line}", flush=True)
    print(f"{name}: exit {code}, {retries} retries", flush=True)
    assert code == 0, (code, stderr[-4000:])
    assert retries >= 1 or not retried, stderr[-4000:]
    check_same_episodes(sim, reference, EPISODES)
    return sim


def run_with_cut(args, workdir: str, references: References, name: str, from_redis: bool,
                 retried: bool, seconds: float,
                 then: Callable[[PartitionedCluster, SimProcess, Dict], None]):
    """Three replicas behind HAProxy; the episode's replica cut for `seconds`
    (cut_serving_replica); then(parts, sim, state) checks more, cluster still up."""
    with netns.Namespaces("rp") as spaces, PartitionedCluster(args, spaces) as parts:
        state: Dict[str, object] = {}
        sim = run_sim(args, workdir, name, parts.cluster.proxy_address, "unary",
                      lambda _sim: state.update(parts.cut_serving_replica(from_redis, seconds)),
                      references, retried)
        then(parts, sim, state)


def replica_cut_from_redis(args, workdir: str, references: References) -> None:
    # 6 s: the replica notices within its store check (1 s, plus the 500 ms
    # store timeout), HAProxy within two failed health checks (1 s), the sim
    # within its next retry (up to 1 s) — with room for a slow (sanitized)
    # build to resume the episode elsewhere before the cut heals.
    run_with_cut(args, workdir, references, "redis_cut", True, True, 6.0, _moved_then_healed)


def _moved_then_healed(parts: PartitionedCluster, sim: SimProcess, state: Dict) -> None:
    from rbplan_client import health_pb2
    cluster = parts.cluster
    stderr = sim.stderr_text()
    assert "UNAVAILABLE" in stderr and "session store redis://" in stderr, stderr[-4000:]
    # Cut from the store, the replica said so through health, and the
    # episode went on elsewhere (asserted as for HAProxy's own cut).
    assert state["health_during"] == health_pb2.HealthCheckResponse.NOT_SERVING, state
    assert state["reachable_during"] == 0, state
    _moved_to_another(parts, sim, state, cut_replica_idle=False)
    # Healed, the replica reports SERVING within its check interval (1 s)
    # and serves again: a session of our own, written to Redis through it
    # and read back by another replica.
    index = state["index"]
    deadline = time.monotonic() + 10
    while parts.health(index) != health_pb2.HealthCheckResponse.SERVING:
        assert time.monotonic() < deadline, "the healed replica still reports NOT_SERVING"
        time.sleep(0.2)
    assert cluster.replica_metric(index, "rbplan_store_reachable") == 1
    import rbplan_client as rb
    config = rb.session_config(particles=30)
    with rb.RbplanClient(cluster.replica_address(index), default_timeout=5.0) as healed, \
            rb.RbplanClient(cluster.replica_address((index + 1) % 3),
                            default_timeout=5.0) as other:
        name = healed.create_session(config, session_id="after-the-cut").name
        assert other.get_session(name).name == name


def client_cut_from_replica(args, workdir: str, references: References) -> None:
    with netns.Namespaces("rp") as spaces, PartitionedCluster(args, spaces, replicas=1) as parts:
        cluster, space = parts.cluster, parts.spaces[0]
        port = cluster.replica_ports[0]

        def disturb(_sim: SimProcess) -> None:
            wait_for_episode_under_way(cluster.replica_address(0))
            space.cut(space.peer, port, serving=True)
            print("rbplan-sim cut from its replica", flush=True)
            try:
                time.sleep(3.0)
            finally:
                space.heal()

        # Directly to the replica, no HAProxy: a Run stream.
        run_sim(args, workdir, "client_cut", cluster.replica_address(0), "run", disturb,
                references)


def proxy_cut_from_replica(args, workdir: str, references: References) -> None:
    # HAProxy resends a call that got no answer (retry-on conn-failure,
    # shutdown-sessions on marking it down): the sim may not see the cut.
    run_with_cut(args, workdir, references, "proxy_cut", False, False, 4.0, _moved_to_another)


def _moved_to_another(parts: PartitionedCluster, _sim: SimProcess, state: Dict,
                      cut_replica_idle: bool = True) -> None:
    """The episode resumed on another replica during the cut, which loaded
    the session from Redis; with `cut_replica_idle`, the cut replica got no
    call after the first half second (HAProxy's cut: nothing reaches it).
    Cut from Redis, it still takes calls (and fails them) until its store
    check and HAProxy's health checks have run: not idle."""
    cluster = parts.cluster
    index, before, during = state["index"], state["before"], state["during"]
    others = [i for i in range(len(before)) if i != index]
    print(f"updates per replica before the cut {before}, at its end {during}", flush=True)
    if cut_replica_idle:
        assert during[index] == before[index], (before, during)
    # Resumed on another replica while the cut lasted, which loaded it from
    # Redis. Which one is HAProxy's hash's choice, and the sim's next
    # episodes may start meanwhile on a replica of their own (created there:
    # no load), so every other replica that took updates is asked.
    busy = [i for i in others if during[i] > before[i]]
    assert busy, (before, during)
    loads = {i: cluster.replica_metric(i, "rbplan_store_loads_total") for i in busy}
    assert sum(loads.values()) >= 1, (before, during, loads)


def slow_link_to_redis(args, workdir: str, references: References) -> None:
    with netns.Namespaces("rp") as spaces, \
            PartitionedCluster(args, spaces, proxied=True) as parts:
        def disturb(_sim: SimProcess) -> None:
            for proxy in parts.proxies:
                proxy.latency = 0.05
                proxy.bandwidth = 200_000

        started = time.monotonic()
        sim = run_sim(args, workdir, "slow_link", parts.cluster.proxy_address, "run", disturb,
                      references, retried=False)
        took = time.monotonic() - started
        slow = [float(s["call_ms"]) for s in _steps(sim)]
        fast = [float(s["call_ms"]) for s in _steps(references.get("run"))]
        print(f"slow link: {took:.1f} s; median call {_median(slow):.0f} ms "
              f"(undisturbed {_median(fast):.0f} ms)", flush=True)
        # Each step reads and writes Redis: at least two chunks of 50 ms.
        assert _median(slow) >= _median(fast) + 100, (_median(slow), _median(fast))


def broken_link_to_redis(args, workdir: str, references: References) -> None:
    with netns.Namespaces("rp") as spaces, \
            PartitionedCluster(args, spaces, proxied=True) as parts:
        def disturb(_sim: SimProcess) -> None:
            wait_for_episode_under_way(parts.cluster.proxy_address)
            for proxy in parts.proxies:
                proxy.blackhole = True
            try:
                time.sleep(2.0)
            finally:
                for proxy in parts.proxies:
                    proxy.blackhole = False
                    proxy.reset_all()

        sim = run_sim(args, workdir, "broken_link", parts.cluster.proxy_address, "unary",
                      disturb, references)
        assert "UNAVAILABLE" in sim.stderr_text(), sim.stderr_text()[-4000:]


def _steps(sim: SimProcess):
    return read_csv(sim.steps_csv)


def _median(values: Sequence[float]) -> float:
    ordered = sorted(values)
    return ordered[len(ordered) // 2] if ordered else 0.0


def checks(args: argparse.Namespace, workdir: str) -> resilience_harness.Checks:
    references = References(args, workdir)
    return [
        ("replica cut from redis", lambda: replica_cut_from_redis(args, workdir, references)),
        ("client cut from its replica",
         lambda: client_cut_from_replica(args, workdir, references)),
        ("haproxy cut from a replica", lambda: proxy_cut_from_replica(args, workdir, references)),
        ("slow link to redis", lambda: slow_link_to_redis(args, workdir, references)),
        ("broken link to redis", lambda: broken_link_to_redis(args, workdir, references)),
    ]


if __name__ == "__main__":
    reason = netns.unavailable()
    if reason is not None:
        print(f"SKIP: {reason}", flush=True)
        sys.exit(SKIP)
    sys.exit(resilience_harness.main("partition_test", checks))
