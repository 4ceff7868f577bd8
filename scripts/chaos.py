#!/usr/bin/python3
"""A chaos run (issue 26): every fault at random for a bounded time, then the history checked.

    scripts/chaos.py [--duration=60] [--seed=1] [--json=FILE] [--kinds=K1,K2]
                     [--server-binary build/server/rbplan-server]
                     [--rbplan-sim build/sim/rbplan-sim] [--stubs build/client/python]
                     [--run-robots=2] [--unary-robots=2] [--keep-workdir]

Starts, as plain processes on loopback (scripts/cluster.py):

- Redis with Sentinel: a master redis-server, one replica of it and three
  redis-sentinel processes (quorum two), every Redis append-only with
  `appendfsync always`;
- three rbplan-server replicas with --store=redis-sentinel://... and
  --store-wait-replicas=1, so that a step is acknowledged only once the
  Redis replica has it too: a failover that promotes the replica cannot lose
  an acknowledged step (docs/SCALING.md, "Redis for production");
- HAProxy (docker/haproxy/rbplan.cfg) in front, reaching each replica
  through a fault-injecting TCP proxy (tests/support/fault_proxy.py);
- robots: rbplan-sim processes, some in Run (streaming) mode, some in unary
  mode, each playing seeded episodes, a few at a time, until the duration
  ends (retries configured to ride out every fault below).

For --duration seconds it injects faults one after another, chosen by a
random.Random(--seed) from a shuffled deck (so that every kind comes up in
every round of the deck), each healed before the next:

- replica_kill: SIGKILL a replica, start it again 0.3-2 s later;
- replica_restart: SIGTERM a replica (a graceful stop), start it again;
- replica_freeze: SIGSTOP a replica for 1-3 s (a stalled process: its
  health checks time out, HAProxy marks it down), then SIGCONT;
- redis_failover: SIGKILL the Redis master; the Sentinels promote the
  replica; the old master is started again as the new master's replica and
  synced, so that a later failover is possible;
- sentinel_restart: SIGKILL a Sentinel, start it again on its own file;
- haproxy_restart: SIGKILL HAProxy (every client connection cut), start it again;
- link_blackhole / link_reset / link_slow: the link from HAProxy to one
  replica drops every byte for 1-3 s (then every connection reset), is reset,
  or gets 50 ms per chunk and 100 kB/s for 2-4 s;
- redis_clients_killed: CLIENT KILL TYPE normal on the master (every
  replica's connection to Redis reset);
- redis_stall: CLIENT PAUSE WRITE on the master for 0.5-1.5 s (every write
  waits; beyond --store-timeout it is UNAVAILABLE).

Network namespaces (tests/support/netns.py) are not used: the Sentinels
hand every client the master's own loopback address, which a replica in a
namespace could not reach; the links are cut with the TCP proxy instead,
which needs no root.

Then it checks the history (check_history): every episode equal to its
undisturbed run, step row for step row (the same seeds played on one
in-memory server: actions, beliefs, rewards), which holds only if every
world step was applied exactly once and no acknowledged step was lost; and,
from the server side, each episode's session (kept by rbplan-sim
--keep_sessions) read back from every replica as soon as its robot's batch
ends, faults or not, and then deleted: its step must equal the steps its
robot had confirmed (more: a step applied twice; fewer or gone: a step
lost). It
prints the faults by kind, episodes and steps played, steps lost and
doubled, and the step latency (the time between a robot's consecutive step
confirmations, retries and back-off included: rbplan-sim --log_steps, timed
as its lines arrive) overall and during faults (from a fault's start to
FAULT_WINDOW_S after its end). Exit 0 when the history holds, 1 on any
violation, 2 when the run itself could not be made (a process that would not
start, a failover Sentinel did not perform).

Every wait is bounded; every child gets PR_SET_PDEATHSIG and dies with this
process.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import random
import shutil
import signal
import subprocess
import sys
import tempfile
import threading
import time
from dataclasses import dataclass, field
from typing import Dict, List, Optional, Sequence, Tuple

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(HERE)
for folder in (HERE, os.path.join(ROOT, "tests", "sim"), os.path.join(ROOT, "tests", "clients"),
               os.path.join(ROOT, "tests", "support"), os.path.join(ROOT, "client", "python")):
    if folder not in sys.path:
        sys.path.insert(0, folder)

from cluster import Cluster, SentinelRedis  # noqa: E402
from fault_proxy import FaultProxy  # noqa: E402
from sim_resilience_test import SimProcess, read_csv, strip  # noqa: E402
from with_server import Server  # noqa: E402

# --store-wait-replicas=1: a write is acknowledged once the Redis replica has
# it, so the promotion of that replica loses nothing acknowledged. A replica
# stopped with SIGTERM keeps the defaults: NOT_SERVING for 3 s
# (--drain-delay), well past HAProxy's two missed checks 500 ms apart, then
# 5 s of grace for its calls. A call that reaches it as the drain ends, or is
# still queued when the grace ends, is answered CANCELLED, which clients do
# not retry: a 1 s drain failed three episodes of a 10-minute run so (see
# docs/SCALING.md, "Chaos"). A store
# call that gets no answer fails within a second (--store-timeout), before
# the robots' 2 s deadline, as UNAVAILABLE. The robots' sessions outlive
# their episodes until they are read back (--keep_sessions): the limits
# leave room for them.
REPLICA_FLAGS = ["--workers=1",
                 "--store-wait-replicas=1", "--store-wait-timeout=500ms", "--store-timeout=1s",
                 "--max-sessions=100000", "--session-memory-budget-mib=65536",
                 "--session-idle-ttl=6h"]
# Plans of some tens of ms (an iteration cap: repeatable); retries enough to
# ride out a failover (a second to notice, a second or two to promote) or a
# blackholed link (HAProxy marks the replica down within about a second).
SIM_FLAGS = ["--iterations=6000", "--particles=50", "--progress=false", "--deadline=2s",
             "--max_retries=40", "--retry_initial_backoff=100ms", "--retry_max_backoff=1s"]
# The chaos run's robots also keep their sessions and log each confirmation.
CHAOS_SIM_FLAGS = ["--keep_sessions", "--log_steps"]
# A step is "during a fault" when its interval overlaps [fault start, fault
# end + FAULT_WINDOW_S]: what a fault costs shows in the seconds after it.
FAULT_WINDOW_S = 3.0
# How long a read back of a session's step is retried on one replica (a
# replica being restarted, or Redis failing over, answers nothing meanwhile).
READ_BACK_S = 20.0
# Seeds of robot r start at seed * SEED_STRIDE + r * ROBOT_STRIDE + 1, so
# that no two robots (or two runs of different --seed) play the same episode.
SEED_STRIDE, ROBOT_STRIDE = 10_000_000, 1_000_000
# Sentinel tries a failover of one master name again only after twice its
# failover-timeout (4 s in scripts/cluster.py's Sentinel).
MIN_FAILOVER_GAP_S = 12.0
DECK = ["replica_kill", "replica_kill", "replica_restart", "replica_freeze", "redis_failover",
        "sentinel_restart",
        "haproxy_restart", "link_blackhole", "link_reset", "link_slow", "redis_clients_killed",
        "redis_stall"]

EXIT_VIOLATION, EXIT_HARNESS = 1, 2


# ---- the history and its check (pure: tests/cluster/chaos_check_test.py) ----

@dataclass
class Episode:
    """One episode as a robot played it: its row of the episodes CSV and its
    rows of the steps CSV."""
    world_seed: str
    row: Dict[str, str]
    steps: List[Dict[str, str]]

    @property
    def session(self) -> str:
        return self.row["session"]


# Columns that name where a row sits in its run, not what happened.
POSITION = {"episode"}


def episodes_of(steps: List[Dict[str, str]], episodes: List[Dict[str, str]]) -> List[Episode]:
    """Joins one sim run's two CSVs into its episodes."""
    by_index: Dict[str, List[Dict[str, str]]] = {}
    for step in steps:
        by_index.setdefault(step["episode"], []).append(step)
    return [Episode(e["world_seed"], e, by_index.get(e["episode"], [])) for e in episodes]


def _comparable(rows: List[Dict[str, str]]) -> List[Dict[str, str]]:
    return [{k: v for k, v in row.items() if k not in POSITION} for row in strip(rows)]


@dataclass
class Verdict:
    episodes: int = 0
    steps: int = 0  # step rows played (each a world step the robot confirmed)
    replayed: int = 0  # confirmed as a replay: the retry of a step already applied
    failed: List[str] = field(default_factory=list)  # episodes that ended in an error
    diverged: List[str] = field(default_factory=list)  # not equal to the undisturbed run
    missing_reference: List[str] = field(default_factory=list)
    steps_lost: int = 0
    steps_doubled: int = 0
    problems: List[str] = field(default_factory=list)  # every violation, in words

    @property
    def ok(self) -> bool:
        return not self.problems


def check_history(played: Sequence[Episode], reference: Dict[str, Episode],
                  server_steps: Dict[str, Optional[Sequence[int]]]) -> Verdict:
    """played: every episode of the chaos run; reference: the undisturbed
    episodes by world seed; server_steps: each session's step as each replica
    read it back at the end (None: the session is gone).

    Client side, an episode must have steps 1..n once each (a repeated step
    number is a step doubled, a gap a step lost) and equal its undisturbed
    run row for row; server side, its session's step must equal n on every
    replica (above: doubled; below or gone: lost)."""
    verdict = Verdict()
    for episode in played:
        name = f"world seed {episode.world_seed} ({episode.session})"
        verdict.episodes += 1
        verdict.steps += len(episode.steps)
        verdict.replayed += sum(1 for s in episode.steps if s["update"] == "replayed")
        if episode.row["error"]:
            verdict.failed.append(name)
            verdict.problems.append(f"{name}: failed: {episode.row['error']}")
        numbers = [int(s["step"]) for s in episode.steps]
        confirmed = int(episode.row["steps"])
        doubled_rows = len(numbers) - len(set(numbers))
        lost_rows = len(set(range(1, confirmed + 1)) - set(numbers))
        if doubled_rows or lost_rows or len(numbers) != confirmed:
            verdict.steps_doubled += doubled_rows
            verdict.steps_lost += lost_rows
            verdict.problems.append(f"{name}: step rows {numbers}, {confirmed} steps confirmed")
        ref = reference.get(episode.world_seed)
        if ref is None:
            verdict.missing_reference.append(name)
            verdict.problems.append(f"{name}: no undisturbed run to compare with")
        elif (_comparable(episode.steps) != _comparable(ref.steps)
              or _comparable([episode.row]) != _comparable([ref.row])):
            verdict.diverged.append(name)
            mine, theirs = _comparable(episode.steps), _comparable(ref.steps)
            at = next((i + 1 for i, (a, b) in enumerate(zip(mine, theirs)) if a != b),
                      min(len(mine), len(theirs)) + 1)
            verdict.problems.append(f"{name}: differs from its undisturbed run from step {at} "
                                    f"({len(mine)} steps played, {len(theirs)} undisturbed)")
        if episode.row["error"]:
            continue  # a failed episode's session may well be behind
        seen = server_steps.get(episode.session)
        if seen is None:
            verdict.steps_lost += confirmed
            verdict.problems.append(f"{name}: its session is gone ({confirmed} steps confirmed)")
            continue
        worst_over = max((s - confirmed for s in seen), default=0)
        worst_under = max((confirmed - s for s in seen), default=0)
        if worst_over > 0:
            verdict.steps_doubled += worst_over
        if worst_under > 0:
            verdict.steps_lost += worst_under
        if any(s != confirmed for s in seen):
            verdict.problems.append(f"{name}: the replicas read step {list(seen)} back, "
                                    f"{confirmed} steps confirmed")
    return verdict


# ---- latency -----------------------------------------------------------------

def step_latencies(lines: Sequence[Tuple[float, str]]) -> List[Tuple[float, float]]:
    """(start, end) of each step confirmed, from rbplan-sim --log_steps lines
    timed as they arrived: from the episode's session opening or its last
    confirmation to this one."""
    last: Dict[str, float] = {}
    intervals = []
    for at, line in lines:
        # "rbplan-sim: episode 3: step 7 confirmed (applied)"
        parts = line.split(": ")
        if len(parts) < 3 or not parts[1].startswith("episode "):
            continue
        episode, what = parts[1], parts[2]
        if what.startswith("session opened"):
            last[episode] = at
        # (Not "step 7 confirmed (applied) after 2 retries": the same step,
        # logged again once its retries are over.)
        elif what.startswith("step ") and what.endswith(")") and episode in last:
            intervals.append((last[episode], at))
            last[episode] = at
    return intervals


def percentile(values: Sequence[float], q: float) -> float:
    """The nearest-rank q-th percentile (0 < q <= 100); NaN for none."""
    if not values:
        return math.nan
    ordered = sorted(values)
    return ordered[max(0, math.ceil(q / 100.0 * len(ordered)) - 1)]


# ---- the run -----------------------------------------------------------------

@dataclass
class Fault:
    kind: str
    start: float
    end: float
    detail: str


class Robot(threading.Thread):
    """One robot: rbplan-sim runs of `batch` episodes each, one after
    another, with consecutive seeds, until `until` (monotonic); then the
    batch under way finishes. Bounded: each run has a time limit."""

    def __init__(self, index: int, mode: str, first_seed: int, batch: int, address: str,
                 workdir: str, sim_binary: str, started: float, until: float,
                 batch_timeout: float, replica_addresses: Sequence[str]):
        super().__init__(name=f"robot-{index}", daemon=True)
        self.index, self.mode, self.first_seed, self.batch = index, mode, first_seed, batch
        self.address, self.workdir, self.sim_binary = address, workdir, sim_binary
        self.started, self.until, self.batch_timeout = started, until, batch_timeout
        self.runs: List[SimProcess] = []
        self.exits: List[Optional[int]] = []
        self.errors: List[str] = []
        self.replica_addresses = list(replica_addresses)
        self.clients: List = []
        # Each session's step as the replicas read it back (read_back).
        self.server_steps: Dict[str, Optional[List[int]]] = {}

    @property
    def flags(self) -> List[str]:
        return [*SIM_FLAGS, f"--mode={self.mode}"]

    @property
    def episodes(self) -> int:
        return self.batch * len(self.runs)

    def run(self) -> None:
        import rbplan_client as rb
        self.clients = [rb.RbplanClient(address, default_timeout=2.0)
                        for address in self.replica_addresses]
        try:
            self._play()
        finally:
            for client in self.clients:
                client.close()

    def _play(self) -> None:
        # The sims are this thread's children: PR_SET_PDEATHSIG fires when
        # the thread that started them ends, so it outlives them (it waits).
        while time.monotonic() < self.until:
            seed = self.first_seed + self.batch * len(self.runs)
            sim = SimProcess(self.sim_binary, self.address, self.workdir,
                             f"robot{self.index}_{len(self.runs)}",
                             [*self.flags, *CHAOS_SIM_FLAGS, f"--seed={seed}",
                              f"--episodes={self.batch}"])
            self.runs.append(sim)
            try:
                self.exits.append(sim.wait(timeout=self.batch_timeout))
            except AssertionError as error:  # SimProcess.wait's time limit: killed
                self.exits.append(None)
                self.errors.append(f"robot {self.index}, seed {seed}: {error}")
            # Its stderr, timed from the run's start, beside its CSVs (for
            # --keep-workdir): what a violation's episode went through.
            with open(sim.steps_csv.replace("_steps.csv", "_stderr.log"), "w") as log:
                for at, line in sim.stderr_lines():
                    log.write(f"+{at - self.started:8.3f} s {line}\n")
            self.read_back(sim)

    def read_back(self, sim: SimProcess) -> None:
        """Each session of a finished batch: its step as every replica that
        answers reads it from Redis (GetSession on each replica directly, so
        that a replica holding a stale decoded copy would show; None when one
        answers NOT_FOUND), then deleted, so that the sessions do not pile
        up in Redis (a replica's start reads every stored session). Under
        faults: each read retried for up to READ_BACK_S per replica; a
        replica down that long is skipped, but one must answer."""
        import rbplan_client as rb
        if not os.path.exists(sim.episodes_csv):
            return
        for row in read_csv(sim.episodes_csv):
            if row["error"]:
                continue  # no step count to hold it to; check_history flags it
            name = row["session"]
            steps: Optional[List[int]] = []
            for client in self.clients:
                deadline = time.monotonic() + READ_BACK_S
                while True:
                    try:
                        steps.append(client.get_session(name).step)
                        break
                    except rb.RbplanError as error:
                        if error.code.name == "NOT_FOUND":
                            steps = None
                            break
                        if time.monotonic() > deadline:
                            break  # this replica down throughout: skipped
                        time.sleep(0.25)
                if steps is None:
                    break
            if steps == []:
                self.errors.append(f"robot {self.index}: no replica answered for {name} "
                                   f"within {READ_BACK_S} s each")
                continue
            self.server_steps[name] = steps
            for client in self.clients:
                try:
                    client.delete_session(name)
                    break
                except rb.RbplanError:
                    continue  # another replica; left behind, it expires (idle TTL)

    def abort(self) -> None:
        """No more batches, and the one under way killed (the run failed)."""
        self.until = 0.0
        if self.runs:
            self.runs[-1].kill()

    def played(self) -> List[Episode]:
        episodes = []
        for sim in self.runs:
            if os.path.exists(sim.episodes_csv):
                episodes += episodes_of(read_csv(sim.steps_csv), read_csv(sim.episodes_csv))
        return episodes


class Chaos:
    def __init__(self, args: argparse.Namespace, workdir: str):
        self.args, self.workdir = args, workdir
        self.rng = random.Random(args.seed)
        self.cluster = Cluster(args.server_binary, 3, server_args=REPLICA_FLAGS,
                               sentinels=args.sentinels)
        # The link from HAProxy to each replica (its calls and its health
        # checks) runs through a FaultProxy, which would end by itself at
        # its lifetime: well past the robots' last batch.
        lifetime = args.duration + 3600
        self.links = [FaultProxy(("127.0.0.1", 0), ("127.0.0.1", port), lifetime=lifetime)
                      for port in self.cluster.replica_ports]
        self.cluster.backends = [link.host_port for link in self.links]
        self.faults: List[Fault] = []
        self.failovers: List[Dict[str, float]] = []
        self.deck: List[str] = []
        self.last_failover = -math.inf
        self.kinds = args.kinds.split(",") if args.kinds else sorted(set(DECK))

    @property
    def redis(self) -> SentinelRedis:
        assert isinstance(self.cluster.redis, SentinelRedis)
        return self.cluster.redis

    def close(self) -> None:
        for link in self.links:
            link.close()
        if self.args.keep_workdir and os.path.isdir(self.cluster.folder):
            # Redis' and the Sentinels' logs, before the cluster's folder goes.
            for base, _folders, files in os.walk(self.cluster.folder):
                for log in (f for f in files if f.endswith(".log")):
                    shutil.copy(os.path.join(base, log), os.path.join(
                        self.workdir, f"{os.path.basename(base)}-{log}"))
        self.cluster.stop()

    # -- faults: each injects and heals, bounded --

    def _replica_kill(self) -> str:
        index = self.rng.randrange(3)
        down = self.rng.uniform(0.3, 2.0)
        self.cluster.kill_replica(index)
        time.sleep(down)
        self.cluster.start_replica(index)
        return f"replica {index}, down {down:.1f} s"

    def _replica_restart(self) -> str:
        index = self.rng.randrange(3)
        replica = self.cluster.replicas[index]
        code = replica.stop() if replica is not None else None
        self.cluster.replicas[index] = None
        self.cluster.start_replica(index)
        return f"replica {index}, exit {code}"

    def _replica_freeze(self) -> str:
        index, frozen = self.rng.randrange(3), self.rng.uniform(1.0, 3.0)
        replica = self.cluster.replicas[index]
        assert replica is not None  # every fault leaves every replica running
        replica.freeze()
        try:
            time.sleep(frozen)
        finally:
            replica.thaw()
        return f"replica {index}, {frozen:.1f} s"

    def _redis_failover(self) -> str:
        # Sentinel would not start another failover of the same master name
        # so soon (next_kind puts a failover that comes up early back under
        # the deck; only when failovers are all --kinds allows is this wait
        # needed).
        time.sleep(max(0.0, self.last_failover + MIN_FAILOVER_GAP_S - time.monotonic()))
        old = self.redis.port
        timing = self.redis.fail_over(timeout=30.0)
        self.failovers.append(timing)
        self.last_failover = time.monotonic()
        return (f"master {old} killed, {self.redis.port} promoted in {timing['promoted_s']:.1f} s,"
                f" the old master in sync as its replica at {timing['resynced_s']:.1f} s, "
                f"known to every Sentinel at {timing['known_s']:.1f} s")

    def _sentinel_restart(self) -> str:
        index = self.rng.randrange(len(self.redis.sentinels))
        down = self.rng.uniform(0.5, 2.0)
        self.redis.sentinels[index].kill()
        time.sleep(down)
        self.redis.sentinels[index].start()
        return f"sentinel {index}, down {down:.1f} s"

    def _haproxy_restart(self) -> str:
        down = self.rng.uniform(0.2, 1.0)
        self.cluster.kill_proxy()
        time.sleep(down)
        self.cluster.start_proxy()
        return f"down {down:.1f} s"

    def _link_blackhole(self) -> str:
        index, cut = self.rng.randrange(3), self.rng.uniform(1.0, 3.0)
        link = self.links[index]
        link.blackhole = True
        try:
            time.sleep(cut)
        finally:
            link.blackhole = False
            # Bytes were dropped inside open HTTP/2 connections: they are
            # broken, as a link that comes back after a cut leaves them.
            link.reset_all()
        return f"HAProxy to replica {index}, {cut:.1f} s"

    def _link_reset(self) -> str:
        index = self.rng.randrange(3)
        sockets = self.links[index].reset_all()
        return f"HAProxy to replica {index}, {sockets} sockets"

    def _link_slow(self) -> str:
        index, slow = self.rng.randrange(3), self.rng.uniform(2.0, 4.0)
        link = self.links[index]
        link.latency, link.bandwidth = 0.05, 100_000
        try:
            time.sleep(slow)
        finally:
            link.latency, link.bandwidth = 0.0, None
        return f"HAProxy to replica {index}, 50 ms per chunk and 100 kB/s for {slow:.1f} s"

    def _redis_clients_killed(self) -> str:
        killed = self.redis.servers[self.redis.master].command("CLIENT", "KILL", "TYPE", "normal")
        return f"{killed.strip()} connections to the master"

    def _redis_stall(self) -> str:
        pause = self.rng.randint(500, 1500)
        self.redis.servers[self.redis.master].command("CLIENT", "PAUSE", str(pause), "WRITE")
        time.sleep(pause / 1000.0)
        return f"writes paused {pause} ms"

    def next_kind(self) -> str:
        """The next card of the shuffled deck; a failover too soon after the
        last (Sentinel would not start one) goes back under the deck."""
        for _ in range(4 * len(DECK)):
            if not self.deck:
                self.deck = list(DECK)
                self.rng.shuffle(self.deck)
            kind = self.deck.pop()
            if kind not in self.kinds:
                continue
            if kind == "redis_failover" and \
                    time.monotonic() - self.last_failover < MIN_FAILOVER_GAP_S:
                self.deck.insert(0, kind)
                continue
            return kind
        return self.kinds[0]

    def inject(self, until: float) -> None:
        """Faults one after another until `until` (monotonic)."""
        while True:
            time.sleep(self.rng.uniform(1.0, 5.0))
            if time.monotonic() >= until:
                return
            kind = self.next_kind()
            start = time.monotonic()
            detail = getattr(self, f"_{kind}")()
            fault = Fault(kind, start, time.monotonic(), detail)
            self.faults.append(fault)
            print(f"chaos: +{start - self.started:7.3f} s {kind} "
                  f"({fault.end - start:.1f} s): {detail}", flush=True)

    # -- the run --

    def run(self) -> Dict[str, object]:
        args = self.args
        self.cluster.start()
        self.started = time.monotonic()
        self.started_wall = time.time()
        until = self.started + args.duration
        modes = ["run"] * args.run_robots + ["unary"] * args.unary_robots
        robots = [Robot(i, mode, args.seed * SEED_STRIDE + i * ROBOT_STRIDE + 1,
                        args.batch, self.cluster.proxy_address, self.workdir, args.rbplan_sim,
                        self.started, until, batch_timeout=args.batch_timeout,
                        replica_addresses=[self.cluster.replica_address(r) for r in range(3)])
                  for i, mode in enumerate(modes)]
        for robot in robots:
            robot.start()
        try:
            self.inject(until)
        except BaseException:
            for robot in robots:
                robot.abort()
            raise
        finally:
            # Every fault healed (inject returns between faults); the robots
            # finish the batch under way.
            for robot in robots:
                robot.join(timeout=args.batch_timeout + 30)
        ended = time.monotonic()
        print(f"chaos: {len(self.faults)} faults in {ended - self.started:.0f} s", flush=True)
        played = [e for robot in robots for e in robot.played()]
        server_steps = {name: steps for robot in robots
                        for name, steps in robot.server_steps.items()}
        loads = []
        for index in range(3):
            try:
                loads.append(self.cluster.replica_metric(index, "rbplan_store_loads_total"))
            except (OSError, KeyError):
                loads.append(None)
        self.close()
        print("chaos: the undisturbed runs, on one in-memory server", flush=True)
        reference = undisturbed(args, self.workdir, robots)
        verdict = check_history(played, reference, server_steps)
        for robot in robots:
            for error in robot.errors:
                verdict.problems.append(error)
        return self.figures(robots, verdict, loads, ended - self.started)

    def figures(self, robots: List[Robot], verdict: Verdict, loads: List[Optional[float]],
                seconds: float) -> Dict[str, object]:
        intervals = [iv for robot in robots for sim in robot.runs
                     for iv in step_latencies(sim.stderr_lines())]
        windows = [(f.start, f.end + FAULT_WINDOW_S) for f in self.faults]

        def during(start: float, end: float) -> bool:
            return any(start <= w_end and end >= w_start for w_start, w_end in windows)

        all_ms = [1000.0 * (end - start) for start, end in intervals]
        fault_ms = [1000.0 * (end - start) for start, end in intervals if during(start, end)]
        calm_ms = [1000.0 * (end - start) for start, end in intervals if not during(start, end)]
        kinds: Dict[str, int] = {}
        for fault in self.faults:
            kinds[fault.kind] = kinds.get(fault.kind, 0) + 1
        retries = sum(int(e.row["retries"] or 0) for robot in robots for e in robot.played())
        failovers = len(self.failovers)
        if failovers < self.args.min_failovers:
            verdict.problems.append(f"{failovers} Redis failovers, fewer than the "
                                    f"{self.args.min_failovers} asked for (--min-failovers)")

        def stats(values: List[float]) -> Dict[str, object]:
            if not values:  # JSON has no NaN
                return {"steps": 0, "p50_ms": None, "p99_ms": None, "max_ms": None}
            return {"steps": len(values), "p50_ms": round(percentile(values, 50), 1),
                    "p99_ms": round(percentile(values, 99), 1), "max_ms": round(max(values), 1)}

        return {
            "seed": self.args.seed, "duration_s": self.args.duration,
            "date": time.strftime("%Y-%m-%d %H:%M UTC", time.gmtime(self.started_wall)),
            "seconds": round(seconds, 1),
            "robots": {"run": self.args.run_robots, "unary": self.args.unary_robots},
            "faults": len(self.faults), "faults_by_kind": dict(sorted(kinds.items())),
            "failover_promoted_s": [round(f["promoted_s"], 2) for f in self.failovers],
            "failover_resynced_s": [round(f["resynced_s"], 2) for f in self.failovers],
            "failover_known_s": [round(f["known_s"], 2) for f in self.failovers],
            "episodes": verdict.episodes, "episodes_failed": len(verdict.failed),
            "episodes_diverged": len(verdict.diverged), "steps": verdict.steps,
            "steps_replayed": verdict.replayed, "retries": retries,
            "steps_lost": verdict.steps_lost, "steps_doubled": verdict.steps_doubled,
            "latency": {"all": stats(all_ms), "during_faults": stats(fault_ms),
                        "outside_faults": stats(calm_ms)},
            "fault_window_s": FAULT_WINDOW_S,
            "store_loads_since_last_start": loads,
            "violations": verdict.problems,
            "faults_log": [{"kind": f.kind, "at_s": round(f.start - self.started, 2),
                            "lasted_s": round(f.end - f.start, 2), "detail": f.detail}
                           for f in self.faults],
        }


def undisturbed(args: argparse.Namespace, workdir: str, robots: List[Robot]) -> Dict[str, Episode]:
    """Every robot's episodes again, on one in-memory server, no faults: one
    rbplan-sim per robot over all its seeds (episode i: world seed first + i)."""
    server = Server(args.server_binary, ["--metrics-port=-1", "--workers=2", "--drain-delay=0",
                                         "--max-sessions=100000"], 30.0)
    reference: Dict[str, Episode] = {}
    try:
        server.wait_listening()
        sims = []
        for robot in robots:
            if robot.episodes == 0:
                continue
            sims.append(SimProcess(args.rbplan_sim, server.address, workdir,
                                   f"reference{robot.index}",
                                   [*robot.flags, f"--seed={robot.first_seed}",
                                    f"--episodes={robot.episodes}", "--concurrency=2"]))
        for sim in sims:
            code = sim.wait(timeout=args.batch_timeout * 20)
            if code != 0:
                raise RuntimeError(f"the undisturbed run failed: {sim.stderr_text()[-2000:]}")
            for episode in episodes_of(read_csv(sim.steps_csv), read_csv(sim.episodes_csv)):
                reference[episode.world_seed] = episode
    finally:
        server.stop()
    return reference


def print_summary(figures: Dict[str, object]) -> None:
    latency = figures["latency"]
    print(f"chaos: seed {figures['seed']}, {figures['seconds']} s, robots "
          f"{figures['robots']['run']} Run + {figures['robots']['unary']} unary")
    print(f"faults injected: {figures['faults']}: " +
          ", ".join(f"{k} {v}" for k, v in figures["faults_by_kind"].items()))
    print(f"Redis failovers: {len(figures['failover_promoted_s'])}; after the master's kill, "
          f"promoted at {figures['failover_promoted_s']} s, the old master in sync as the "
          f"replica at {figures['failover_resynced_s']} s")
    print(f"episodes: {figures['episodes']} ({figures['episodes_failed']} failed, "
          f"{figures['episodes_diverged']} differ from their undisturbed run); "
          f"steps: {figures['steps']} ({figures['steps_replayed']} confirmed as replays, "
          f"{figures['retries']} retries)")
    print(f"steps lost: {figures['steps_lost']}, steps doubled: {figures['steps_doubled']}")
    for name in ("all", "during_faults", "outside_faults"):
        s = latency[name]
        print(f"step latency, {name.replace('_', ' ')}: {s['steps']} steps, p50 {s['p50_ms']} ms,"
              f" p99 {s['p99_ms']} ms, max {s['max_ms']} ms")
    for problem in figures["violations"][:50]:
        print(f"VIOLATION: {problem}")
    print("chaos: " + ("PASS" if not figures["violations"] else
                       f"FAIL ({len(figures['violations'])} violations)"), flush=True)


def main(argv: Sequence[str]) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--duration", type=float, default=60.0, help="seconds of faults")
    parser.add_argument("--seed", type=int, default=1, help="the faults' and episodes' seed")
    parser.add_argument("--json", default="", help="also write the figures to this file")
    parser.add_argument("--server-binary", default=os.path.join(ROOT, "build", "server",
                                                                "rbplan-server"))
    parser.add_argument("--rbplan-sim", default=os.path.join(ROOT, "build", "sim", "rbplan-sim"))
    parser.add_argument("--stubs", default=os.path.join(ROOT, "build", "client", "python"),
                        help="the generated Python stubs' folder")
    parser.add_argument("--run-robots", type=int, default=2, help="robots in Run mode")
    parser.add_argument("--unary-robots", type=int, default=2, help="robots in unary mode")
    parser.add_argument("--batch", type=int, default=3, help="episodes per rbplan-sim run")
    parser.add_argument("--batch-timeout", type=float, default=300.0,
                        help="seconds one rbplan-sim run may take before it is killed")
    parser.add_argument("--sentinels", type=int, default=3)
    parser.add_argument("--min-failovers", type=int, default=1,
                        help="fail unless at least this many Redis failovers happened")
    parser.add_argument("--kinds", default="",
                        help="only these faults (comma-separated; default: every kind: "
                             + ", ".join(sorted(set(DECK))) + ")")
    parser.add_argument("--keep-workdir", action="store_true",
                        help="keep the CSVs and logs (the folder is printed)")
    args = parser.parse_args(argv)
    unknown = set(filter(None, args.kinds.split(","))) - set(DECK)
    if unknown:
        parser.error(f"--kinds: no such fault: {', '.join(sorted(unknown))}")
    if args.duration <= 0 or args.run_robots + args.unary_robots < 1 or args.batch < 1:
        parser.error("--duration, --batch and the robots must be positive")
    for tool in ("redis-server", "redis-cli", "haproxy"):
        if shutil.which(tool) is None:
            print(f"chaos: no {tool} on PATH", flush=True)
            return EXIT_HARNESS
    os.environ["RBPLAN_PYTHON_STUBS"] = args.stubs
    sys.path.insert(0, args.stubs)

    # ctest's timeout is a SIGTERM: the finally blocks stop every process.
    def on_signal(signum, _frame):
        raise SystemExit(f"chaos: got signal {signum}")
    signal.signal(signal.SIGTERM, on_signal)

    workdir = tempfile.mkdtemp(prefix="rbplan-chaos-")
    chaos: Optional[Chaos] = None
    try:
        chaos = Chaos(args, workdir)
        figures = chaos.run()
    except (RuntimeError, OSError, subprocess.SubprocessError) as error:
        print(f"chaos: the run could not be made: {error}", flush=True)
        return EXIT_HARNESS
    finally:
        if chaos is not None:
            chaos.close()
        if args.keep_workdir:
            print(f"chaos: CSVs and logs in {workdir}", flush=True)
        else:
            shutil.rmtree(workdir, ignore_errors=True)
    print_summary(figures)
    if args.json:
        with open(args.json, "w") as out:
            json.dump(figures, out, indent=1)
            out.write("\n")
    return EXIT_VIOLATION if figures["violations"] else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
